//! Bad and random inputs: bad tick inputs and configurations are errors (a
//! tick's leaves the engine unchanged), and no command within the limits
//! gives an error, a NaN or a joint outside its limits.

use super::*;
use proptest::prelude::*;

#[test]
fn bad_tick_inputs_are_errors_and_leave_the_engine_unchanged() {
    let mut e = GaitEngine::new(EngineConfig::default()).unwrap();
    run(&mut e, &cmd(0.05, 0.0, 0.0), 1.0, DT);
    let before = e;
    for dt in [0.0, -0.01, f32::NAN, f32::INFINITY, 0.2] {
        assert!(matches!(
            e.tick(dt, &cmd(0.05, 0.0, 0.0)),
            Err(Error::OutOfRange { .. } | Error::NonFinite { .. })
        ));
    }
    for c in [
        BodyCommand {
            vx_m_s: f32::NAN,
            ..BodyCommand::ZERO
        },
        BodyCommand {
            vy_m_s: f32::INFINITY,
            ..BodyCommand::ZERO
        },
        BodyCommand {
            yaw_rate_rad_s: f32::NEG_INFINITY,
            ..BodyCommand::ZERO
        },
    ] {
        assert!(matches!(
            e.tick(DT, &Inputs::open_loop(c)),
            Err(Error::NonFinite { .. })
        ));
    }
    assert!(matches!(
        e.tick(DT, &cmd(5.0, 0.0, 0.0)),
        Err(Error::OutOfRange { .. })
    ));
    assert!(matches!(
        e.tick(DT, &cmd(0.0, 0.0, 9.0)),
        Err(Error::OutOfRange { .. })
    ));
    assert_eq!(e, before);
}

#[test]
fn bad_configurations_are_errors() {
    assert!(
        GaitEngine::new(EngineConfig {
            stand_height_m: f32::NAN,
            ..EngineConfig::default()
        })
        .is_err()
    );
    assert!(matches!(
        GaitEngine::new(EngineConfig {
            foot_radius_m: 0.5,
            ..EngineConfig::default()
        }),
        Err(Error::Kinematics { .. })
    ));
    // A lift crispness outside [0, 1] names itself; one the legs cannot
    // follow (a parabola lifts the foot high at the inner edge of the
    // PhantomX workspace) is a kinematics error, not a clamp.
    for c in [-0.1, 1.5, f32::NAN] {
        let r = GaitEngine::new(EngineConfig {
            lift_crispness: c,
            ..EngineConfig::default()
        });
        assert!(
            matches!(
                r,
                Err(Error::OutOfRange {
                    what: "lift crispness",
                    ..
                } | Error::NonFinite {
                    what: "lift crispness",
                    ..
                })
            ),
            "{c}: {r:?}"
        );
    }
    assert!(matches!(
        GaitEngine::new(EngineConfig {
            lift_crispness: 1.0,
            ..EngineConfig::default()
        }),
        Err(Error::Kinematics { .. })
    ));
    assert!(GaitEngine::with_phases(EngineConfig::default(), [f32::NAN; 6]).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Random command sequences within the limits, random time steps, any
    /// gait or the speed-driven mode: never an error, never NaN, joint
    /// limits held, at least three feet down.
    #[test]
    fn random_commands_keep_joint_limits_and_no_nan(
        commands in proptest::collection::vec((-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, 0.001f32..0.03, 20usize..200), 1..12),
        mode in 0usize..4,
        switch in 0usize..4,
    ) {
        let modes = [GaitMode::Fixed(Gait::tripod()), GaitMode::Fixed(Gait::tetrapod()), GaitMode::Fixed(Gait::wave()), GaitMode::SpeedDriven];
        let cfg = EngineConfig { mode: modes[mode], ..EngineConfig::default() };
        let lim = cfg.limits;
        let mut e = GaitEngine::new(cfg).unwrap();
        for (k, (a, b, w, dt, n)) in commands.into_iter().enumerate() {
            // Scale into the allowed disc of speeds.
            let s = math::hypot(a, b).max(1.0) * 1.001;
            let c = cmd(a / s * lim.max_speed_m_s, b / s * lim.max_speed_m_s, w * lim.max_yaw_rate_rad_s);
            if k == 2 {
                e.set_mode(modes[switch]);
            }
            for _ in 0..n {
                let o = e.tick(dt, &c);
                prop_assert!(o.is_ok(), "{o:?}");
                let o = o.unwrap();
                prop_assert!(stance_count(o) >= 3);
                for (leg, q) in Leg::ALL.iter().zip(o.joint_angles_rad.iter()) {
                    let g = cfg.geometry.leg(*leg);
                    for (j, a) in q.iter().enumerate() {
                        prop_assert!(a.is_finite());
                        prop_assert!(g.limits[j].contains(*a));
                    }
                }
                prop_assert!(o.phase.iter().all(|p| (0.0..1.0).contains(p)));
            }
        }
    }
}

/// Every limit and every scalar parameter: NaN and a value past each end of
/// its range are errors that name the parameter (a check that is skipped,
/// or a range end moved, lets one through).
#[test]
fn each_parameter_out_of_its_range_is_an_error_naming_it() {
    type Set = fn(&mut EngineConfig, f32);
    let cases: [(&str, Set, f32, f32); 20] = [
        (
            "max speed (m/s)",
            |c, v| c.limits.max_speed_m_s = v,
            1e-4,
            100.0,
        ),
        (
            "max yaw rate (rad/s)",
            |c, v| c.limits.max_yaw_rate_rad_s = v,
            1e-4,
            100.0,
        ),
        (
            "max acceleration (m/s^2)",
            |c, v| c.limits.max_accel_m_s2 = v,
            1e-4,
            1e4,
        ),
        (
            "max yaw acceleration (rad/s^2)",
            |c, v| c.limits.max_yaw_accel_rad_s2 = v,
            1e-4,
            1e4,
        ),
        ("stand height (m)", |c, v| c.stand_height_m = v, 1e-3, 10.0),
        ("foot radius (m)", |c, v| c.foot_radius_m = v, 1e-3, 10.0),
        ("lift height (m)", |c, v| c.lift_height_m = v, 0.0, 10.0),
        ("lift crispness", |c, v| c.lift_crispness = v, 0.0, 1.0),
        ("max stride (m)", |c, v| c.max_stride_m = v, 1e-3, 10.0),
        (
            "min frequency (Hz)",
            |c, v| c.min_frequency_hz = v,
            0.01,
            20.0,
        ),
        (
            "frequency rate (Hz/s)",
            |c, v| c.max_frequency_rate_hz_s = v,
            0.01,
            1e4,
        ),
        (
            "swing duration (s)",
            |c, v| c.swing_duration_s = v,
            0.01,
            10.0,
        ),
        ("min swing (s)", |c, v| c.min_swing_s = v, 0.01, 10.0),
        (
            "load sharing (m/s/N)",
            |c, v| c.load_sharing_m_s_n = v,
            0.0,
            1.0,
        ),
        (
            "load sharing depth (m)",
            |c, v| c.load_sharing_max_m = v,
            0.0,
            1.0,
        ),
        ("coupling (cycles/s)", |c, v| c.coupling_hz = v, 0.0, 100.0),
        (
            "max phase correction",
            |c, v| c.max_phase_correction = v,
            0.0,
            0.9,
        ),
        (
            "transition (cycles)",
            |c, v| c.transition_cycles = v,
            0.05,
            100.0,
        ),
        (
            "max lift-off delay (cycles)",
            |c, v| c.max_liftoff_delay_cycles = v,
            0.0,
            1.0,
        ),
        (
            "five-leg turn (rad)",
            |c, v| c.five_leg_turn_rad = v,
            0.0,
            0.6,
        ),
    ];
    for (name, set, lo, hi) in cases {
        for bad in [f32::NAN, lo - 0.01 * (hi - lo).max(1e-3), hi * 1.01 + 1e-3] {
            let mut cfg = EngineConfig::default();
            set(&mut cfg, bad);
            let r = GaitEngine::new(cfg);
            assert!(
                matches!(
                    r,
                    Err(Error::OutOfRange { what, .. } | Error::NonFinite { what, .. }) if what == name
                ),
                "{name} = {bad}: {r:?}"
            );
        }
    }
}

/// The workspace check covers every direction of the stride disc: a stride
/// every foot reaches straight ahead (on the ground, raised as after an
/// early touch-down, and on the swing back from there) but not in some other
/// direction is refused; a check of one direction only accepts it.
#[test]
fn a_stride_out_of_reach_in_another_direction_is_an_error() {
    let cfg = EngineConfig::default();
    let n = crate::config::neutral_feet(&cfg);
    let g = &cfg.geometry;
    let ahead_ok = |r: f32| {
        Leg::ALL.iter().all(|&leg| {
            let p = n[leg.index()];
            [
                0.0,
                crate::touchdown::EARLY_TOUCHDOWN_LIFT * cfg.lift_height_m,
            ]
            .iter()
            .all(|dz| {
                let edge = [p[0] + r, p[1], p[2] + dz];
                let back = [p[0] - 0.5 * r, p[1], p[2]];
                g.inverse(leg, edge).is_ok()
                    && (1..20).all(|i| {
                        let q = crate::trajectory::swing_point(
                            edge,
                            back,
                            cfg.lift_height_m,
                            cfg.lift_crispness,
                            i as f32 / 20.0,
                        );
                        g.inverse(leg, q).is_ok()
                    })
            })
        })
    };
    let mut r = cfg.max_stride_m;
    while ahead_ok(r + 0.001) && r < 0.3 {
        r += 0.001;
    }
    assert!(r > cfg.max_stride_m + 0.005, "no margin ahead: {r}");
    let big = EngineConfig {
        max_stride_m: r,
        ..cfg
    };
    assert!(
        matches!(GaitEngine::new(big), Err(Error::Kinematics { .. })),
        "stride {r} m"
    );
}
