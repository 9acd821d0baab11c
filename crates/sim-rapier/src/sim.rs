//! The physical hexapod in its world: a rapier3d multibody (reduced coordinates)
//! built from a [`RobotDescription`] (see `world.rs`), stepped at a fixed time
//! step, and sensed (foot contacts, body state, joint angles).

use rapier3d::prelude::*;

use crate::joints::{JointGap, JointRef};
use crate::{RobotDescription, SimConfig, SimError};

/// Contact state of one foot.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FootContact {
    /// Normal force above the threshold.
    pub in_contact: bool,
    /// Sum of the normal contact forces on the foot over the last step, newtons.
    pub normal_force_n: f32,
}

/// Body state in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Base position, metres.
    pub position_world_m: [f32; 3],
    /// Base orientation quaternion `[x, y, z, w]`.
    pub orientation_xyzw: [f32; 4],
    /// Linear velocity, m/s.
    pub linear_velocity_m_s: [f32; 3],
    /// Angular velocity, rad/s.
    pub angular_velocity_rad_s: [f32; 3],
    /// Roll, pitch, yaw (ZYX Euler), radians.
    pub roll_pitch_yaw_rad: [f32; 3],
}

/// An axis-aligned box obstacle (a maze wall), world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallBox {
    /// Centre, metres.
    pub center_m: [f32; 3],
    /// Half extents, metres.
    pub half_extents_m: [f32; 3],
}

/// The simulated robot in its world.
pub struct Sim {
    pub(crate) world: PhysicsWorld,
    pub(crate) desc: RobotDescription,
    pub(crate) config: SimConfig,
    pub(crate) base: RigidBodyHandle,
    /// `[leg][role]` the 18 servo joints, multibody links or impulse joints by the
    /// configuration's topology.
    pub(crate) joints: [[JointRef; 3]; 6],
    /// `[leg][role]` URDF joint limits in rapier's joint coordinate, radians.
    pub(crate) joint_limits: [[[f32; 2]; 3]; 6],
    /// The robot's multibodies: one ([`Topology::SingleMultibody`](crate::Topology)), one
    /// per leg, or none.
    pub(crate) multibodies: Vec<MultibodyIndex>,
    /// The largest gap of any impulse joint after any step so far, and after the last.
    pub(crate) joint_gap: [JointGap; 2],
    pub(crate) feet: [ColliderHandle; 6],
    pub(crate) robot_colliders: Vec<ColliderHandle>,
    /// URDF link name and rapier body of every robot link, for /tf.
    pub(crate) link_bodies: Vec<(String, RigidBodyHandle)>,
    pub(crate) walls: Vec<(ColliderHandle, WallBox)>,
    pub(crate) targets_rad: [[f32; 3]; 6],
    pub(crate) setpoints_rad: [[f32; 3]; 6],
    pub(crate) contacts: [FootContact; 6],
    pub(crate) sensors: crate::sensors::Sensors,
    pub(crate) time_s: f64,
    pub(crate) steps: u64,
}

impl std::fmt::Debug for Sim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sim")
            .field("time_s", &self.time_s)
            .field("steps", &self.steps)
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl Sim {
    /// The robot description the simulation was built from.
    pub fn description(&self) -> &RobotDescription {
        &self.desc
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Simulation time, seconds.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The walls added so far.
    pub fn walls(&self) -> impl Iterator<Item = &WallBox> {
        self.walls.iter().map(|(_, w)| w)
    }

    /// Commands the 18 joint targets (radians, the project's convention). The servos
    /// slew toward them at the URDF velocity limit. Non-finite or out-of-limit targets
    /// are an error.
    pub fn set_joint_targets(&mut self, targets_rad: &[[f32; 3]; 6]) -> Result<(), SimError> {
        check_angles(&self.desc, targets_rad, "joint target")?;
        self.targets_rad = *targets_rad;
        Ok(())
    }

    /// The current servo setpoints (targets after slew limiting), radians.
    pub fn setpoints_rad(&self) -> [[f32; 3]; 6] {
        self.setpoints_rad
    }

    /// Advances the physics by one step and updates the sensed contacts.
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.config.dt_s;
        let servo = self.config.servo;
        for leg in 0..6 {
            for role in 0..3 {
                let g = &self.desc.legs[leg];
                let sp = &mut self.setpoints_rad[leg][role];
                let target = self.targets_rad[leg][role];
                *sp = if servo.velocity_limited {
                    let max = g.velocity_rad_s[role] * dt;
                    *sp + (target - *sp).clamp(-max, max)
                } else {
                    target
                };
                let joint = self.joints[leg][role];
                // rapier builds a limit row (and, for a multibody, an LU solve with its
                // mass matrix) for every limited joint every step, though a row for a
                // joint inside its range has zero impulse bounds and does nothing: enable
                // the limit only while the joint is at or past it, which gives the same
                // motion for about 6 % less time per step (one multibody).
                let [lo, hi] = self.joint_limits[leg][role];
                let q = joint.angle(&self.world);
                let data = joint.data_mut(&mut self.world);
                if q <= lo || q >= hi {
                    data.limit_axes |= JointAxesMask::ANG_X;
                } else {
                    data.limit_axes &= !JointAxesMask::ANG_X;
                }
                data.set_motor_position(
                    JointAxis::AngX,
                    *sp * g.axis_sign[role],
                    servo.stiffness_nm_per_rad,
                    servo.damping_nms_per_rad,
                );
            }
        }
        self.world.step();
        self.steps += 1;
        self.time_s = self.steps as f64 * dt as f64;
        self.check_divergence()?;
        self.update_contacts();
        self.update_joint_gap();
        let q = self.joint_coords();
        let qd = self.joint_coord_velocities();
        let tau = crate::sensors::servo_torques(&q, &qd, &self.desc, &self.setpoints_rad, &servo);
        self.sensors
            .add_step(self.contacts.map(|c| c.normal_force_n), tau, q);
        Ok(())
    }

    /// The 18 joint coordinates, rapier's sign.
    fn joint_coords(&self) -> [[f32; 3]; 6] {
        self.joints.map(|leg| leg.map(|j| j.angle(&self.world)))
    }

    /// The 18 joint velocities, rapier's sign.
    fn joint_coord_velocities(&self) -> [[f32; 3]; 6] {
        self.joints.map(|leg| leg.map(|j| j.velocity(&self.world)))
    }

    /// Measures every impulse joint's gap (none with one multibody).
    fn update_joint_gap(&mut self) {
        if self.world.impulse_joints.is_empty() {
            return;
        }
        let gap = self
            .world
            .impulse_joints
            .iter()
            .map(|(h, _)| JointRef::Impulse(h).gap(&self.world))
            .fold(JointGap::default(), JointGap::max);
        self.joint_gap = [self.joint_gap[0].max(gap), gap];
    }

    /// The largest gap any impulse joint of the robot has opened after any step so far
    /// (zero with [`Topology::SingleMultibody`](crate::Topology), which has none).
    pub fn max_joint_gap(&self) -> JointGap {
        self.joint_gap[0]
    }

    /// The largest gap of any impulse joint after the last step.
    pub fn joint_gap(&self) -> JointGap {
        self.joint_gap[1]
    }

    /// Ends a control period: each foot's normal force averaged over the
    /// physics steps since the last call (N), as a load cell read once per
    /// control period reports it; the servos' work over the period is added
    /// to [`Sim::mechanical_energy_j`]. The walker calls it once per tick;
    /// another caller shortens the walker's next period.
    pub fn take_mean_foot_forces_n(&mut self) -> [f32; 6] {
        let last = self.contacts.map(|c| c.normal_force_n);
        self.sensors.end_period(last)
    }

    /// Mechanical work the 18 servos have done up to the last control period's
    /// end, joules: per period each servo's net work `|Σ τ Δq|` (no
    /// regeneration: negative work costs too; see the `sensors` module).
    pub fn mechanical_energy_j(&self) -> f64 {
        self.sensors.energy_j()
    }

    fn check_divergence(&self) -> Result<(), SimError> {
        let q = self.world.quarantine();
        if !q.is_empty() {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                what: format!(
                    "{} bodies went non-finite and were quarantined",
                    q.bodies().len() + q.colliders().len()
                ),
            });
        }
        let s = self.body_state();
        let finite = s
            .position_world_m
            .iter()
            .chain(&s.linear_velocity_m_s)
            .all(|v| v.is_finite())
            && s.orientation_xyzw.iter().all(|v| v.is_finite());
        if !finite {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                what: "body state is NaN".into(),
            });
        }
        let [x, y, _] = s.position_world_m;
        let edge = self.config.ground_half_extent_m;
        if x.abs() > edge || y.abs() > edge {
            return Err(SimError::LeftGround {
                time_s: self.time_s,
                x_m: x as f64,
                y_m: y as f64,
                half_extent_m: edge as f64,
            });
        }
        let speed = Vector::from_array(s.linear_velocity_m_s).length();
        if speed > self.config.max_body_speed_m_s || s.position_world_m[2].abs() > 100.0 {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                what: format!(
                    "body exploded: speed {speed:.1} m/s, height {:.2} m",
                    s.position_world_m[2]
                ),
            });
        }
        Ok(())
    }

    fn update_contacts(&mut self) {
        let dt = self.config.dt_s;
        for leg in 0..6 {
            let foot = self.feet[leg];
            let mut force = 0.0f32;
            for pair in self.world.narrow_phase.contact_pairs_with(foot) {
                let other = if pair.collider1 == foot {
                    pair.collider2
                } else {
                    pair.collider1
                };
                if self.robot_colliders.contains(&other) {
                    continue;
                }
                force += pair.total_impulse_magnitude() / dt;
            }
            self.contacts[leg] = FootContact {
                in_contact: force > self.config.contact_force_threshold_n,
                normal_force_n: force,
            };
        }
    }

    /// Per-leg foot contact from the last step.
    pub fn foot_contacts(&self) -> [FootContact; 6] {
        self.contacts
    }

    /// Whether any robot collider touches any wall (penetration or resting contact).
    pub fn touches_wall(&self) -> bool {
        self.walls.iter().any(|(w, _)| {
            self.world.narrow_phase.contact_pairs_with(*w).any(|pair| {
                pair.manifolds()
                    .iter()
                    .any(|m| m.points.iter().any(|p| p.dist <= 0.0))
            })
        })
    }

    /// Body pose and velocity.
    pub fn body_state(&self) -> BodyState {
        let rb = &self.world.bodies[self.base];
        let p = rb.position();
        let (yaw, pitch, roll) = p.rotation.to_euler(rapier3d::glamx::EulerRot::ZYX);
        BodyState {
            position_world_m: p.translation.to_array(),
            orientation_xyzw: p.rotation.to_array(),
            linear_velocity_m_s: rb.linvel().to_array(),
            angular_velocity_rad_s: rb.angvel().to_array(),
            roll_pitch_yaw_rad: [roll, pitch, yaw],
        }
    }

    /// Joint angles, radians, in the project's convention.
    pub fn joint_angles_rad(&self) -> [[f32; 3]; 6] {
        let q = self.joint_coords();
        std::array::from_fn(|leg| {
            std::array::from_fn(|role| q[leg][role] * self.desc.legs[leg].axis_sign[role])
        })
    }

    /// Joint velocities, rad/s, in the project's convention.
    pub fn joint_velocities_rad_s(&self) -> [[f32; 3]; 6] {
        let qd = self.joint_coord_velocities();
        std::array::from_fn(|leg| {
            std::array::from_fn(|role| qd[leg][role] * self.desc.legs[leg].axis_sign[role])
        })
    }

    /// World positions of the foot centres, metres.
    pub fn foot_positions_world_m(&self) -> [[f32; 3]; 6] {
        std::array::from_fn(|leg| {
            let c = &self.world.colliders[self.feet[leg]];
            c.position().translation.to_array()
        })
    }

    /// World pose of every robot link, with its URDF name.
    pub fn link_poses(&self) -> Vec<(&str, Pose)> {
        self.link_bodies
            .iter()
            .map(|(n, h)| (n.as_str(), *self.world.bodies[*h].position()))
            .collect()
    }

    /// Total mass of the robot, kg.
    pub fn total_mass_kg(&self) -> f32 {
        self.desc.total_mass_kg
    }

    /// World position of the robot's centre of mass, metres.
    pub fn center_of_mass_m(&self) -> [f32; 3] {
        let mut sum = Vector::ZERO;
        let mut mass = 0.0;
        for (_, h) in &self.link_bodies {
            let rb = &self.world.bodies[*h];
            sum += rb.center_of_mass() * rb.mass();
            mass += rb.mass();
        }
        (sum / mass).to_array()
    }
}

pub(crate) fn check_angles(
    desc: &RobotDescription,
    angles: &[[f32; 3]; 6],
    what: &'static str,
) -> Result<(), SimError> {
    for (leg, a) in angles.iter().enumerate() {
        for (role, &v) in a.iter().enumerate() {
            if !v.is_finite() {
                return Err(SimError::NonFiniteCommand {
                    field: what,
                    value: v as f64,
                });
            }
            let [lo, hi] = desc.legs[leg].limits_rad[role];
            // A hair of slack: targets computed right at a limit must not fail on rounding.
            if v < lo - 1e-4 || v > hi + 1e-4 {
                return Err(SimError::BadParameter {
                    name: what,
                    value: v as f64,
                    why: "outside the joint's URDF limits",
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use gait_core::Leg;

    use crate::{RobotDescription, Sim, SimConfig, SimError};

    fn standing_pose(d: &RobotDescription) -> [[f32; 3]; 6] {
        let geometry = robot_urdf::gait_geometry(d).unwrap();
        std::array::from_fn(|leg| {
            let g = geometry.leg(Leg::ALL[leg]);
            g.inverse_leg_frame([g.coxa_m + 0.09, 0.0, -0.078]).unwrap()
        })
    }

    #[test]
    fn nan_target_is_a_typed_error() {
        let d = RobotDescription::hexapod().unwrap();
        let pose = standing_pose(&d);
        let mut sim = Sim::new(d, SimConfig::default(), pose).unwrap();
        let mut bad = pose;
        bad[3][1] = f32::NAN;
        assert!(matches!(
            sim.set_joint_targets(&bad),
            Err(SimError::NonFiniteCommand { .. })
        ));
        bad[3][1] = 3.0;
        assert!(matches!(
            sim.set_joint_targets(&bad),
            Err(SimError::BadParameter { .. })
        ));
    }

    #[test]
    fn armature_is_on_the_eighteen_servo_joints_only() {
        let d = RobotDescription::hexapod().unwrap();
        let pose = standing_pose(&d);
        let mut config = SimConfig::default();
        config.servo.armature_kg_m2 = 0.01;
        let sim = Sim::new(d, config, pose).unwrap();
        assert_eq!(sim.multibodies.len(), 1);
        let mb = sim
            .world
            .multibody_joints
            .get_multibody(sim.multibodies[0])
            .unwrap();
        let armature = mb.armature();
        assert_eq!(armature.len(), 24);
        // The free base's six degrees of freedom come first and get none.
        assert!(armature.rows(0, 6).iter().all(|&a| a == 0.0), "{armature}");
        assert!(
            armature.rows(6, 18).iter().all(|&a| a == 0.01),
            "{armature}"
        );
    }

    #[test]
    fn bad_config_is_a_typed_error() {
        let d = RobotDescription::hexapod().unwrap();
        let pose = standing_pose(&d);
        let config = SimConfig {
            dt_s: 0.0,
            ..SimConfig::default()
        };
        assert!(matches!(
            Sim::new(d.clone(), config, pose),
            Err(SimError::BadParameter { name: "dt_s", .. })
        ));
        let config = SimConfig {
            velocity_iterations: 0,
            ..SimConfig::fast()
        };
        assert!(matches!(
            Sim::new(d.clone(), config, pose),
            Err(SimError::BadParameter {
                name: "velocity_iterations",
                ..
            })
        ));
        let mut config = SimConfig::default();
        config.servo.stiffness_nm_per_rad = -1.0;
        assert!(matches!(
            Sim::new(d, config, pose),
            Err(SimError::BadParameter { .. })
        ));
    }
}
