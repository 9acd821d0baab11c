//! The hexapod as a rapier3d multibody loaded from URDF.
//!
//! - [`robot`]: parse and check a URDF, read the leg geometry gait-core needs.
//! - [`sim`]: the physical robot: servo motors, ground, fixed step, sensing.

// Leg and joint indices address several parallel `[_; 6]` / `[_; 3]` arrays at once.
#![allow(clippy::needless_range_loop)]

mod error;
pub mod robot;
pub mod sim;

pub use error::SimError;
pub use robot::{JointMapping, LegGeometry, RobotDescription};
pub use sim::{BodyState, FootContact, ServoParams, Sim, SimConfig, WallBox};
pub mod experiments;
pub mod mcap_log;
pub mod metrics;
pub mod plot;
pub mod walker;

pub use mcap_log::McapLog;
pub use metrics::{Recorder, Summary};
pub use walker::{Walker, WalkerConfig};
