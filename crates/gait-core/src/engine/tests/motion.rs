//! Foot and body motion: stance lines, swing curves, turning, acceleration limits.

use super::*;

#[test]
fn stance_is_a_straight_line_on_the_ground_and_swing_lifts_crisply() {
    let mut e = GaitEngine::new(EngineConfig::default()).unwrap();
    let walk = cmd(0.1, 0.03, 0.0);
    run(&mut e, &walk, 3.0, DT);
    let outs = run(&mut e, &walk, 4.0, DT);
    let ground_z = e.neutral_feet_m()[0][2];
    let lift = e.config().lift_height_m;
    for i in 0..6 {
        // Split the timeline into stance and swing runs.
        let mut start = 0;
        for t in 1..=outs.len() {
            if t < outs.len() && outs[t].stance[i] == outs[start].stance[i] {
                continue;
            }
            let seg = &outs[start..t];
            let first = start > 0;
            let last = t < outs.len();
            start = t;
            if !(first && last) || seg.len() < 5 {
                continue;
            }
            let p0 = seg[0].foot_body_m[i];
            let p1 = seg[seg.len() - 1].foot_body_m[i];
            if seg[0].stance[i] {
                let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
                let len = math::hypot(dx, dy);
                assert!(len > 0.01);
                // Against the walking direction.
                assert!(dx < 0.0 && dy < 0.0);
                for o in seg {
                    let p = o.foot_body_m[i];
                    assert!((p[2] - ground_z).abs() < 1e-6);
                    let off = ((p[0] - p0[0]) * dy - (p[1] - p0[1]) * dx) / len;
                    assert!(off.abs() < 1e-5, "stance off the line by {off}");
                }
            } else {
                let top = seg
                    .iter()
                    .map(|o| o.foot_body_m[i][2])
                    .fold(f32::MIN, f32::max);
                assert!((top - (ground_z + lift)).abs() < 0.004, "peak {top}");
                // Lift-off and touch-down at 4 c lift / swing time, the
                // crisp-contact speed of the lift profile, and vertically.
                let swing_s = seg.len() as f32 * DT;
                let c = e.config().lift_crispness;
                let vz_expect = 4.0 * c * lift / swing_s;
                let vz_start = (seg[1].foot_body_m[i][2] - seg[0].foot_body_m[i][2]) / DT;
                let vz_end = (seg[seg.len() - 1].foot_body_m[i][2]
                    - seg[seg.len() - 2].foot_body_m[i][2])
                    / DT;
                assert!(
                    (vz_start - vz_expect).abs() < 0.25 * vz_expect
                        && (vz_end + vz_expect).abs() < 0.25 * vz_expect,
                    "vz {vz_start} {vz_end}, expected +-{vz_expect}"
                );
                let vx_start = (seg[1].foot_body_m[i][0] - seg[0].foot_body_m[i][0]) / DT;
                assert!(
                    vx_start.abs() < 0.1 * vz_expect,
                    "vx at lift-off {vx_start}"
                );
                // Swing moves forward (with the walk).
                assert!(p1[0] > p0[0]);
            }
        }
    }
}

#[test]
fn turning_on_the_spot_moves_stance_feet_around_the_body_centre() {
    let mut e = GaitEngine::new(EngineConfig::default()).unwrap();
    let turn = cmd(0.0, 0.0, 0.5);
    run(&mut e, &turn, 3.0, DT);
    let outs = run(&mut e, &turn, 3.0, DT);
    let neutral = *e.neutral_feet_m();
    let mut checked = 0;
    for w in outs.windows(2) {
        for (i, n) in neutral.iter().enumerate() {
            if w[0].stance[i] && w[1].stance[i] {
                let v = [
                    (w[1].foot_body_m[i][0] - w[0].foot_body_m[i][0]) / DT,
                    (w[1].foot_body_m[i][1] - w[0].foot_body_m[i][1]) / DT,
                ];
                // Ground seen from a body turning left moves clockwise: v = -ω × p.
                let want = [0.5 * n[1], -0.5 * n[0]];
                assert!(
                    (v[0] - want[0]).abs() < 1e-3 && (v[1] - want[1]).abs() < 1e-3,
                    "{v:?} vs {want:?}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 1000);
    // The body turns at the commanded rate and does not translate.
    assert!(
        outs.iter()
            .all(|o| o.velocity.speed_m_s() == 0.0 && o.velocity.yaw_rate_rad_s == 0.5)
    );
}

#[test]
fn acceleration_limits_hold() {
    let mut e = GaitEngine::new(EngineConfig::default()).unwrap();
    let l = e.config().limits;
    let mut last = BodyCommand::ZERO;
    for k in 0..2000 {
        let c = if (k / 300) % 2 == 0 {
            cmd(0.12, 0.0, -0.6)
        } else {
            cmd(-0.05, 0.1, 0.6)
        };
        let v = e.tick(DT, &c).unwrap().velocity;
        let dv = math::hypot(v.vx_m_s - last.vx_m_s, v.vy_m_s - last.vy_m_s);
        assert!(dv <= l.max_accel_m_s2 * DT * 1.001);
        assert!(
            (v.yaw_rate_rad_s - last.yaw_rate_rad_s).abs() <= l.max_yaw_accel_rad_s2 * DT * 1.001
        );
        last = v;
    }
}

#[test]
fn full_speed_stance_strokes_stay_within_the_stride_limit() {
    // In a fixed gait the stride rule sets the frequency: at full forward speed
    // the tripod must step at v * duty / max_stride (1 Hz at the defaults, where
    // the minimum frequency would give 0.8 Hz and a 25 % longer stroke).
    let config = EngineConfig::default();
    let (v, stride) = (config.limits.max_speed_m_s, config.max_stride_m);
    let mut e = GaitEngine::new(config).unwrap();
    let walk = cmd(v, 0.0, 0.0);
    run(&mut e, &walk, 4.0, DT);
    let outs = run(&mut e, &walk, 6.0, DT);
    let expected_hz = v * 0.5 / stride;
    assert!(
        expected_hz > config.min_frequency_hz,
        "the rule must matter here"
    );
    for o in &outs {
        assert!(
            (o.frequency_hz - expected_hz).abs() < 0.01 * expected_hz,
            "{} Hz",
            o.frequency_hz
        );
    }
    let mut strokes = 0;
    for leg in 0..6 {
        let mut start = None;
        for (t, o) in outs.iter().enumerate() {
            match (o.stance[leg], start) {
                (true, None) => start = Some(t),
                (false, Some(s)) => {
                    // A whole stance (not one cut by the window's start).
                    if s > 0 {
                        let x0 = outs[s].foot_body_m[leg][0];
                        let x1 = outs[t - 1].foot_body_m[leg][0];
                        assert!(
                            (x0 - x1).abs() <= stride * 1.01,
                            "leg {leg}: stroke {} m",
                            (x0 - x1).abs()
                        );
                        strokes += 1;
                    }
                    start = None;
                }
                _ => {}
            }
        }
    }
    assert!(strokes >= 24, "{strokes} strokes");
}

/// Neutral feet are on the ground whatever the height of the coxa mounts:
/// with the mounts 1 cm above the body origin, standing feet are still at
/// `-stand_height_m` in the body frame.
#[test]
fn standing_feet_are_on_the_ground_with_raised_mounts() {
    let mut cfg = EngineConfig::default();
    for leg in cfg.geometry.legs.iter_mut() {
        leg.mount_body_m[2] += 0.01;
    }
    let mut e = GaitEngine::new(cfg).unwrap();
    let out = *e.tick(DT, &cmd(0.0, 0.0, 0.0)).unwrap();
    for (i, f) in out.foot_body_m.iter().enumerate() {
        if out.stance[i] {
            assert!(
                (f[2] + cfg.stand_height_m).abs() < 1e-5,
                "leg {i}: z {}",
                f[2]
            );
        }
    }
}

/// The joint angles of every tick put each foot where the tick says it is
/// (forward kinematics of the output against its foot points), walking and
/// turning in each gait.
#[test]
fn joint_angles_reproduce_the_foot_points() {
    for kind in crate::gait::GaitKind::ALL {
        let cfg = EngineConfig::with_gait(kind.gait());
        let mut e = GaitEngine::new(cfg).unwrap();
        for o in run(&mut e, &cmd(0.08, 0.02, 0.2), 3.0, DT) {
            for leg in Leg::ALL {
                let fk = cfg.geometry.forward(leg, o.joint_angles_rad[leg.index()]);
                let d = dist(fk, o.foot_body_m[leg.index()]);
                assert!(d < 1e-4, "{kind:?} {leg}: {d} m");
            }
        }
    }
}

/// The wave gait with swings of at least 0.2 s: top speed 0.06 m/s.
fn wave_with_min_swing_0_2() -> EngineConfig {
    EngineConfig {
        mode: GaitMode::Fixed(Gait::wave()),
        min_swing_s: 0.2,
        ..EngineConfig::default()
    }
}

/// The shortest swing caps a fixed gait's stepping frequency, and the body
/// walks at the gait's top speed instead of a faster command. With
/// `min_swing_s` 0.2 s the wave (duty 5/6) steps at most at
/// (1/6) / 0.2 = 0.8333 Hz, and a 0.06 m stroke limit gives it a top
/// speed of 0.06 x (1/6) / (5/6 x 0.2) = 0.06 m/s: commanded 0.12 m/s, it
/// walks 0.06, every swing lasts 0.2 s (50 ticks; the stride rule alone
/// would step at 1.67 Hz, swings of 0.1 s), and no stance stroke is longer
/// than the limit. The tripod's top speed there is 0.3 m/s, so its 0.12 is
/// kept.
#[test]
fn a_fixed_gait_never_swings_faster_than_min_swing_and_walks_at_its_top_speed() {
    let config = wave_with_min_swing_0_2();
    assert!((config.top_speed_m_s(&Gait::wave()) - 0.06).abs() < 1e-6);
    assert!((config.top_speed_m_s(&Gait::tripod()) - 0.3).abs() < 1e-6);
    let mut e = GaitEngine::new(config).unwrap();
    assert!((e.top_speed_m_s() - 0.06).abs() < 1e-6);
    let walk = cmd(0.12, 0.0, 0.0);
    run(&mut e, &walk, 4.0, DT);
    let outs = run(&mut e, &walk, 8.0, DT);
    for o in &outs {
        assert!((o.velocity.vx_m_s - 0.06).abs() < 1e-5, "{:?}", o.velocity);
        assert!(o.frequency_hz <= 0.8334, "{} Hz", o.frequency_hz);
    }
    let (swings, stances) = phase_durations(&outs);
    assert!(swings.len() >= 30, "{} swings", swings.len());
    for s in &swings {
        assert!((49..=51).contains(s), "a swing of {s} ticks");
    }
    for s in &stances {
        // Stance: 5/6 of a 1.2 s cycle (250 ticks), a stroke of 0.06 m/s x 1 s.
        let stroke_m = 0.06 * *s as f32 * DT;
        assert!(stroke_m <= 0.06 * 1.01, "a stance of {s} ticks");
    }

    let mut tripod = GaitEngine::new(EngineConfig {
        min_swing_s: 0.2,
        ..EngineConfig::default()
    })
    .unwrap();
    run(&mut tripod, &walk, 2.0, DT);
    let o = tripod.tick(DT, &walk).unwrap();
    assert!((o.velocity.vx_m_s - 0.12).abs() < 1e-6, "{:?}", o.velocity);

    // The cap holds against a slowest frequency above it too: standing, the
    // wave steps at 0.8333 Hz, not at a 1 Hz minimum.
    let mut standing = GaitEngine::new(EngineConfig {
        min_frequency_hz: 1.0,
        ..config
    })
    .unwrap();
    let outs = run(&mut standing, &cmd(0.0, 0.0, 0.0), 2.0, DT);
    let hz = outs.last().unwrap().frequency_hz;
    assert!((hz - 1.0 / 1.2).abs() < 1e-4, "{hz} Hz");
}

/// Turning, the top speed holds for the fastest ground under a neutral
/// point (the outer legs'), and the command's direction is kept: the yaw
/// rate and the forward speed scale together.
#[test]
fn the_top_speed_scales_a_turning_command_keeping_its_direction() {
    let config = wave_with_min_swing_0_2();
    let mut e = GaitEngine::new(config).unwrap();
    let turn = cmd(0.1, 0.0, 0.5);
    run(&mut e, &turn, 4.0, DT);
    let o = *e.tick(DT, &turn).unwrap();
    let fastest = e
        .neutral_feet_m()
        .iter()
        .map(|n| {
            let g = o.velocity.ground_velocity_at(*n);
            (g[0] * g[0] + g[1] * g[1]).sqrt()
        })
        .fold(0.0f32, f32::max);
    assert!(
        (fastest - 0.06).abs() < 1e-5,
        "fastest ground speed {fastest}"
    );
    assert!(
        (o.velocity.yaw_rate_rad_s / o.velocity.vx_m_s - 5.0).abs() < 1e-4,
        "{:?}",
        o.velocity
    );
    assert!(o.velocity.vx_m_s < 0.06, "{:?}", o.velocity);
}

/// A shortest swing longer than the speed-driven mode's swing duration
/// wins: with `min_swing_s` 0.3 s against `swing_duration_s` 0.2 s, the
/// speed-driven swings last 0.3 s (75 ticks), not 0.2.
#[test]
fn min_swing_lengthens_the_speed_driven_swings() {
    let mut e = GaitEngine::new(EngineConfig {
        mode: GaitMode::SpeedDriven,
        min_swing_s: 0.3,
        ..EngineConfig::default()
    })
    .unwrap();
    let walk = cmd(0.06, 0.0, 0.0);
    run(&mut e, &walk, 4.0, DT);
    let (swings, _) = phase_durations(&run(&mut e, &walk, 6.0, DT));
    assert!(swings.len() >= 12, "{} swings", swings.len());
    for s in &swings {
        assert!((73..=77).contains(s), "a swing of {s} ticks");
    }
}
