//! The robot starts standing and stays up; divergence is an error.

use sim_rapier::sim::leg_plane_ik;
use sim_rapier::{RobotDescription, Sim, SimConfig, SimError};

fn standing_pose(d: &RobotDescription) -> [[f32; 3]; 6] {
    let l = d.legs[0].segment_lengths_m;
    let [f, t] = leg_plane_ik(l, l[0] + 0.09, 0.078).unwrap();
    [[0.0, f, t]; 6]
}

#[test]
fn starts_standing_and_carries_its_weight() {
    let d = RobotDescription::hexapod().unwrap();
    let pose = standing_pose(&d);
    let mut sim = Sim::new(d, SimConfig::default(), pose).unwrap();
    let z0 = sim.body_state().position_m[2];
    // Standing height: the foot centre 0.078 m below the coxa plane plus the foot radius.
    assert!((z0 - 0.091).abs() < 0.002, "{z0}");
    for _ in 0..480 {
        sim.step().unwrap();
    }
    let s = sim.body_state();
    assert!(
        (s.position_m[2] - z0).abs() < 0.05 * z0,
        "sagged to {}",
        s.position_m[2]
    );
    assert!(s.roll_pitch_yaw_rad[0].abs() < 0.02 && s.roll_pitch_yaw_rad[1].abs() < 0.02);
    let contacts = sim.foot_contacts();
    // Six stiff legs are statically indeterminate: every foot touches, but the load
    // need not be shared evenly.
    assert!(
        contacts.iter().all(|c| c.normal_force_n > 0.0),
        "{contacts:?}"
    );
    assert!(
        contacts.iter().filter(|c| c.in_contact).count() >= 5,
        "{contacts:?}"
    );
    let weight_n = sim.total_mass_kg() * 9.81;
    let total: f32 = contacts.iter().map(|c| c.normal_force_n).sum();
    assert!(
        (total - weight_n).abs() < 0.1 * weight_n,
        "feet carry {total} N of {weight_n} N"
    );
    let angles = sim.joint_angles_rad();
    for (a, p) in angles.iter().flatten().zip(pose.iter().flatten()) {
        assert!((a - p).abs() < 0.05, "joint held at {a}, commanded {p}");
    }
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

#[test]
fn exploding_body_stops_with_an_error() {
    // Drop the robot from its standing pose with an absurd speed bound: the settling
    // motion alone exceeds it, so the divergence check must fire instead of running on.
    let d = RobotDescription::hexapod().unwrap();
    let pose = standing_pose(&d);
    let config = SimConfig {
        max_body_speed_m_s: 1e-4,
        ..SimConfig::default()
    };
    let mut sim = Sim::new(d, config, pose).unwrap();
    let err = (0..240).try_for_each(|_| sim.step()).unwrap_err();
    assert!(matches!(err, SimError::Diverged { .. }), "{err}");
}
