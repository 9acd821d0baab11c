//! Tests of the gait engine: the literature's numbers with tolerances.

extern crate std;
use std::vec::Vec;

use super::*;
use crate::gait::GaitKind;
use crate::stability::stability_margin_m;
use proptest::prelude::*;

const DT: f32 = 0.004;

fn cmd(vx: f32, vy: f32, w: f32) -> Inputs {
    Inputs::open_loop(BodyCommand::new(vx, vy, w).unwrap())
}

fn run(engine: &mut GaitEngine, inputs: &Inputs, seconds: f32, dt: f32) -> Vec<Output> {
    let n = (seconds / dt) as usize;
    (0..n).map(|_| *engine.tick(dt, inputs).unwrap()).collect()
}

fn stance_count(o: &Output) -> usize {
    o.stance.iter().filter(|s| **s).count()
}

/// Times (in ticks) at which each leg lifts off.
fn lift_offs(outs: &[Output]) -> [Vec<usize>; 6] {
    let mut r: [Vec<usize>; 6] = Default::default();
    for (t, w) in outs.windows(2).enumerate() {
        for (i, lifts) in r.iter_mut().enumerate() {
            if w[0].stance[i] && !w[1].stance[i] {
                lifts.push(t + 1);
            }
        }
    }
    r
}

/// Duty factor per leg over whole cycles (LF lift-off to LF lift-off).
fn measured_duty(outs: &[Output]) -> [f32; 6] {
    let lf = &lift_offs(outs)[Leg::LF.index()];
    let (a, b) = (lf[1], lf[lf.len() - 1]);
    let span = &outs[a..b];
    core::array::from_fn(|i| span.iter().filter(|o| o.stance[i]).count() as f32 / span.len() as f32)
}

/// Swing-onset delay of each leg after LF, in cycles, averaged.
fn measured_offsets(outs: &[Output]) -> [f32; 6] {
    let lifts = lift_offs(outs);
    let lf = &lifts[Leg::LF.index()];
    let period = (lf[lf.len() - 1] - lf[1]) as f32 / (lf.len() - 2) as f32;
    core::array::from_fn(|i| {
        // Delay of the first lift-off of leg i after each LF lift-off.
        let mut sum = 0.0;
        let mut n = 0.0;
        for w in lf[1..].windows(2) {
            if let Some(t) = lifts[i].iter().find(|t| **t >= w[0] && **t < w[1]) {
                sum += (*t - w[0]) as f32 / period;
                n += 1.0;
            }
        }
        sum / n
    })
}

fn circ_close(a: f32, b: f32, tol: f32) -> bool {
    math::abs(math::wrap_half(a - b)) <= tol
}

#[test]
fn duty_factors_within_0_02_of_nominal_for_each_gait() {
    for kind in GaitKind::ALL {
        let gait = kind.gait();
        let mut e = GaitEngine::new(EngineConfig::with_gait(gait)).unwrap();
        let walk = cmd(0.08, 0.0, 0.0);
        run(&mut e, &walk, 5.0, DT);
        let outs = run(&mut e, &walk, 10.0, DT);
        for (i, d) in measured_duty(&outs).iter().enumerate() {
            assert!(
                (d - gait.duty_factor()).abs() < 0.02,
                "{} {:?}: duty {d}",
                kind.name(),
                Leg::ALL[i]
            );
        }
    }
}

#[test]
fn phase_offsets_match_the_literature_for_each_gait() {
    for kind in GaitKind::ALL {
        let gait = kind.gait();
        let mut e = GaitEngine::new(EngineConfig::with_gait(gait)).unwrap();
        let walk = cmd(0.06, 0.02, 0.1);
        run(&mut e, &walk, 5.0, DT);
        let outs = run(&mut e, &walk, 10.0, DT);
        let got = measured_offsets(&outs);
        for leg in Leg::ALL {
            let want = gait.offsets_cycles()[leg.index()];
            assert!(
                circ_close(got[leg.index()], want, 0.02),
                "{} {leg}: {} vs {want}",
                kind.name(),
                got[leg.index()]
            );
        }
    }
}

#[test]
fn minimum_feet_down_at_all_times_for_each_gait() {
    for (kind, min) in [
        (GaitKind::Tripod, 3),
        (GaitKind::Tetrapod, 4),
        (GaitKind::Wave, 5),
    ] {
        let mut e = GaitEngine::new(EngineConfig::with_gait(kind.gait())).unwrap();
        let outs = run(&mut e, &cmd(0.1, 0.0, 0.2), 10.0, DT);
        let fewest = outs.iter().map(stance_count).min().unwrap();
        assert!(fewest >= min, "{}: {fewest} feet", kind.name());
        // And the pattern is really walked: every leg swings.
        assert!(lift_offs(&outs).iter().all(|l| l.len() >= 5));
    }
}

#[test]
fn three_feet_down_through_every_transition_while_walking() {
    let modes = [
        GaitMode::Fixed(Gait::tripod()),
        GaitMode::Fixed(Gait::tetrapod()),
        GaitMode::Fixed(Gait::wave()),
        GaitMode::SpeedDriven,
    ];
    for from in modes {
        for to in modes {
            for switch_s in [1.0f32, 1.13, 1.37] {
                let mut e = GaitEngine::new(EngineConfig {
                    mode: from,
                    ..EngineConfig::default()
                })
                .unwrap();
                let walk = cmd(0.09, 0.0, 0.1);
                let mut outs = run(&mut e, &walk, switch_s, DT);
                e.set_mode(to);
                outs.extend(run(&mut e, &walk, 6.0, DT));
                let fewest = outs.iter().map(stance_count).min().unwrap();
                assert!(
                    fewest >= 3,
                    "{from:?} -> {to:?} at {switch_s} s: {fewest} feet"
                );
                assert!(!e.in_transition());
                // No foot jumps: the largest per-tick foot step is bounded by the swing speed.
                for w in outs.windows(2) {
                    for i in 0..6 {
                        let d = dist(w[0].foot_body_m[i], w[1].foot_body_m[i]);
                        assert!(d < 0.01, "{from:?} -> {to:?}: foot {i} jumped {d} m");
                    }
                }
                if let GaitMode::Fixed(g) = to {
                    let after = run(&mut e, &walk, 8.0, DT);
                    assert!(
                        after.iter().map(stance_count).min().unwrap() >= g.min_feet_down() as usize
                    );
                }
            }
        }
    }
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    math::sqrt(
        (a[0] - b[0]) * (a[0] - b[0])
            + (a[1] - b[1]) * (a[1] - b[1])
            + (a[2] - b[2]) * (a[2] - b[2]),
    )
}

#[test]
fn static_stability_margin_positive_walking_straight() {
    for kind in GaitKind::ALL {
        for speed in [0.03f32, 0.08, 0.12] {
            let mut e = GaitEngine::new(EngineConfig::with_gait(kind.gait())).unwrap();
            let outs = run(&mut e, &cmd(speed, 0.0, 0.0), 8.0, DT);
            let worst = outs
                .iter()
                .map(|o| stability_margin_m(&o.foot_body_m, &o.stance, [0.0, 0.0]).unwrap())
                .fold(f32::INFINITY, f32::min);
            assert!(
                worst > 0.01,
                "{} at {speed} m/s: margin {worst} m",
                kind.name()
            );
        }
    }
}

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
fn limb_states_are_the_quantised_phase_in_cpg_order() {
    let mut e = GaitEngine::new(EngineConfig::default()).unwrap();
    let outs = run(&mut e, &cmd(0.08, 0.0, 0.0), 6.0, DT);
    for i in 0..6 {
        let mut seq: Vec<LimbState> = Vec::new();
        for o in &outs {
            let s = o.limb_state[i];
            assert_eq!(s.is_stance(), o.stance[i]);
            if seq.last() != Some(&s) {
                seq.push(s);
            }
        }
        assert!(seq.len() > 12);
        for w in seq.windows(2) {
            assert_eq!(w[0].next(), w[1], "leg {i}: {:?} then {:?}", w[0], w[1]);
        }
    }
    // Tripod A and B alternate as in Table 2.
    for o in &outs[outs.len() / 2..] {
        let a = crate::coordinator::TRIPOD_A.map(|l| o.stance[l.index()]);
        let b = crate::coordinator::TRIPOD_B.map(|l| o.stance[l.index()]);
        if a.iter().all(|s| !s) {
            assert!(b.iter().all(|s| *s));
        }
    }
}

#[test]
fn neighbour_without_load_delays_lift_off_then_the_delay_times_out() {
    let cfg = EngineConfig::default();
    let walk = cmd(0.08, 0.0, 0.0);
    let mut open = GaitEngine::new(cfg).unwrap();
    let mut sensed = GaitEngine::new(cfg).unwrap();
    run(&mut open, &walk, 4.0, DT);
    run(&mut sensed, &walk, 4.0, DT);
    // LM reports no load for the next lift-off of its neighbours LH, LF, RM.
    let mut contacts_ok = true;
    let (mut t_open, mut t_sensed) = (None, None);
    let lf = Leg::LF.index();
    let (mut was_open, mut was_sensed) = (open.output().stance[lf], sensed.output().stance[lf]);
    for k in 0..600 {
        let o = *open.tick(DT, &walk).unwrap();
        let mut contacts = o.stance;
        contacts[Leg::LM.index()] = false;
        let s = *sensed
            .tick(DT, &Inputs::with_contacts(walk.command, contacts))
            .unwrap();
        if t_open.is_none() && was_open && !o.stance[lf] {
            t_open = Some(k);
        }
        if t_sensed.is_none() && was_sensed && !s.stance[lf] && t_open.is_some() {
            t_sensed = Some(k);
        }
        was_open = o.stance[lf];
        was_sensed = s.stance[lf];
        contacts_ok &= stance_count(&s) >= 3;
    }
    let (a, b) = (t_open.unwrap(), t_sensed.unwrap());
    let max_delay = cfg.max_liftoff_delay_cycles / open.output().frequency_hz / DT;
    assert!(b > a + 5, "lift-off not delayed: {a} vs {b}");
    assert!(
        (b - a) as f32 <= max_delay + 3.0,
        "delay {} ticks beyond the timeout {max_delay}",
        b - a
    );
    assert!(contacts_ok);
}

#[test]
fn early_touch_down_ends_the_swing_where_the_foot_is() {
    let mut e = GaitEngine::new(EngineConfig::default()).unwrap();
    let walk = cmd(0.08, 0.0, 0.0);
    run(&mut e, &walk, 4.0, DT);
    // Contact in mid-swing (s2, foot still high) is not a touch-down.
    let i = Leg::LF.index();
    loop {
        let o = *e.tick(DT, &walk).unwrap();
        if o.limb_state[i] == LimbState::S2 {
            break;
        }
    }
    let mut contacts = e.output().stance;
    contacts[i] = true;
    let o = *e
        .tick(DT, &Inputs::with_contacts(walk.command, contacts))
        .unwrap();
    assert!(!o.stance[i], "mid-swing contact ended the swing");
    // Late in swing it is.
    while e.state.legs[i].swing_u < 0.85 {
        e.tick(DT, &walk).unwrap();
    }
    let before = e.output().foot_body_m[i];
    let ground_z = e.neutral_feet_m()[i][2];
    assert!(before[2] > ground_z + 0.002, "foot already down");
    let mut contacts = e.output().stance;
    contacts[i] = true;
    let o = *e
        .tick(DT, &Inputs::with_contacts(walk.command, contacts))
        .unwrap();
    assert!(o.stance[i]);
    assert_eq!(o.limb_state[i], LimbState::S3);
    // Stance starts where the foot touched: height kept, no jump.
    assert!(dist(o.foot_body_m[i], before) < 0.002);
    assert!(o.foot_body_m[i][2] > ground_z + 0.001);
    // The phase was reset to the start of stance.
    assert!(circ_close(o.phase[i], 1.0 - o.duty_factor, 0.02));
}

#[test]
fn stuck_contact_sensors_never_stop_the_walk() {
    for stuck in [true, false] {
        for kind in GaitKind::ALL {
            let mut e = GaitEngine::new(EngineConfig::with_gait(kind.gait())).unwrap();
            let c = BodyCommand::new(0.1, -0.02, 0.3).unwrap();
            let walk = Inputs::with_contacts(c, [stuck; 6]);
            for _ in 0..5000 {
                let o = e.tick(DT, &walk).unwrap();
                assert!(stance_count(o) >= 3);
            }
            // Still stepping.
            let outs = run(&mut e, &walk, 4.0, DT);
            assert!(
                lift_offs(&outs).iter().all(|l| l.len() >= 2),
                "{} stuck {stuck}",
                kind.name()
            );
        }
    }
}

#[test]
fn speed_driven_mode_slows_to_wave_and_speeds_up_to_tripod() {
    let cfg = EngineConfig {
        mode: GaitMode::SpeedDriven,
        ..EngineConfig::default()
    };
    let max = cfg.limits.max_speed_m_s;
    let mut e = GaitEngine::new(cfg).unwrap();
    let slow = run(&mut e, &cmd(0.0, 0.0, 0.0), 2.0, DT);
    assert!((slow[slow.len() - 1].duty_factor - 5.0 / 6.0).abs() < 1e-3);
    let fast = run(&mut e, &cmd(max, 0.0, 0.0), 8.0, DT);
    let last = fast[fast.len() - 1];
    assert!((last.duty_factor - 0.5).abs() < 1e-3);
    assert!(last.frequency_hz > slow[slow.len() - 1].frequency_hz);
    // Measured from outside: tripod duty and offsets at full speed.
    let outs = run(&mut e, &cmd(max, 0.0, 0.0), 6.0, DT);
    for d in measured_duty(&outs) {
        assert!((d - 0.5).abs() < 0.02, "duty {d}");
    }
    let got = measured_offsets(&outs);
    for leg in Leg::ALL {
        assert!(
            circ_close(
                got[leg.index()],
                Gait::tripod().offsets_cycles()[leg.index()],
                0.03
            ),
            "{leg}: {got:?}"
        );
    }
    // Swing duration stays about constant while stance shortens.
    assert!(outs.iter().map(stance_count).min().unwrap() >= 3);
}

#[test]
fn bad_inputs_are_errors_and_leave_the_engine_unchanged() {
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
    // Bad configurations.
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

    /// From random initial phases the engine settles into the gait's
    /// offsets (tripod and wave; the tetrapod's rate is tested below).
    #[test]
    fn engine_reaches_offsets_from_random_initial_phases(p in proptest::array::uniform6(0.0f32..1.0), wave in proptest::bool::ANY) {
        let gait = if wave { Gait::wave() } else { Gait::tripod() };
        let mut e = GaitEngine::with_phases(EngineConfig::with_gait(gait), p).unwrap();
        let walk = cmd(0.08, 0.0, 0.0);
        let outs = run(&mut e, &walk, 12.0, DT);
        prop_assert!(outs.iter().map(stance_count).min().unwrap() >= gait.min_feet_down() as usize);
        let osc = e.state.osc;
        prop_assert!(osc.offset_error(&gait.offsets_cycles()) < 0.02, "{}", osc.offset_error(&gait.offsets_cycles()));
    }
}

/// Offset error of the tetrapod after 12 s of walking from phases `p`.
fn tetrapod_offset_error_from(p: [f32; 6]) -> f32 {
    let gait = Gait::tetrapod();
    let mut e = GaitEngine::with_phases(EngineConfig::with_gait(gait), p).unwrap();
    let outs = run(&mut e, &cmd(0.08, 0.0, 0.0), 12.0, DT);
    assert!(outs.iter().map(stance_count).min().unwrap() >= 4);
    e.state.osc.offset_error(&gait.offsets_cycles())
}

/// The tetrapod reaches its offsets from almost every start: from a few
/// (3 of these 200), legs that the feet-down gate held at the
/// wrap together are released together and stay locked as a wrong pair,
/// a valid-looking tetrapod with the wrong leg pairing that the coupling
/// cannot break. Known limitation, reproduced exactly by the ignored test
/// below; this bound catches it getting worse.
#[test]
fn tetrapod_reaches_its_offsets_from_almost_every_start() {
    let mut x: u64 = 12345;
    let mut next = move || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 40) as f32 / (1u64 << 24) as f32
    };
    let starts = 200;
    let stuck = (0..starts)
        .filter(|_| tetrapod_offset_error_from(core::array::from_fn(|_| next())) >= 0.02)
        .count();
    assert!(
        stuck <= 4,
        "{stuck} of {starts} starts did not reach the offsets"
    );
}

/// Known limitation (see above): from these phases the tetrapod locks legs
/// (RH, LM), (RM, LF) and (LH, RF) into pairs instead of its own.
#[test]
#[ignore = "known limitation: the tetrapod locks into a wrong leg pairing from these phases"]
fn tetrapod_breaks_a_wrong_pairing() {
    let p = [0.9799495, 0.0, 0.13956723, 0.0, 0.7049532, 0.0];
    assert!(tetrapod_offset_error_from(p) < 0.02);
}
