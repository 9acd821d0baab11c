//! Closed-loop walking in physics: the checks with physical tolerances.

use gait_core::{BodyCommand, Gait, GaitMode, Leg};
use sim_rapier::{RobotDescription, SimError, Summary, Walker, WalkerConfig};

/// The default walking command of the examples and tests: 0.15 m/s forward.
fn forward() -> BodyCommand {
    BodyCommand::new(0.15, 0.0, 0.0).unwrap()
}

/// The tripod checks on flat ground: at least 0.5 body lengths/s, no
/// fall, body height within 15 % of nominal, measured duty factor within 0.05
/// of nominal, drift under 5 deg.
fn assert_tripod_checks(s: &Summary) {
    assert!(
        s.mean_speed_body_lengths_s >= 0.5,
        "{} BL/s",
        s.mean_speed_body_lengths_s
    );
    assert_eq!(s.falls, 0);
    let h = s.nominal_height_m;
    assert!(
        s.height_range_m[0] > 0.85 * h && s.height_range_m[1] < 1.15 * h,
        "{:?} vs {h}",
        s.height_range_m
    );
    for (leg, d) in s.duty_factor_measured.iter().enumerate() {
        assert!((d - 0.5).abs() <= 0.05, "leg {leg} duty factor {d}");
    }
    assert!(
        s.heading_change_deg.abs() < 5.0,
        "drifted {} deg",
        s.heading_change_deg
    );
}

#[test]
fn tripod_walks_fast_level_and_straight_with_nominal_duty_factor() {
    let mut w = Walker::hexapod(Gait::tripod()).unwrap();
    w.run(forward(), 10.0).unwrap();
    assert_tripod_checks(&w.summary());
}

#[test]
fn fast_preset_walks_like_the_default_with_nominal_duty_factor() {
    let mut config = WalkerConfig::fast();
    config.engine.mode = GaitMode::Fixed(Gait::tripod());
    let mut w = Walker::new(RobotDescription::hexapod().unwrap(), config).unwrap();
    w.run(forward(), 10.0).unwrap();
    let s = w.summary();
    assert_eq!(s.physics_steps, 600);
    // The checks, as for the default. With one velocity pass per step instead
    // of the preset's eight the body bounces on its legs (height spread 4 mm), and with
    // the default's servo damping the lifting feet lag: either breaks the duty factor
    // or the spread below.
    assert_tripod_checks(&s);
    assert!(s.height_std_m < 1e-3, "height spread {} m", s.height_std_m);
}

#[test]
fn tetrapod_and_wave_walk_straight_without_falling() {
    for gait in [Gait::tetrapod(), Gait::wave()] {
        let mut w = Walker::hexapod(gait).unwrap();
        w.run(forward(), 10.0).unwrap();
        let s = w.summary();
        assert_eq!(s.falls, 0);
        assert!(
            s.heading_change_deg.abs() < 5.0,
            "{gait:?} drifted {} deg in 10 s",
            s.heading_change_deg
        );
        assert!(
            s.distance_m > 0.3,
            "{gait:?} walked only {} m",
            s.distance_m
        );
        // More feet down than the tripod: the measured duty factor is higher.
        assert!(s.duty_factor_measured.iter().sum::<f64>() / 6.0 > 0.6);
    }
}

/// A walker from `config` walking `gait` alone.
fn walker_of(mut config: WalkerConfig, gait: Gait) -> Walker {
    config.engine.mode = GaitMode::Fixed(gait);
    Walker::new(RobotDescription::hexapod().unwrap(), config).unwrap()
}

/// A walk of each gait at the default command for 10 s, with the default walker
/// (the accurate preset) but for `load_sharing` (m/s/N, `None`: the default).
fn walk_gait(gait: Gait, load_sharing: Option<f32>) -> Summary {
    let mut config = WalkerConfig::default();
    if let Some(g) = load_sharing {
        config.engine.load_sharing_m_s_n = g;
    }
    let mut w = walker_of(config, gait);
    w.run(forward(), 10.0).unwrap();
    w.summary()
}

/// The three gaits with their nominal duty factors, 1 - k/6 with k legs
/// swinging at once: the tripod 1/2, the tetrapod 2/3, the wave 5/6 (Wilson 1966).
fn gaits_with_nominal_duty() -> [(Gait, f64); 3] {
    [
        (Gait::tripod(), 0.5),
        (Gait::tetrapod(), 2.0 / 3.0),
        (Gait::wave(), 5.0 / 6.0),
    ]
}

/// Issue 13's duty factor target: each leg's measured duty factor (sensed by
/// load, a tenth of its share of the weight) within 0.05 of `nominal`.
fn assert_duty_within_0_05(gait: Gait, nominal: f64, s: &Summary) {
    for (leg, d) in s.duty_factor_measured.iter().enumerate() {
        assert!(
            (d - nominal).abs() <= 0.05,
            "{gait:?} leg {leg}: {:?}",
            s.duty_factor_measured
        );
    }
}

#[test]
fn every_gait_measures_its_nominal_duty_factor_within_0_05() {
    // Issue 13's target for the accurate preset.
    for (gait, nominal) in gaits_with_nominal_duty() {
        let s = walk_gait(gait, None);
        assert_eq!(s.falls, 0);
        assert_duty_within_0_05(gait, nominal, &s);
    }
}

#[test]
fn balanced_preset_passes_the_defaults_walking_checks() {
    // dt 1/60 s in two substeps, control at 60 Hz: the tripod's checks, every
    // gait's duty factor within 0.05 (worst leg measured: tripod 0.036, tetrapod
    // 0.021, wave 0.030; the fast preset's wave 0.084), no fall and no drift.
    for (gait, nominal) in gaits_with_nominal_duty() {
        let mut w = walker_of(WalkerConfig::balanced(), gait);
        // Control at 60 Hz: gait-core ticks every 1/60 s physics step.
        assert_eq!(w.control_dt_s(), 1.0 / 60.0);
        w.run(forward(), 10.0).unwrap();
        let s = w.summary();
        assert_eq!(s.physics_steps, 600);
        assert_eq!(s.falls, 0);
        assert!(
            s.heading_change_deg.abs() < 5.0,
            "{gait:?} drifted {} deg",
            s.heading_change_deg
        );
        assert_duty_within_0_05(gait, nominal, &s);
        if gait == Gait::tripod() {
            assert_tripod_checks(&s);
        }
    }
    // Yaw rates on the spot and while walking met within 20 %, as the default's.
    for (vx, yaw_rate) in [(0.0f32, 0.5f32), (0.0, -0.5), (0.1, 0.3)] {
        let command = BodyCommand::new(vx, 0.0, yaw_rate).unwrap();
        let w = walker_of(WalkerConfig::balanced(), Gait::tripod());
        let (measured, w) = measured_yaw_rate_with(w, command, 4.0);
        let rel = (measured - yaw_rate as f64).abs() / (yaw_rate as f64).abs();
        assert!(rel < 0.2, "yaw rate {measured} vs {yaw_rate}");
        assert_eq!(w.summary().falls, 0);
    }
}

#[test]
fn load_sharing_loads_the_waves_hind_legs() {
    // The wave on five feet: without load sharing each hind foot stands on
    // the ground unloaded for part of its stance (the body rests on the
    // others) and its measured duty factor is under 0.75; the walker's
    // default sharing (0.0005 m/s/N) brings both over 0.78 without shortening
    // any other leg's stance by more than 0.03, at the same speed and height.
    let (off, on) = (
        walk_gait(Gait::wave(), Some(0.0)),
        walk_gait(Gait::wave(), None),
    );
    let hind = [Leg::LH.index(), Leg::RH.index()];
    for i in hind {
        assert!(
            off.duty_factor_measured[i] < 0.75,
            "off: {:?}",
            off.duty_factor_measured
        );
        assert!(
            on.duty_factor_measured[i] > 0.78,
            "on: {:?}",
            on.duty_factor_measured
        );
    }
    for i in (0..6).filter(|i| !hind.contains(i)) {
        let (a, b) = (off.duty_factor_measured[i], on.duty_factor_measured[i]);
        assert!(b > a - 0.03, "leg {i}: {a} -> {b}");
    }
    assert_eq!(on.falls, 0);
    assert!((on.mean_speed_m_s - off.mean_speed_m_s).abs() < 0.005);
    assert!((on.mean_height_m - off.mean_height_m).abs() < 1e-3);
}

/// Measured mean yaw rate over `seconds` after a 2 s settling period.
fn measured_yaw_rate(command: BodyCommand, seconds: f64) -> (f64, Walker) {
    measured_yaw_rate_with(Walker::hexapod(Gait::tripod()).unwrap(), command, seconds)
}

fn measured_yaw_rate_with(mut w: Walker, command: BodyCommand, seconds: f64) -> (f64, Walker) {
    // Let the engine's acceleration limit settle before measuring.
    w.run(command, 2.0).unwrap();
    let yaw0 = w.sim().body_state().roll_pitch_yaw_rad[2] as f64;
    w.run(command, seconds).unwrap();
    let yaw1 = w.sim().body_state().roll_pitch_yaw_rad[2] as f64;
    (sim_rapier::metrics::wrap_rad(yaw1 - yaw0) / seconds, w)
}

#[test]
fn yaw_rate_command_on_the_spot_is_met_within_20_percent() {
    for yaw_rate in [0.5f32, -0.5] {
        let (measured, w) = measured_yaw_rate(BodyCommand::new(0.0, 0.0, yaw_rate).unwrap(), 4.0);
        let rel = (measured - yaw_rate as f64).abs() / (yaw_rate as f64).abs();
        assert!(rel < 0.2, "yaw rate {measured} vs {yaw_rate}");
        assert_eq!(w.summary().falls, 0);
        // On the spot: the body turns but does not wander off.
        assert!(w.summary().distance_m < 0.1, "{}", w.summary().distance_m);
    }
}

#[test]
fn heading_hold_turns_measurably_closer_to_the_command_than_open_loop() {
    let command = BodyCommand::new(0.1, 0.0, 0.3).unwrap();
    let open = WalkerConfig {
        heading_hold_gain_per_s: 0.0,
        ..WalkerConfig::default()
    };
    let open = Walker::new(RobotDescription::hexapod().unwrap(), open).unwrap();
    let (open_rate, _) = measured_yaw_rate_with(open, command, 4.0);
    let (held_rate, _) = measured_yaw_rate(command, 4.0);
    let (open_err, held_err) = ((open_rate - 0.3).abs(), (held_rate - 0.3).abs());
    // Measured: open loop 0.28 rad/s (7 % slow; 0.25 without the servo armature), held
    // 0.30 (under 1 %).
    assert!(open_err > 0.05 * 0.3, "open loop {open_rate} rad/s");
    assert!(
        held_err < 0.5 * open_err,
        "held {held_rate} vs open {open_rate} rad/s"
    );
}

#[test]
fn turning_while_walking_follows_the_yaw_rate_command() {
    // Open loop the feet slip and the body turns slower than commanded (0.28 rad/s for
    // 0.3); the walker's heading hold closes that gap.
    let (measured, w) = measured_yaw_rate(BodyCommand::new(0.1, 0.0, 0.3).unwrap(), 4.0);
    let rel = (measured - 0.3).abs() / 0.3;
    assert!(rel < 0.2, "yaw rate {measured} vs 0.3");
    assert_eq!(w.summary().falls, 0);
}

#[test]
fn gait_changes_while_walking_keep_the_robot_up() {
    let mut w = Walker::hexapod(Gait::tripod()).unwrap();
    w.run(forward(), 3.0).unwrap();
    w.set_gait(Gait::wave());
    w.run(forward(), 3.0).unwrap();
    w.set_gait(Gait::tetrapod());
    w.run(forward(), 3.0).unwrap();
    let s = w.summary();
    assert_eq!(s.falls, 0);
    assert!(s.distance_m > 0.9, "{}", s.distance_m);
}

#[test]
fn nan_command_is_a_typed_error() {
    let mut w = Walker::hexapod(Gait::tripod()).unwrap();
    let cmd = BodyCommand {
        vx_m_s: f32::NAN,
        vy_m_s: 0.0,
        yaw_rate_rad_s: 0.0,
    };
    assert!(matches!(
        w.tick(cmd),
        Err(SimError::NonFiniteCommand {
            field: "vx_m_s",
            ..
        })
    ));
    let too_fast = BodyCommand {
        vx_m_s: 5.0,
        vy_m_s: 0.0,
        yaw_rate_rad_s: 0.0,
    };
    assert!(matches!(w.tick(too_fast), Err(SimError::Gait(_))));
}

#[test]
fn yaw_rate_beyond_the_limit_is_an_error_not_a_clamp() {
    // The heading hold used to clamp these to the limit and turn at 0.6 rad/s.
    for yaw in [0.61f32, 5.0, 100.0, 1e30, -0.61] {
        let mut w = Walker::hexapod(Gait::tripod()).unwrap();
        let e = w
            .tick(BodyCommand::new(0.0, 0.0, yaw).unwrap())
            .unwrap_err();
        assert!(
            matches!(e, SimError::Gait(gait_core::Error::OutOfRange { .. })),
            "{yaw}: {e}"
        );
        assert!(e.to_string().contains("yaw rate"), "{e}");
        // Nothing happened, and the walker still walks.
        assert_eq!(w.sim().steps(), 0);
        w.tick(BodyCommand::new(0.0, 0.0, 0.6).unwrap()).unwrap();
    }
}

#[test]
fn run_length_must_be_finite_and_at_least_a_tick() {
    let mut w = Walker::hexapod(Gait::tripod()).unwrap();
    for seconds in [f64::NAN, -1.0, 0.0, f64::INFINITY, 1e-4] {
        assert!(
            matches!(
                w.run(forward(), seconds),
                Err(SimError::BadParameter {
                    name: "seconds",
                    ..
                })
            ),
            "{seconds}"
        );
    }
    assert_eq!(w.sim().steps(), 0);
}

#[test]
fn solver_iterations_and_control_period_have_upper_bounds() {
    let desc = RobotDescription::hexapod().unwrap();
    let mut config = WalkerConfig::default();
    config.sim.solver_iterations = sim_rapier::MAX_SOLVER_ITERATIONS + 1;
    assert!(matches!(
        Walker::new(desc.clone(), config),
        Err(SimError::BadParameter {
            name: "solver_iterations",
            ..
        })
    ));
    let config = WalkerConfig {
        physics_steps_per_control: u32::MAX,
        ..WalkerConfig::default()
    };
    assert!(matches!(
        Walker::new(desc, config),
        Err(SimError::BadParameter {
            name: "physics_steps_per_control",
            ..
        })
    ));
}

#[test]
fn a_diverged_or_closed_walker_stops_instead_of_stepping_on() {
    let mut config = WalkerConfig::default();
    // Any motion at all counts as exploding: the first tick diverges.
    config.sim.max_body_speed_m_s = 1e-6;
    let mut w = Walker::new(RobotDescription::hexapod().unwrap(), config).unwrap();
    assert!(matches!(w.tick(forward()), Err(SimError::Diverged { .. })));
    let steps = w.sim().steps();
    let e = w.tick(forward()).unwrap_err();
    assert!(matches!(e, SimError::Stopped { .. }), "{e}");
    assert!(e.to_string().contains("body exploded"), "{e}");
    assert_eq!(w.sim().steps(), steps, "a stopped walker does not step");
    // close() stops a healthy walker too.
    let mut w = Walker::hexapod(Gait::tripod()).unwrap();
    w.tick(forward()).unwrap();
    w.close().unwrap();
    assert!(matches!(w.tick(forward()), Err(SimError::Stopped { .. })));
    assert_eq!(w.stopped(), Some("closed"));
}

#[test]
fn walking_off_the_ground_is_reported_as_leaving_it() {
    let mut config = WalkerConfig::default();
    config.engine.mode = GaitMode::Fixed(Gait::tripod());
    config.sim.ground_half_extent_m = 0.6;
    let mut w = Walker::new(RobotDescription::hexapod().unwrap(), config).unwrap();
    let e = w
        .run(BodyCommand::new(0.2, 0.0, 0.0).unwrap(), 20.0)
        .unwrap_err();
    assert!(matches!(e, SimError::LeftGround { .. }), "{e}");
    assert!(e.to_string().contains("left the ground plane"), "{e}");
}
