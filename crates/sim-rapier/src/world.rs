//! Building the world: the ground, the URDF robot in rapier3d by the configuration's
//! [`Topology`] (one multibody, one per leg, or impulse joints) with servo-like
//! position motors, standing on its feet; walls added later.

use std::collections::HashMap;
use std::path::Path;

use gait_core::Leg;
use rapier3d::prelude::*;
use rapier3d_urdf::{
    UrdfColliderHandle, UrdfJointHandle, UrdfLinkHandle, UrdfLoaderOptions, UrdfMultibodyOptions,
    UrdfRobot, UrdfRobotHandles,
};

use crate::joints::JointRef;
use crate::sim::{FootContact, Sim, WallBox, check_angles};
use crate::{RobotDescription, SimConfig, SimError, Topology};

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
        let mut world = empty_world(&config);
        let robot = insert_robot(&mut world, &desc, &config)?;
        let mut sim = Self {
            world,
            desc,
            config,
            base: robot.base,
            joints: robot.joints,
            joint_limits: [[[0.0; 2]; 3]; 6],
            multibodies: robot.multibodies,
            joint_gap: Default::default(),
            feet: robot.feet,
            robot_colliders: robot.colliders,
            link_bodies: robot.link_bodies,
            walls: Vec::new(),
            targets_rad: joint_angles_rad,
            setpoints_rad: joint_angles_rad,
            contacts: [FootContact::default(); 6],
            sensors: Default::default(),
            time_s: 0.0,
            steps: 0,
        };
        sim.configure_motors();
        if sim.config.topology == Topology::SingleMultibody {
            sim.place_standing(joint_angles_rad);
        } else {
            sim.place_standing_split(joint_angles_rad, &robot.tree);
        }
        Ok(sim)
    }

    /// Servo motors, limits and armature on the 18 leg joints (the free base's six
    /// degrees of freedom get no armature, nor does an impulse joint: rapier has none).
    fn configure_motors(&mut self) {
        let servo = self.config.servo;
        for leg in 0..6 {
            for role in 0..3 {
                let g = &self.desc.legs[leg];
                let joint = self.joints[leg][role];
                if let JointRef::Link { multibody, id } = joint {
                    let mb = robot_mut(&mut self.world.multibody_joints, multibody);
                    let dof = mb.link(id).expect("link").assembly_id();
                    mb.armature_mut()[dof] = servo.armature_kg_m2;
                }
                let data = joint.data_mut(&mut self.world);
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

    /// [`Sim::place_standing`] for a robot of several multibodies or none: every link
    /// posed by forward kinematics through its joint's frames (the leg joints at
    /// `angles`, any other at zero), then every link lifted so the lowest foot clears
    /// the ground by 1 mm.
    fn place_standing_split(&mut self, angles: [[f32; 3]; 6], tree: &[TreeJoint]) {
        let mut angle_of = HashMap::new();
        for leg in 0..6 {
            for role in 0..3 {
                let q = angles[leg][role] * self.desc.legs[leg].axis_sign[role];
                angle_of.insert(self.joints[leg][role], q);
            }
        }
        // Parents before children (the loader's joints need not be in tree order).
        let mut placed = vec![self.base];
        let mut left: Vec<&TreeJoint> = tree.iter().collect();
        while !left.is_empty() {
            let before = left.len();
            left.retain(|j| {
                if !placed.contains(&j.body1) {
                    return true;
                }
                let q = angle_of.get(&j.joint).copied().unwrap_or(0.0);
                let p1 = *self.world.bodies[j.body1].position();
                let p2 = p1
                    * j.frame1
                    * Pose::from_rotation(Rotation::from_rotation_x(q))
                    * j.frame2.inverse();
                self.world.bodies[j.body2].set_position(p2, true);
                placed.push(j.body2);
                false
            });
            if left.len() == before {
                break; // a link not reachable from the base: left where the loader put it
            }
        }
        self.sync_multibodies(&angle_of);
        let lowest = self.lowest_foot_m();
        for (_, h) in &self.link_bodies {
            let body = &mut self.world.bodies[*h];
            let p = *body.position();
            let lifted = Pose::from_parts(
                p.translation + Vector::new(0.0, 0.0, 0.001 - lowest),
                p.rotation,
            );
            body.set_position(lifted, true);
        }
        self.sync_multibodies(&angle_of);
    }

    /// Each multibody's joint coordinates set to `angles` (its root where its body is),
    /// and its links' bodies updated.
    fn sync_multibodies(&mut self, angles: &HashMap<JointRef, f32>) {
        for &index in &self.multibodies {
            let mb = robot_mut(&mut self.world.multibody_joints, index);
            let mut disp = vec![0.0f32; mb.ndofs()];
            for id in 1..mb.num_links() {
                let link = mb.link(id).expect("link");
                let joint = JointRef::Link {
                    multibody: index,
                    id,
                };
                if let Some(q) = angles.get(&joint) {
                    disp[link.assembly_id()] = q - link.joint.coords()[3];
                }
            }
            mb.apply_displacements(&disp);
            mb.forward_kinematics(&self.world.bodies, true);
            mb.update_rigid_bodies(&mut self.world.bodies, true);
        }
    }

    /// The height of the lowest point of any foot sphere, metres.
    fn lowest_foot_m(&self) -> f32 {
        self.feet
            .iter()
            .map(|&h| {
                let c = &self.world.colliders[h];
                let body = &self.world.bodies[c.parent().expect("foot on a link")];
                let z = (body.position() * *c.position_wrt_parent().expect("attached"))
                    .translation
                    .z;
                z - self.desc.legs[0].foot_radius_m
            })
            .fold(f32::MAX, f32::min)
    }

    /// Sets the joint coordinates and lifts the base so the lowest foot clears the ground by
    /// 1 mm ([`Topology::SingleMultibody`]).
    fn place_standing(&mut self, angles: [[f32; 3]; 6]) {
        let index = self.multibodies[0];
        let mb = robot_mut(&mut self.world.multibody_joints, index);
        let mut disp = vec![0.0f32; mb.ndofs()];
        for leg in 0..6 {
            for role in 0..3 {
                let JointRef::Link { id, .. } = self.joints[leg][role] else {
                    unreachable!("one multibody holds every joint");
                };
                let link = mb.link(id).expect("link");
                let current = link.joint.coords()[3];
                disp[link.assembly_id()] =
                    angles[leg][role] * self.desc.legs[leg].axis_sign[role] - current;
            }
        }
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&self.world.bodies, false);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        let lowest = self.lowest_foot_m();
        let base_pose = *self.world.bodies[self.base].position();
        let lifted = Pose::from_parts(
            base_pose.translation + Vector::new(0.0, 0.0, 0.001 - lowest),
            base_pose.rotation,
        );
        self.world.bodies[self.base].set_position(lifted, true);
        let mb = robot_mut(&mut self.world.multibody_joints, index);
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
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
}

/// The most URDF links the simulator builds into one multibody.
///
/// rapier 0.36's island manager walks a multibody's whole chain per link
/// (`update_multibody_chain`, on insertion and in the first step), quadratic
/// in its links in time and memory (*measured* with the walk example for
/// 0.01 s: 1,000 links 0.7 s and 64 MB, 4,000 links 8 s and 0.8 GB; 20,000
/// ran out of memory, killed at 23 GB or aborting on a 4 GB limit), so a
/// larger robot is refused with [`SimError::Loader`] before rapier sees it.
/// A legged robot has a few dozen links (the hexapod 19).
pub const MAX_SIM_LINKS: usize = 1024;

/// What inserting the URDF robot produced, as `Sim` keeps it.
struct RobotHandles {
    base: RigidBodyHandle,
    joints: [[JointRef; 3]; 6],
    multibodies: Vec<MultibodyIndex>,
    feet: [ColliderHandle; 6],
    colliders: Vec<ColliderHandle>,
    link_bodies: Vec<(String, RigidBodyHandle)>,
    /// Every joint of the robot, to pose it standing (unused with one multibody).
    tree: Vec<TreeJoint>,
}

/// A joint of the robot: its bodies, its frames on them and where it lives.
struct TreeJoint {
    body1: RigidBodyHandle,
    body2: RigidBodyHandle,
    frame1: Pose,
    frame2: Pose,
    joint: JointRef,
}

/// A URDF joint as inserted: a multibody joint, an impulse joint, or none (a multibody
/// joint that would have closed a kinematic loop).
#[derive(Clone, Copy)]
enum Inserted {
    Multibody(Option<MultibodyJointHandle>),
    Impulse(ImpulseJointHandle),
}

/// Gravity along -z (URDF and Foxglove are z-up), the step parameters, and the ground.
fn empty_world(config: &SimConfig) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = config.dt_s;
    world.integration_parameters.num_solver_iterations = config.solver_iterations;
    world.integration_parameters.num_internal_pgs_iterations = config.velocity_iterations;
    world.integration_parameters.length_unit = config.length_unit_m;

    let ground = world.insert_body(RigidBodyBuilder::fixed());
    world.insert_collider(
        ColliderBuilder::cuboid(
            config.ground_half_extent_m,
            config.ground_half_extent_m,
            0.5,
        )
        .translation(Vector::new(0.0, 0.0, -0.5))
        .friction(config.ground_friction),
        Some(ground),
    );
    world
}

/// Inserts the checked URDF by the configuration's topology (one multibody, one per
/// leg with the coxa joints impulse joints, or impulse joints only) and finds the base,
/// the leg joints and the feet in what the loader produced.
fn insert_robot(
    world: &mut PhysicsWorld,
    desc: &RobotDescription,
    config: &SimConfig,
) -> Result<RobotHandles, SimError> {
    let mut collider_blueprint = ColliderBuilder::default()
        .density(0.0)
        .friction(config.robot_friction);
    if config.topology != Topology::SingleMultibody {
        // The multibody's DISABLE_SELF_CONTACTS, for links that are not one multibody:
        // robot colliders (group 2) touch everything but each other.
        collider_blueprint = collider_blueprint.collision_groups(InteractionGroups::new(
            Group::GROUP_2,
            !Group::GROUP_2,
            InteractionTestMode::And,
        ));
    }
    let options = UrdfLoaderOptions {
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        collider_blueprint,
        ..Default::default()
    };
    if desc.urdf.links.len() > MAX_SIM_LINKS {
        return Err(SimError::Loader {
            what: format!(
                "the URDF has {} links, more than the {MAX_SIM_LINKS} the simulator builds",
                desc.urdf.links.len()
            ),
        });
    }
    // rapier3d-urdf panics on a joint naming a missing link: check the graph
    // (and every number) again here, since a description's fields are public.
    robot_urdf::check_urdf(&desc.urdf)?;
    let urdf_robot = UrdfRobot::from_robot(&desc.urdf, options, Path::new("."));
    // Map URDF link/joint indices to what the loader produced.
    let link_urdf_index: Vec<usize> = urdf_robot.links.iter().map(|l| l.urdf_link_index).collect();
    let joint_urdf_index: Vec<usize> = urdf_robot
        .joints
        .iter()
        .map(|j| j.urdf_joint_index)
        .collect();
    let collider_counts: Vec<usize> = urdf_robot.links.iter().map(|l| l.colliders.len()).collect();
    let frames: Vec<(Pose, Pose)> = urdf_robot
        .joints
        .iter()
        .map(|j| (j.joint.local_frame1, j.joint.local_frame2))
        .collect();
    // Loader joint index by URDF joint name, built once (linear in the joints).
    let loader_joint: HashMap<&str, usize> = joint_urdf_index
        .iter()
        .enumerate()
        .filter_map(|(k, &i)| Some((desc.urdf.joints.get(i)?.name.as_str(), k)))
        .collect();
    let leg_joint = |leg: usize, role: usize| -> Result<usize, SimError> {
        let name = &desc.mapping.joints[leg][role];
        loader_joint
            .get(name.as_str())
            .copied()
            .ok_or_else(|| SimError::Loader {
                what: format!(
                    "leg {}: joint `{name}` is not among the loader's joints (merged away?)",
                    Leg::ALL[leg]
                ),
            })
    };
    let handles = match config.topology {
        Topology::SingleMultibody => {
            let h = urdf_robot.insert_using_multibody_joints(
                &mut world.bodies,
                &mut world.colliders,
                &mut world.multibody_joints,
                UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
            );
            map_joints(h, Inserted::Multibody)
        }
        Topology::ImpulseJoints => {
            let h = urdf_robot.insert_using_impulse_joints(
                &mut world.bodies,
                &mut world.colliders,
                &mut world.impulse_joints,
            );
            map_joints(h, Inserted::Impulse)
        }
        Topology::LegMultibodies => {
            let mut coxa = vec![false; frames.len()];
            for leg in 0..6 {
                coxa[leg_joint(leg, 0)?] = true;
            }
            insert_leg_multibodies(world, urdf_robot, &coxa)
        }
    };
    // Loader link index by URDF link name, built once (linear in the links).
    let loader_link: HashMap<&str, usize> = link_urdf_index
        .iter()
        .enumerate()
        .filter_map(|(k, &i)| Some((desc.urdf.links.get(i)?.name.as_str(), k)))
        .collect();
    let link_handle = |name: &str| loader_link.get(name).copied();
    let base_idx = link_handle(&desc.base_link).ok_or(SimError::Loader {
        what: "the base link has no body".into(),
    })?;
    let joint_ref = |k: usize| -> Option<JointRef> {
        match handles.joints[k].joint {
            Inserted::Impulse(h) => Some(JointRef::Impulse(h)),
            Inserted::Multibody(None) => None,
            Inserted::Multibody(Some(_)) => {
                let link = world
                    .multibody_joints
                    .rigid_body_link(handles.joints[k].link2)
                    .expect("inserted as a multibody joint");
                Some(JointRef::Link {
                    multibody: link.multibody,
                    id: link.id,
                })
            }
        }
    };
    let mut joints = [[JointRef::Impulse(ImpulseJointHandle::invalid()); 3]; 6];
    for leg in 0..6 {
        for role in 0..3 {
            let k = leg_joint(leg, role)?;
            joints[leg][role] = joint_ref(k).ok_or_else(|| SimError::Loader {
                what: format!(
                    "leg {}: joint `{}` would close a kinematic loop",
                    Leg::ALL[leg],
                    desc.mapping.joints[leg][role]
                ),
            })?;
        }
    }
    let mut multibodies: Vec<MultibodyIndex> = Vec::new();
    for j in joints.iter().flatten() {
        if let JointRef::Link { multibody, .. } = *j
            && !multibodies.contains(&multibody)
        {
            multibodies.push(multibody);
        }
    }
    let tree = handles
        .joints
        .iter()
        .zip(&frames)
        .enumerate()
        .filter_map(|(k, (j, &(frame1, frame2)))| {
            Some(TreeJoint {
                body1: j.link1,
                body2: j.link2,
                frame1,
                frame2,
                joint: joint_ref(k)?,
            })
        })
        .collect();
    let mut feet = [ColliderHandle::invalid(); 6];
    for leg in 0..6 {
        let missing = |what: &str| SimError::Loader {
            what: format!(
                "leg {}: {what} of tibia link `{}`",
                Leg::ALL[leg],
                desc.tibia_links[leg]
            ),
        };
        let idx = link_handle(&desc.tibia_links[leg]).ok_or_else(|| missing("no body"))?;
        // Colliders are created in <collision> order (the loader keeps them all for primitives).
        debug_assert_eq!(collider_counts[idx], handles.links[idx].colliders.len());
        feet[leg] = handles.links[idx]
            .colliders
            .get(desc.foot_collision_index[leg])
            .ok_or_else(|| missing("no foot collider"))?
            .handle;
    }
    Ok(RobotHandles {
        base: handles.links[base_idx].body,
        joints,
        multibodies,
        feet,
        colliders: handles
            .links
            .iter()
            .flat_map(|l| l.colliders.iter().map(|c| c.handle))
            .collect(),
        link_bodies: handles
            .links
            .iter()
            .zip(&link_urdf_index)
            .map(|(l, &i)| (desc.urdf.links[i].name.clone(), l.body))
            .collect(),
        tree,
    })
}

/// The loader's handles with each joint's handle mapped.
fn map_joints<H>(h: UrdfRobotHandles<H>, f: impl Fn(H) -> Inserted) -> UrdfRobotHandles<Inserted> {
    UrdfRobotHandles {
        links: h.links,
        joints: h
            .joints
            .into_iter()
            .map(|j| UrdfJointHandle {
                joint: f(j.joint),
                link1: j.link1,
                link2: j.link2,
            })
            .collect(),
    }
}

/// Inserts the robot's links as the loader does, the joints marked in `impulse` (the
/// coxa joints) as impulse joints and every other as a multibody joint: one multibody
/// per leg, rooted at its coxa link, with self-contacts off.
fn insert_leg_multibodies(
    world: &mut PhysicsWorld,
    robot: UrdfRobot,
    impulse: &[bool],
) -> UrdfRobotHandles<Inserted> {
    let links: Vec<UrdfLinkHandle> = robot
        .links
        .into_iter()
        .map(|link| {
            let body = world.bodies.insert(link.body);
            let colliders = link
                .colliders
                .into_iter()
                .map(|co| UrdfColliderHandle {
                    handle: world.colliders.insert_with_parent(
                        co.collider,
                        body,
                        &mut world.bodies,
                    ),
                    visual: co.visual,
                })
                .collect();
            UrdfLinkHandle { body, colliders }
        })
        .collect();
    let joints = robot
        .joints
        .into_iter()
        .enumerate()
        .map(|(k, j)| {
            let (link1, link2) = (links[j.link1].body, links[j.link2].body);
            let joint = if impulse[k] {
                Inserted::Impulse(world.impulse_joints.insert(link1, link2, j.joint, false))
            } else {
                let h = world.multibody_joints.insert(link1, link2, j.joint, false);
                if let Some(h) = h {
                    let (mb, _) = world.multibody_joints.get_mut(h).expect("just inserted");
                    mb.set_self_contacts_enabled(false);
                }
                Inserted::Multibody(h)
            };
            UrdfJointHandle {
                joint,
                link1,
                link2,
            }
        })
        .collect();
    UrdfRobotHandles { links, joints }
}

/// A multibody of the robot. Built in `Sim::new` and never removed, so its absence is a
/// bug, not bad input. A free function so callers can borrow other fields alongside.
fn robot_mut(joints: &mut MultibodyJointSet, index: MultibodyIndex) -> &mut Multibody {
    joints.get_multibody_mut(index).expect("robot multibody")
}
