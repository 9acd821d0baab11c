//! The three rapier topologies of one robot (`Topology`): each built right, each
//! standing and walking through the same `Sim` and `Walker`.

use gait_core::{BodyCommand, Gait, GaitMode};
use sim_rapier::{
    RobotDescription, Sim, SimConfig, SimError, Summary, Topology, Walker, WalkerConfig,
};

use crate::stand::standing_pose;

/// Solver iterations (substeps) per 1/240 s step for impulse joints. At the default's 2
/// the robot cannot stand: its light links' joints, solved iteratively against the 1 kg
/// base, come apart (*measured*, standing 2 s: axis gap 0.46 rad, femurs folding to
/// +0.67 rad from -0.81); at 8 the gap is 0.03 rad, at 16 0.004 rad.
const IMPULSE_SOLVER_ITERATIONS: usize = 16;

/// The default configuration in `topology`, with the armature it can take (none for
/// impulse joints, which have none in rapier) and, for impulse joints,
/// [`IMPULSE_SOLVER_ITERATIONS`].
fn sim_config(topology: Topology) -> SimConfig {
    let mut config = SimConfig {
        topology,
        ..SimConfig::default()
    };
    if topology == Topology::ImpulseJoints {
        config.servo.armature_kg_m2 = 0.0;
        config = config
            .with_dt(config.dt_s, IMPULSE_SOLVER_ITERATIONS)
            .unwrap();
    }
    config
}

/// Walks `gait` forward at 0.15 m/s for `seconds` in `topology`.
fn walk(topology: Topology, gait: Gait, seconds: f64) -> (Summary, Walker) {
    let mut config = WalkerConfig::default();
    config.engine.mode = GaitMode::Fixed(gait);
    config.sim = sim_config(topology);
    let mut w = Walker::new(RobotDescription::hexapod().unwrap(), config).unwrap();
    w.run(BodyCommand::new(0.15, 0.0, 0.0).unwrap(), seconds)
        .unwrap_or_else(|e| panic!("{}: {e}", topology.name()));
    (w.summary(), w)
}

#[test]
fn topology_names_round_trip() {
    for t in Topology::ALL {
        assert_eq!(Topology::from_name(t.name()), Some(t));
    }
    assert_eq!(Topology::ALL[0], Topology::default());
    assert_eq!(SimConfig::default().topology, Topology::SingleMultibody);
    assert_eq!(Topology::from_name("Single"), None);
    assert_eq!(Topology::from_name(""), None);
}

#[test]
fn impulse_joints_with_an_armature_are_refused_by_name() {
    let d = RobotDescription::hexapod().unwrap();
    let pose = standing_pose(&d);
    let config = SimConfig {
        topology: Topology::ImpulseJoints,
        ..SimConfig::default()
    };
    assert!(config.servo.armature_kg_m2 > 0.0);
    let Err(e) = Sim::new(d.clone(), config, pose) else {
        panic!("impulse joints with an armature built");
    };
    assert!(
        matches!(
            e,
            SimError::BadParameter {
                name: "servo.armature_kg_m2",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("servo.armature_kg_m2"), "{e}");
    // Also when retimed, and through the walker.
    assert!(config.with_dt(1.0 / 480.0, 1).is_err());
    let wc = WalkerConfig {
        sim: config,
        ..WalkerConfig::default()
    };
    assert!(matches!(
        Walker::new(d.clone(), wc),
        Err(SimError::BadParameter {
            name: "servo.armature_kg_m2",
            ..
        })
    ));
    // Leg multibodies take it (on the femur and tibia joints), as does one multibody.
    for topology in [Topology::SingleMultibody, Topology::LegMultibodies] {
        let config = SimConfig {
            topology,
            ..SimConfig::default()
        };
        Sim::new(d.clone(), config, pose).unwrap();
    }
}

#[test]
fn every_topology_builds_the_same_standing_robot() {
    let d = RobotDescription::hexapod().unwrap();
    let pose = standing_pose(&d);
    let reference = Sim::new(d.clone(), sim_config(Topology::SingleMultibody), pose).unwrap();
    let reference_poses = reference.link_poses();
    for topology in [Topology::LegMultibodies, Topology::ImpulseJoints] {
        let sim = Sim::new(d.clone(), sim_config(topology), pose).unwrap();
        let name = topology.name();
        // The angles read back through each topology's own joints.
        for (a, p) in sim
            .joint_angles_rad()
            .iter()
            .flatten()
            .zip(pose.iter().flatten())
        {
            assert!((a - p).abs() < 1e-5, "{name}: joint reads {a}, posed {p}");
        }
        assert_eq!(sim.joint_velocities_rad_s(), [[0.0; 3]; 6], "{name}");
        // Every link where the single multibody puts it.
        let poses = sim.link_poses();
        assert_eq!(poses.len(), reference_poses.len(), "{name}");
        for ((n, p), (rn, rp)) in poses.iter().zip(&reference_poses) {
            assert_eq!(n, rn);
            let dist = (p.translation - rp.translation).length();
            assert!(dist < 1e-5, "{name}: link {n} {dist} m off");
            // 2 asin |vector part| of the difference (`angle_between`'s acos is coarse in
            // f32 near zero: a difference of one ulp in the dot product reads 1e-3 rad).
            let angle = 2.0 * (p.rotation.inverse() * rp.rotation).xyz().length();
            assert!(angle < 1e-4, "{name}: link {n} turned {angle} rad");
        }
        assert_eq!(
            sim.max_joint_gap(),
            Default::default(),
            "{name}: no step yet"
        );
    }
}

#[test]
fn every_topology_stands_with_its_weight_on_its_feet() {
    let d = RobotDescription::hexapod().unwrap();
    let pose = standing_pose(&d);
    for topology in Topology::ALL {
        let name = topology.name();
        let mut sim = Sim::new(d.clone(), sim_config(topology), pose).unwrap();
        let z0 = sim.body_state().position_world_m[2];
        for _ in 0..240 {
            sim.step().unwrap();
        }
        sim.take_mean_foot_forces_n();
        for _ in 0..240 {
            sim.step().unwrap();
        }
        let z = sim.body_state().position_world_m[2];
        assert!(
            (z - z0).abs() < 0.05 * z0,
            "{name}: sagged from {z0} to {z}"
        );
        let weight_n = sim.total_mass_kg() * 9.81;
        // Averaged over the second second: impulse joints keep the standing robot
        // bouncing on its feet (*measured* at 16 iterations: the summed foot force swings
        // between 0 and 49 N, the base by about 3 mm), so one step's forces need not
        // add up to the weight.
        let total: f32 = sim.take_mean_foot_forces_n().iter().sum();
        assert!(
            (total - weight_n).abs() < 0.1 * weight_n,
            "{name}: feet carry {total} N of {weight_n} N"
        );
        for (a, p) in sim
            .joint_angles_rad()
            .iter()
            .flatten()
            .zip(pose.iter().flatten())
        {
            assert!(
                (a - p).abs() < 0.05,
                "{name}: joint held at {a}, commanded {p}"
            );
        }
        let gap = sim.max_joint_gap();
        if topology == Topology::SingleMultibody {
            assert_eq!(gap, Default::default());
        }
        println!("{name}: stands at {z} m, feet carry {total} N, gap {gap:?}");
    }
}

#[test]
fn every_topology_walks_the_tripod_forward() {
    for topology in Topology::ALL {
        let name = topology.name();
        let (s, w) = walk(topology, Gait::tripod(), 6.0);
        let gap = w.sim().max_joint_gap();
        let duty = s.duty_factor_measured.iter().sum::<f64>() / 6.0;
        println!(
            "{name}: {} m/s, duty {duty}, height {} +- {}, gap {gap:?}",
            s.mean_speed_m_s, s.mean_height_m, s.height_std_m
        );
        assert_eq!(s.falls, 0, "{name}");
        // Measured: single 0.142 m/s, legs 0.063, impulse (16 iterations) 0.132.
        assert!(
            (0.05..0.2).contains(&s.mean_speed_m_s),
            "{name}: {} m/s",
            s.mean_speed_m_s
        );
        assert!((duty - 0.5).abs() < 0.1, "{name}: duty factor {duty}");
        let h = s.nominal_height_m;
        assert!(
            s.height_range_m[0] > 0.85 * h && s.height_range_m[1] < 1.15 * h,
            "{name}: {:?} vs {h}",
            s.height_range_m
        );
        assert!(s.heading_change_deg.abs() < 5.0, "{name}");
        if topology == Topology::SingleMultibody {
            assert_eq!(
                gap,
                Default::default(),
                "{name}: a multibody joint has no gap"
            );
        } else {
            // Measured over the 6 s: legs 0.63 mm and 10.3 mrad, impulse 0.10 mm and
            // 9.5 mrad (at 2 iterations instead of 16 the impulse robot folds up).
            assert!(gap.anchor_m < 1.5e-3, "{name}: {gap:?}");
            assert!(gap.axis_rad < 0.02, "{name}: {gap:?}");
        }
    }
}
