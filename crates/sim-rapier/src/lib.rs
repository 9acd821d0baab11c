//! The hexapod as a rapier3d multibody loaded from URDF, under closed-loop gait
//! control.
//!
//! - [`robot_urdf`] (re-exported types): parse and check a URDF, read the leg
//!   geometry gait-core needs.
//! - [`world`](Sim::new): build the world, the robot standing on its feet.
//! - [`sim`]: step the physics with servo-like motors; sense contacts, pose, joints.
//! - [`walker`]: the closed loop command -> gait-core -> joint targets -> servos,
//!   with the sensed contacts fed back.
//! - [`metrics`], [`mcap_log`]: measure and record a run.
//! - [`observation`]: the learning environment's observation vector.

// Leg and joint indices address several parallel `[_; 6]` / `[_; 3]` arrays at once.
#![allow(clippy::needless_range_loop)]

mod config;
mod error;
mod joints;
pub mod mcap_log;
pub mod metrics;
pub mod observation;
mod sensors;
pub mod sim;
pub mod walker;
mod world;

pub use config::{
    COARSE_VELOCITY_ITERATIONS, MAX_GROUND_HALF_EXTENT_M, MAX_SOLVER_ITERATIONS,
    REFERENCE_SUBSTEP_S, SERVO_ARMATURE_KG_M2, SERVO_DAMPING_NMS_PER_RAD, ServoParams, SimConfig,
    Topology,
};
pub use error::SimError;
pub use joints::JointGap;
pub use mcap_log::McapLog;
pub use metrics::{Recorder, Summary};
pub use robot_urdf::{HEXAPOD_URDF, JointMapping, RobotDescription, UrdfError, UrdfLeg};
pub use sim::{BodyState, FootContact, Sim, WallBox};
pub use walker::{Walker, WalkerConfig};
pub use world::MAX_SIM_LINKS;
