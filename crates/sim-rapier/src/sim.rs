//! The physical hexapod: a rapier3d multibody (reduced coordinates) built from a
//! [`RobotDescription`], servo-like position motors, a ground with friction, a
//! fixed time step, and sensing (foot contacts, body state, joint angles).

use std::path::Path;

use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use crate::SimError;
use crate::robot::{LEG_NAMES, RobotDescription};

/// Servo model parameters (a PD position loop with a torque cap and a slew rate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoParams {
    /// Position gain, N·m/rad.
    pub stiffness_nm_per_rad: f32,
    /// Velocity gain, N·m·s/rad.
    pub damping_nms_per_rad: f32,
    /// Scale on the URDF effort (1.0 = the URDF's torque cap).
    pub effort_scale: f32,
    /// Whether the setpoint slews at most at the URDF velocity limit (like a servo's speed setting).
    pub velocity_limited: bool,
}

impl Default for ServoParams {
    fn default() -> Self {
        // Stiff like a digital servo's position loop: a loaded stance leg sags well
        // under a millimetre, so touch-down and lift-off happen where the gait puts them
        // (softer servos measurably lengthen the stance phase).
        Self {
            stiffness_nm_per_rad: 150.0,
            damping_nms_per_rad: 2.25,
            effort_scale: 1.0,
            velocity_limited: true,
        }
    }
}

/// Simulation parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Physics time step, seconds.
    pub dt_s: f32,
    /// Solver iterations per step (rapier's substeps: each one rebuilds the multibody
    /// mass matrix, the dominant cost).
    pub solver_iterations: usize,
    /// Velocity-solver (PGS) passes per solver iteration (rapier's
    /// `num_internal_pgs_iterations`). They reuse the iteration's mass matrix, so they cost
    /// little; with a single iteration per step the 18 servo rows and the foot contacts need
    /// several passes to converge (one leaves the body bouncing on its legs).
    pub velocity_iterations: usize,
    /// Typical size of the robot's parts, metres (rapier's `length_unit`): contacts are
    /// predicted within 2 % of it. rapier's default, 1 m, suits metre-sized bodies and here
    /// makes every link within 2 cm of the ground a speculative contact.
    pub length_unit_m: f32,
    /// Servo parameters, the same for all 18 joints.
    pub servo: ServoParams,
    /// Coulomb friction coefficient of the ground (and walls).
    pub ground_friction: f32,
    /// Friction coefficient of the robot's colliders.
    pub robot_friction: f32,
    /// A foot counts as in contact when its normal force exceeds this, newtons.
    pub contact_force_threshold_n: f32,
    /// The body is declared exploded above this speed, m/s.
    pub max_body_speed_m_s: f32,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt_s: 1.0 / 240.0,
            solver_iterations: 2,
            velocity_iterations: 1,
            length_unit_m: 0.1,
            servo: ServoParams::default(),
            ground_friction: 1.0,
            robot_friction: 1.0,
            contact_force_threshold_n: 1.0,
            max_body_speed_m_s: 20.0,
        }
    }
}

impl SimConfig {
    /// The throughput preset: dt 1/60 s with one solver iteration (one multibody mass
    /// matrix per 1/60 s instead of eight) and 8 velocity passes on it, servo damping
    /// compensated for the longer step, everything else as the default. See
    /// [`crate::WalkerConfig::fast`] for what it costs in accuracy.
    pub fn fast() -> Self {
        let default = Self::default();
        let dt_s = 1.0 / 60.0;
        // rapier's implicit motor damps the joint velocity by damping + substep * stiffness:
        // keep that sum at the default's (substep 1/480 s), or the servos are 1.8 times as
        // damped and lag the gait (2.25 + 150/480 - 150/60 = 0.0625 N·m·s/rad).
        let default_substep_s = default.dt_s / default.solver_iterations as f32;
        let servo = ServoParams {
            damping_nms_per_rad: default.servo.damping_nms_per_rad
                + default.servo.stiffness_nm_per_rad * (default_substep_s - dt_s),
            ..default.servo
        };
        Self {
            dt_s,
            solver_iterations: 1,
            velocity_iterations: 8,
            servo,
            ..default
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        let checks: [(&'static str, f32, bool, &'static str); 8] = [
            (
                "dt_s",
                self.dt_s,
                self.dt_s > 0.0 && self.dt_s <= 0.05,
                "must be in (0, 0.05] s",
            ),
            (
                "length_unit_m",
                self.length_unit_m,
                self.length_unit_m > 0.0,
                "must be > 0",
            ),
            (
                "servo.stiffness_nm_per_rad",
                self.servo.stiffness_nm_per_rad,
                self.servo.stiffness_nm_per_rad > 0.0,
                "must be > 0",
            ),
            (
                "servo.damping_nms_per_rad",
                self.servo.damping_nms_per_rad,
                self.servo.damping_nms_per_rad >= 0.0,
                "must be >= 0",
            ),
            (
                "servo.effort_scale",
                self.servo.effort_scale,
                self.servo.effort_scale > 0.0,
                "must be > 0",
            ),
            (
                "ground_friction",
                self.ground_friction,
                self.ground_friction >= 0.0,
                "must be >= 0",
            ),
            (
                "robot_friction",
                self.robot_friction,
                self.robot_friction >= 0.0,
                "must be >= 0",
            ),
            (
                "contact_force_threshold_n",
                self.contact_force_threshold_n,
                self.contact_force_threshold_n >= 0.0,
                "must be >= 0",
            ),
        ];
        for (name, value, ok, why) in checks {
            if !value.is_finite() || !ok {
                return Err(SimError::BadParameter {
                    name,
                    value: value as f64,
                    why,
                });
            }
        }
        for (name, n) in [
            ("solver_iterations", self.solver_iterations),
            ("velocity_iterations", self.velocity_iterations),
        ] {
            if n == 0 {
                return Err(SimError::BadParameter {
                    name,
                    value: 0.0,
                    why: "must be >= 1",
                });
            }
        }
        Ok(())
    }
}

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
    pub position_m: [f32; 3],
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
    world: PhysicsWorld,
    desc: RobotDescription,
    config: SimConfig,
    base: RigidBodyHandle,
    /// `[leg][role]` multibody link ids (the multibody is the one containing `base`).
    link_ids: [[usize; 3]; 6],
    /// `[leg][role]` URDF joint limits in rapier's joint coordinate, radians.
    joint_limits: [[[f32; 2]; 3]; 6],
    multibody: MultibodyIndex,
    feet: [ColliderHandle; 6],
    robot_colliders: Vec<ColliderHandle>,
    /// URDF link name and rapier body of every robot link, for /tf.
    link_bodies: Vec<(String, RigidBodyHandle)>,
    walls: Vec<(ColliderHandle, WallBox)>,
    targets_rad: [[f32; 3]; 6],
    setpoints_rad: [[f32; 3]; 6],
    contacts: [FootContact; 6],
    time_s: f64,
    steps: u64,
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

/// Planar two-link inverse kinematics for a straight-out leg: the femur and tibia
/// angles (positive = down) that put the foot centre `reach_m` out from the coxa
/// joint and `drop_m` below it, knee up. `None` if out of reach.
pub fn leg_plane_ik(lengths_m: [f32; 3], reach_m: f32, drop_m: f32) -> Option<[f32; 2]> {
    let [l1, l2, l3] = lengths_m;
    let d = reach_m - l1;
    let r2 = d * d + drop_m * drop_m;
    let c = (r2 - l2 * l2 - l3 * l3) / (2.0 * l2 * l3);
    if !(-1.0..=1.0).contains(&c) {
        return None;
    }
    let tibia = c.acos();
    let femur = drop_m.atan2(d) - (l3 * tibia.sin()).atan2(l2 + l3 * tibia.cos());
    Some([femur, tibia])
}

impl Sim {
    /// Builds the world: ground, the robot standing on it at `joint_angles_rad` with
    /// its lowest foot just above the ground, motors holding that pose.
    pub fn new(
        desc: RobotDescription,
        config: SimConfig,
        joint_angles_rad: [[f32; 3]; 6],
    ) -> Result<Self, SimError> {
        config.validate()?;
        check_angles(&desc, &joint_angles_rad, "initial joint angles")?;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        world.integration_parameters.dt = config.dt_s;
        world.integration_parameters.num_solver_iterations = config.solver_iterations;
        world.integration_parameters.num_internal_pgs_iterations = config.velocity_iterations;
        world.integration_parameters.length_unit = config.length_unit_m;

        let ground = world.insert_body(RigidBodyBuilder::fixed());
        world.insert_collider(
            ColliderBuilder::cuboid(50.0, 50.0, 0.5)
                .translation(Vector::new(0.0, 0.0, -0.5))
                .friction(config.ground_friction),
            Some(ground),
        );

        let options = UrdfLoaderOptions {
            rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
            collider_blueprint: ColliderBuilder::default()
                .density(0.0)
                .friction(config.robot_friction),
            ..Default::default()
        };
        let urdf_robot = UrdfRobot::from_robot(&desc.urdf, options, Path::new("."));
        // Map URDF link/joint indices to what the loader produced.
        let link_urdf_index: Vec<usize> =
            urdf_robot.links.iter().map(|l| l.urdf_link_index).collect();
        let joint_urdf_index: Vec<usize> = urdf_robot
            .joints
            .iter()
            .map(|j| j.urdf_joint_index)
            .collect();
        let collider_counts: Vec<usize> =
            urdf_robot.links.iter().map(|l| l.colliders.len()).collect();
        let handles = urdf_robot.insert_using_multibody_joints(
            &mut world.bodies,
            &mut world.colliders,
            &mut world.multibody_joints,
            UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
        );
        let link_handle = |name: &str| -> Option<usize> {
            let urdf_idx = desc.urdf.links.iter().position(|l| l.name == name)?;
            link_urdf_index.iter().position(|&i| i == urdf_idx)
        };
        let base_idx = link_handle(&desc.base_link)
            .ok_or_else(|| SimError::UrdfParse("the base link has no body".into()))?;
        let base = handles.links[base_idx].body;
        let mut link_ids = [[0usize; 3]; 6];
        let mut multibody = None;
        for (leg, names) in desc.mapping.joints.iter().enumerate() {
            for (role, name) in names.iter().enumerate() {
                let urdf_idx = desc
                    .urdf
                    .joints
                    .iter()
                    .position(|j| &j.name == name)
                    .expect("checked by RobotDescription");
                let k = joint_urdf_index
                    .iter()
                    .position(|&i| i == urdf_idx)
                    .ok_or_else(|| SimError::BadLegChain {
                        leg: LEG_NAMES[leg],
                        what: format!("joint `{name}` was merged away by the loader"),
                    })?;
                let handle = handles.joints[k]
                    .joint
                    .ok_or_else(|| SimError::BadLegChain {
                        leg: LEG_NAMES[leg],
                        what: format!("joint `{name}` would close a kinematic loop"),
                    })?;
                let body = handles.joints[k].link2;
                let link = *world
                    .multibody_joints
                    .rigid_body_link(body)
                    .expect("inserted as a multibody joint");
                link_ids[leg][role] = link.id;
                multibody = Some(link.multibody);
                let _ = handle;
            }
        }
        let multibody = multibody.expect("six legs");
        let mut feet = [ColliderHandle::invalid(); 6];
        for leg in 0..6 {
            let idx = link_handle(&desc.tibia_links[leg]).expect("tibia link exists");
            // Colliders are created in <collision> order (the loader keeps them all for primitives).
            debug_assert_eq!(collider_counts[idx], handles.links[idx].colliders.len());
            feet[leg] = handles.links[idx].colliders[desc.foot_collision_index[leg]].handle;
        }
        let robot_colliders = handles
            .links
            .iter()
            .flat_map(|l| l.colliders.iter().map(|c| c.handle))
            .collect();
        let link_bodies = handles
            .links
            .iter()
            .zip(&link_urdf_index)
            .map(|(l, &i)| (desc.urdf.links[i].name.clone(), l.body))
            .collect();

        let mut sim = Self {
            world,
            desc,
            config,
            base,
            link_ids,
            joint_limits: [[[0.0; 2]; 3]; 6],
            multibody,
            feet,
            robot_colliders,
            link_bodies,
            walls: Vec::new(),
            targets_rad: joint_angles_rad,
            setpoints_rad: joint_angles_rad,
            contacts: [FootContact::default(); 6],
            time_s: 0.0,
            steps: 0,
        };
        sim.configure_motors();
        sim.place_standing(joint_angles_rad);
        Ok(sim)
    }

    fn configure_motors(&mut self) {
        let servo = self.config.servo;
        let mb = robot_mut(&mut self.world.multibody_joints, self.multibody);
        for leg in 0..6 {
            for role in 0..3 {
                let g = &self.desc.legs[leg];
                let link = mb.link_mut(self.link_ids[leg][role]).expect("link");
                let data = &mut link.joint.data;
                self.joint_limits[leg][role] = data
                    .limits(JointAxis::AngX)
                    .map_or([f32::MIN, f32::MAX], |l| [l.min, l.max]);
                data.set_motor_model(JointAxis::AngX, MotorModel::ForceBased);
                data.set_motor_max_force(JointAxis::AngX, g.effort_nm[role] * servo.effort_scale);
                let target = self.setpoints_rad[leg][role] * g.axis_sign[role];
                data.set_motor_position(
                    JointAxis::AngX,
                    target,
                    servo.stiffness_nm_per_rad,
                    servo.damping_nms_per_rad,
                );
            }
        }
    }

    /// Sets the joint coordinates and lifts the base so the lowest foot clears the ground by 1 mm.
    fn place_standing(&mut self, angles: [[f32; 3]; 6]) {
        let mb = robot_mut(&mut self.world.multibody_joints, self.multibody);
        let mut disp = vec![0.0f32; mb.ndofs()];
        for leg in 0..6 {
            for role in 0..3 {
                let link = mb.link(self.link_ids[leg][role]).expect("link");
                let current = link.joint.coords()[3];
                disp[link.assembly_id()] =
                    angles[leg][role] * self.desc.legs[leg].axis_sign[role] - current;
            }
        }
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&self.world.bodies, false);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        let lowest = self
            .feet
            .iter()
            .map(|&h| {
                let c = &self.world.colliders[h];
                let body = &self.world.bodies[c.parent().expect("foot on a link")];
                let z = (body.position() * *c.position_wrt_parent().expect("attached"))
                    .translation
                    .z;
                z - self.desc.legs[0].foot_radius_m
            })
            .fold(f32::MAX, f32::min);
        let base_pose = *self.world.bodies[self.base].position();
        let lifted = Pose::from_parts(
            base_pose.translation + Vector::new(0.0, 0.0, 0.001 - lowest),
            base_pose.rotation,
        );
        self.world.bodies[self.base].set_position(lifted, true);
        let mb = robot_mut(&mut self.world.multibody_joints, self.multibody);
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
    }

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

    /// Adds a fixed box (a wall) to the world.
    pub fn add_wall(&mut self, wall: WallBox) -> Result<(), SimError> {
        for v in wall.center_m.iter().chain(&wall.half_extents_m) {
            if !v.is_finite() {
                return Err(SimError::BadParameter {
                    name: "wall",
                    value: *v as f64,
                    why: "wall coordinates must be finite",
                });
            }
        }
        if wall.half_extents_m.iter().any(|&h| h <= 0.0) {
            return Err(SimError::BadParameter {
                name: "wall.half_extents_m",
                value: wall.half_extents_m.iter().fold(f32::MAX, |a, &b| a.min(b)) as f64,
                why: "half extents must be > 0",
            });
        }
        let [hx, hy, hz] = wall.half_extents_m;
        let body = self.world.insert_body(RigidBodyBuilder::fixed());
        let h = self.world.insert_collider(
            ColliderBuilder::cuboid(hx, hy, hz)
                .translation(Vector::from_array(wall.center_m))
                .friction(self.config.ground_friction),
            Some(body),
        );
        self.walls.push((h, wall));
        Ok(())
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
        let mb = robot_mut(&mut self.world.multibody_joints, self.multibody);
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
                let link = mb.link_mut(self.link_ids[leg][role]).expect("link");
                // rapier builds a limit row (and an LU solve with the 24-DoF mass matrix)
                // for every limited joint every step, though a row for a joint inside its
                // range has zero impulse bounds and does nothing: enable the limit only
                // while the joint is at or past it, which gives the same motion for
                // about 6 % less time per step.
                let [lo, hi] = self.joint_limits[leg][role];
                let q = link.joint.coords()[3];
                let data = &mut link.joint.data;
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
        Ok(())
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
            .position_m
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
        let speed = Vector::from_array(s.linear_velocity_m_s).length();
        if speed > self.config.max_body_speed_m_s || s.position_m[2].abs() > 100.0 {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                what: format!(
                    "body exploded: speed {speed:.1} m/s, height {:.2} m",
                    s.position_m[2]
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
            position_m: p.translation.to_array(),
            orientation_xyzw: p.rotation.to_array(),
            linear_velocity_m_s: rb.linvel().to_array(),
            angular_velocity_rad_s: rb.angvel().to_array(),
            roll_pitch_yaw_rad: [roll, pitch, yaw],
        }
    }

    /// Joint angles, radians, in the project's convention.
    pub fn joint_angles_rad(&self) -> [[f32; 3]; 6] {
        let mb = robot(&self.world.multibody_joints, self.multibody);
        std::array::from_fn(|leg| {
            std::array::from_fn(|role| {
                let link = mb.link(self.link_ids[leg][role]).expect("link");
                link.joint.coords()[3] * self.desc.legs[leg].axis_sign[role]
            })
        })
    }

    /// Joint velocities, rad/s, in the project's convention.
    pub fn joint_velocities_rad_s(&self) -> [[f32; 3]; 6] {
        let mb = robot(&self.world.multibody_joints, self.multibody);
        std::array::from_fn(|leg| {
            std::array::from_fn(|role| {
                let link = mb.link(self.link_ids[leg][role]).expect("link");
                mb.joint_velocity(link)[0] * self.desc.legs[leg].axis_sign[role]
            })
        })
    }

    /// World positions of the foot centres, metres.
    pub fn foot_positions_m(&self) -> [[f32; 3]; 6] {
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

fn check_angles(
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

/// The robot's multibody. Built in `Sim::new` and never removed, so its absence is a
/// bug, not bad input. Free functions so callers can borrow other fields alongside.
fn robot_mut(joints: &mut MultibodyJointSet, index: MultibodyIndex) -> &mut Multibody {
    joints.get_multibody_mut(index).expect("robot multibody")
}

/// Shared-borrow twin of [`robot_mut`].
fn robot(joints: &MultibodyJointSet, index: MultibodyIndex) -> &Multibody {
    joints.get_multibody(index).expect("robot multibody")
}
