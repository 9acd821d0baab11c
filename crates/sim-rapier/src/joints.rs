//! Where a servo joint lives in rapier, and the few things the simulator does with
//! one, the same for every [`Topology`](crate::Topology): a multibody link (reduced
//! coordinates: the angle is the joint's coordinate) or an impulse joint between two
//! rigid bodies (full coordinates: the angle is read from the bodies' relative pose
//! about the joint axis, through the joint's two frames).

use rapier3d::prelude::*;

/// One revolute servo joint (rotation about its frames' x axis, rapier's `AngX`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum JointRef {
    /// Link `id` of multibody `multibody`: its joint is the link's joint to its parent.
    Link {
        /// The multibody.
        multibody: MultibodyIndex,
        /// The link's id in it.
        id: usize,
    },
    /// An impulse joint.
    Impulse(ImpulseJointHandle),
}

/// How far an impulse joint has come apart: the distance between its two anchors
/// and the angle between its two rotation axes (both zero for a multibody joint).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointGap {
    /// Distance between the joint's anchors on its two bodies, metres.
    pub anchor_m: f32,
    /// Angle between the joint's axis on its two bodies, radians.
    pub axis_rad: f32,
}

impl JointGap {
    /// The larger of each field.
    pub fn max(self, other: Self) -> Self {
        Self {
            anchor_m: self.anchor_m.max(other.anchor_m),
            axis_rad: self.axis_rad.max(other.axis_rad),
        }
    }
}

/// Built in `Sim::new` and never removed, so their absence is a bug, not bad input.
const BUILT: &str = "robot joint built in Sim::new";

/// A robot multibody and one of its links.
fn link(
    world: &PhysicsWorld,
    multibody: MultibodyIndex,
    id: usize,
) -> (&Multibody, &MultibodyLink) {
    let mb = world
        .multibody_joints
        .get_multibody(multibody)
        .expect(BUILT);
    (mb, mb.link(id).expect(BUILT))
}

impl JointRef {
    /// The joint's description, to set its motor and limits.
    pub(crate) fn data_mut<'a>(&self, world: &'a mut PhysicsWorld) -> &'a mut GenericJoint {
        match *self {
            JointRef::Link { multibody, id } => {
                let mb = world
                    .multibody_joints
                    .get_multibody_mut(multibody)
                    .expect(BUILT);
                &mut mb.link_mut(id).expect(BUILT).joint.data
            }
            JointRef::Impulse(h) => &mut world.impulse_joints.get_mut(h, false).expect(BUILT).data,
        }
    }

    /// The joint angle, radians, in rapier's sign (about the joint frames' x axis).
    pub(crate) fn angle(&self, world: &PhysicsWorld) -> f32 {
        match *self {
            JointRef::Link { multibody, id } => link(world, multibody, id).1.joint.coords()[3],
            JointRef::Impulse(h) => {
                let (r1, r2) = self.frame_rotations(world, h);
                twist_about_x(r1.inverse() * r2)
            }
        }
    }

    /// The joint velocity, rad/s, in rapier's sign.
    pub(crate) fn velocity(&self, world: &PhysicsWorld) -> f32 {
        match *self {
            JointRef::Link { multibody, id } => {
                let (mb, l) = link(world, multibody, id);
                mb.joint_velocity(l)[0]
            }
            JointRef::Impulse(h) => {
                let j = world.impulse_joints.get(h).expect(BUILT);
                let (b1, b2) = (&world.bodies[j.body1()], &world.bodies[j.body2()]);
                let axis = (b1.position().rotation * j.data.local_frame1.rotation) * Vector::X;
                (b2.angvel() - b1.angvel()).dot(axis)
            }
        }
    }

    /// How far the joint has come apart (zero for a multibody joint, which cannot).
    pub(crate) fn gap(&self, world: &PhysicsWorld) -> JointGap {
        let JointRef::Impulse(h) = *self else {
            return JointGap::default();
        };
        let j = world.impulse_joints.get(h).expect(BUILT);
        let (p1, p2) = (
            world.bodies[j.body1()].position(),
            world.bodies[j.body2()].position(),
        );
        let f1 = p1 * j.data.local_frame1;
        let f2 = p2 * j.data.local_frame2;
        let cos = (f1.rotation * Vector::X)
            .dot(f2.rotation * Vector::X)
            .clamp(-1.0, 1.0);
        JointGap {
            anchor_m: (f1.translation - f2.translation).length(),
            axis_rad: cos.acos(),
        }
    }

    /// World rotations of an impulse joint's two frames.
    fn frame_rotations(&self, world: &PhysicsWorld, h: ImpulseJointHandle) -> (Rotation, Rotation) {
        let j = world.impulse_joints.get(h).expect(BUILT);
        (
            world.bodies[j.body1()].position().rotation * j.data.local_frame1.rotation,
            world.bodies[j.body2()].position().rotation * j.data.local_frame2.rotation,
        )
    }
}

/// The angle of the twist of `r` about x (its swing-twist decomposition), in (-π, π]:
/// for a rotation purely about x, that rotation's angle.
pub(crate) fn twist_about_x(r: Rotation) -> f32 {
    let (x, w) = if r.w < 0.0 { (-r.x, -r.w) } else { (r.x, r.w) };
    2.0 * x.atan2(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twist_of_a_rotation_about_x_is_its_angle() {
        for a in [-3.0f32, -1.2, -0.3, 0.0, 0.4, 1.5, 3.1] {
            let r = Rotation::from_rotation_x(a);
            assert!((twist_about_x(r) - a).abs() < 1e-5, "{a}");
            // The same rotation as the other quaternion.
            let neg = Rotation::from_xyzw(-r.x, -r.y, -r.z, -r.w);
            assert!((twist_about_x(neg) - a).abs() < 1e-5, "{a}");
            // A swing about y or z does not change the twist.
            let swung = Rotation::from_rotation_y(0.01) * r;
            assert!((twist_about_x(swung) - a).abs() < 2e-3, "{a}");
        }
    }
}
