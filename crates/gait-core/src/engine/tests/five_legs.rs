//! Walking on five legs: a leg disabled and enabled again at run time.

use super::*;
use crate::gait::{FIVE_LEG_DUTY, GaitKind};
use crate::leg::{Segment, Side};
use crate::oscillator::random_phases;
use crate::stability::stability_margin_m;

const WALK: Inputs = Inputs::open_loop(BodyCommand {
    vx_m_s: SETTLE_SPEED_M_S,
    vy_m_s: 0.0,
    yaw_rate_rad_s: 0.0,
});

/// Duty factor per leg over its own whole cycles (first to last lift-off).
fn duty_of(outs: &[Output], leg: Leg) -> f32 {
    let lifts = &lift_offs(outs)[leg.index()];
    let span = &outs[lifts[0]..lifts[lifts.len() - 1]];
    span.iter().filter(|o| o.stance[leg.index()]).count() as f32 / span.len() as f32
}

/// Walks `seconds` and checks every tick: the disabled leg off the ground,
/// at least `min_feet` of the others down; returns the outputs.
fn walk_checked(e: &mut GaitEngine, seconds: f32, min_feet: usize) -> Vec<Output> {
    let off = e.disabled_leg().map(Leg::index);
    let n = (seconds / SETTLE_DT_S) as usize;
    (0..n)
        .map(|t| {
            let o = *e.tick(SETTLE_DT_S, &WALK).unwrap();
            let need = if e.in_transition() { 3 } else { min_feet };
            assert!(stance_count(&o) >= need, "tick {t}: {:?}", o.stance);
            if let Some(i) = off
                && !e.in_transition()
            {
                assert!(!o.stance[i], "tick {t}: the disabled leg is down");
            }
            o
        })
        .collect()
}

/// The five-leg gaits: duty factor 4/5 (one leg of five in the air), four
/// feet down; with a middle leg missing the operated side's front and hind
/// legs alternate, as in middle-leg amputee stick insects (Graham 1977: in
/// antiphase; the nearest the five slots allow is 2/5 or 3/5 of a cycle,
/// within 0.1 of it).
#[test]
fn five_leg_gaits_step_one_leg_at_a_time() {
    for missing in Leg::ALL {
        let g = Gait::five_leg(missing);
        assert_eq!(g.duty_factor(), 0.8, "{missing}");
        assert_eq!(FIVE_LEG_DUTY, 0.8);
        assert_eq!(g.min_feet_down(), 4, "{missing}");
        // Five distinct slots, 1/5 cycle apart (relative to a leg present:
        // the offsets are LF's, which may be the missing one).
        let o = g.offsets_cycles();
        // Offsets are swing-onset delays after LF's (the crate's convention).
        if missing != Leg::LF {
            assert_eq!(o[Leg::LF.index()], 0.0, "{missing}");
        }
        let r = o[if missing == Leg::LH { 1 } else { 0 }];
        let mut slots: Vec<u32> = Leg::ALL
            .iter()
            .filter(|l| **l != missing)
            .map(|l| {
                let k = math::wrap01(o[l.index()] - r) * 5.0;
                assert!(
                    (k - math::floor(k + 0.5)).abs() < 1e-4,
                    "{missing}: {l} at {k}"
                );
                (k + 0.5) as u32 % 5
            })
            .collect();
        slots.sort_unstable();
        assert_eq!(slots, [0, 1, 2, 3, 4], "{missing}");
        if missing.segment() == Segment::Middle {
            let (f, h) = (missing.anterior().unwrap(), missing.posterior().unwrap());
            let lag = math::wrap01(g.offsets_cycles()[f.index()] - g.offsets_cycles()[h.index()]);
            assert!(
                (lag - 0.5).abs() <= 0.1 + 1e-6,
                "{missing}: front-hind lag {lag}"
            );
        }
    }
}

/// Each leg disabled while walking the tripod: the other five settle into
/// the five-leg gait with at least four feet down, the body's centre at
/// least 20 mm inside their support polygon (measured 22 mm with a middle
/// leg out, 27 mm otherwise, at the default `five_leg_turn_rad`), the
/// disabled foot held at its
/// stow point; enabled again, the tripod returns in its pattern.
#[test]
fn each_leg_disabled_and_enabled_again() {
    for missing in Leg::ALL {
        let mut e = GaitEngine::new(EngineConfig::default()).unwrap();
        walk_checked(&mut e, 2.0, 3);
        e.disable_leg(missing).unwrap();
        assert_eq!(e.disabled_leg(), Some(missing));
        walk_checked(&mut e, 6.0, 4);
        assert!(!e.in_transition(), "{missing}");
        let outs = walk_checked(&mut e, 6.0, 4);
        assert!(
            e.pattern_error_cycles() < STUCK_ERROR_CYCLES,
            "{missing}: pattern error {}",
            e.pattern_error_cycles()
        );
        let n = e.neutral_feet_m()[missing.index()];
        let lift = e.config().lift_height_m;
        let mut worst = f32::INFINITY;
        for o in &outs {
            let foot = o.foot_body_m[missing.index()];
            assert!((foot[0] - n[0]).abs() < 1e-4, "{missing}: {foot:?}");
            assert!((foot[1] - n[1]).abs() < 1e-4, "{missing}: {foot:?}");
            assert!(
                (foot[2] - (n[2] + lift)).abs() < 1e-4,
                "{missing}: {foot:?}"
            );
            worst = worst.min(stability_margin_m(&o.foot_body_m, &o.stance, [0.0, 0.0]).unwrap());
            // The engine keeps the commanded speed on five legs.
            assert!((o.velocity.vx_m_s - SETTLE_SPEED_M_S).abs() < 1e-4);
        }
        assert!(worst >= 0.020, "{missing}: margin {worst} m");
        for leg in Leg::ALL.iter().filter(|l| **l != missing) {
            let d = duty_of(&outs, *leg);
            assert!((d - 0.8).abs() < 0.03, "{missing}: {leg} duty {d}");
        }

        e.enable_leg(missing);
        assert_eq!(e.disabled_leg(), None);
        // Its first swing starts from the stow point, already at the lift
        // height: it comes straight down and adds no lift on top.
        let back = walk_checked(&mut e, 6.0, 3);
        let first_swing_peak = back
            .iter()
            .take_while(|o| !o.stance[missing.index()])
            .map(|o| o.foot_body_m[missing.index()][2])
            .fold(f32::NEG_INFINITY, f32::max);
        assert!(
            first_swing_peak <= n[2] + lift + 1e-4,
            "{missing}: first swing peaks at {first_swing_peak}, stowed at {}",
            n[2] + lift
        );
        assert!(!e.in_transition());
        let outs = walk_checked(&mut e, 6.0, 3);
        assert!(e.pattern_error_cycles() < STUCK_ERROR_CYCLES, "{missing}");
        let d = duty_of(&outs, missing);
        assert!((d - 0.5).abs() < 0.03, "{missing} back: duty {d}");
    }
}

/// A leg disabled at any moment of a cycle (50 moments over one cycle of
/// each gait, each leg): three feet stay down at every tick, also when the
/// leg disabled was one of the few in stance while the others swung.
#[test]
fn disabling_at_any_moment_keeps_three_feet_down() {
    for (leg, kind) in Leg::ALL
        .into_iter()
        .flat_map(|l| GaitKind::ALL.map(|g| (l, g)))
    {
        for k in 0..50 {
            let mut e = GaitEngine::new(EngineConfig::with_gait(kind.gait())).unwrap();
            walk_checked(&mut e, 2.0 + k as f32 * 0.025, 3);
            e.disable_leg(leg).unwrap();
            walk_checked(&mut e, 3.0, 4);
            assert!(
                !e.output().stance[leg.index()],
                "{leg} {} at {k}",
                kind.name()
            );
        }
    }
}

/// One leg at a time: a second leg is an error that names both and leaves
/// the engine as it was; disabling the same leg twice or enabling a leg
/// that is not disabled changes nothing.
#[test]
fn one_leg_at_a_time() {
    let mut e = GaitEngine::new(EngineConfig::default()).unwrap();
    run(&mut e, &WALK, 1.0, SETTLE_DT_S);
    e.disable_leg(Leg::RM).unwrap();
    let before = e;
    assert_eq!(
        e.disable_leg(Leg::LF),
        Err(Error::LegAlreadyDisabled {
            disabled: Leg::RM,
            requested: Leg::LF
        })
    );
    assert_eq!(e, before);
    e.disable_leg(Leg::RM).unwrap();
    assert_eq!(e, before);
    e.enable_leg(Leg::LF);
    assert_eq!(e, before);
}

/// A shifted workspace out of reach is an error before anything changes.
#[test]
fn an_unreachable_five_leg_workspace_is_an_error() {
    // Coxa range ±0.7 rad: the workspace needs ±0.3 rad, turned 0.6 rad
    // it needs 0.9.
    let mut cfg = EngineConfig {
        five_leg_turn_rad: 0.6,
        ..EngineConfig::default()
    };
    for leg in &mut cfg.geometry.legs {
        leg.limits[0] = crate::JointLimit::new(-0.7, 0.7);
    }
    let mut e = GaitEngine::new(cfg).unwrap();
    let before = e;
    assert!(matches!(
        e.disable_leg(Leg::RM),
        Err(Error::Kinematics { .. })
    ));
    assert_eq!(e, before);
    let bad = EngineConfig {
        five_leg_turn_rad: 0.7,
        ..EngineConfig::default()
    };
    assert!(matches!(
        GaitEngine::new(bad),
        Err(Error::OutOfRange { .. })
    ));
}

/// A leg disabled and enabled at random moments (seeded: from seed `s`,
/// `p = random_phases(s)` picks the gait by `p[0]`, the leg by `p[1]`, the
/// moment of disabling `1 + 5 p[2]` s after the start and of enabling
/// `6 + 4 p[3]` s later): never a wrong pattern, on five legs or after.
#[test]
fn disabling_at_random_moments_never_ends_in_a_wrong_pattern() {
    let mut stuck = Vec::new();
    for seed in 0..40 {
        let p = random_phases(seed);
        let gait = GaitKind::ALL[(p[0] * 3.0) as usize % 3].gait();
        let leg = Leg::ALL[(p[1] * 6.0) as usize % 6];
        let mut e = GaitEngine::new(EngineConfig::with_gait(gait)).unwrap();
        walk_checked(&mut e, 1.0 + 5.0 * p[2], gait.min_feet_down() as usize);
        e.disable_leg(leg).unwrap();
        walk_checked(&mut e, 6.0 + 4.0 * p[3], 4);
        let five = e.pattern_error_cycles();
        e.enable_leg(leg);
        walk_checked(&mut e, SETTLE_S, gait.min_feet_down() as usize);
        let six = e.pattern_error_cycles();
        if five >= STUCK_ERROR_CYCLES || six >= STUCK_ERROR_CYCLES {
            stuck.push((seed, five, six));
        }
    }
    assert!(stuck.is_empty(), "stuck: {stuck:?}");
}

/// With the left middle leg disabled, the neutral points of the left front
/// and hind legs turn towards the gap (front counter-clockwise, its foot
/// backward; hind clockwise, its foot forward; `five_leg_turn_rad` each) at
/// one `five_leg_turn_rad` per `transition_cycles` cycles of the last tick's
/// frequency: the same step `turn * f * dt / cycles` every tick until they
/// are there; the right side does not turn.
#[test]
fn the_five_leg_turn_ramps_at_one_turn_per_transition() {
    let cfg = EngineConfig {
        transition_cycles: 2.0,
        ..EngineConfig::default()
    };
    let mut e = GaitEngine::new(cfg).unwrap();
    walk_checked(&mut e, 2.0, 3);
    e.disable_leg(Leg::LM).unwrap();
    let turn = cfg.five_leg_turn_rad;
    let (lf, lh) = (Leg::LF.index(), Leg::LH.index());
    let mut cycles = 0.0f32;
    let mut ticks = 0;
    while e.state.turn_rad[lf] < turn || e.state.turn_rad[lh] > -turn {
        let f = e.output.frequency_hz;
        let before = e.state.turn_rad;
        e.tick(SETTLE_DT_S, &WALK).unwrap();
        let step = turn * f * SETTLE_DT_S / cfg.transition_cycles;
        let now = e.state.turn_rad;
        let want_lf = before[lf] + step.min(turn - before[lf]);
        let want_lh = before[lh] - step.min(before[lh] + turn);
        assert!(
            (now[lf] - want_lf).abs() < 1e-6,
            "tick {ticks}: LF {} vs {want_lf}",
            now[lf]
        );
        assert!(
            (now[lh] - want_lh).abs() < 1e-6,
            "tick {ticks}: LH {} vs {want_lh}",
            now[lh]
        );
        for leg in Leg::ALL.iter().filter(|l| l.side() == Side::Right) {
            assert_eq!(now[leg.index()], 0.0, "{leg}");
        }
        cycles += f * SETTLE_DT_S;
        ticks += 1;
        assert!(ticks < 5_000, "the turn never arrives");
    }
    // There in two cycles (to one tick).
    assert!(
        (cycles - cfg.transition_cycles).abs() < 0.05,
        "{cycles} cycles"
    );
}

/// The path to the stow point is checked along its way, not only at its
/// ends: with the femur's lower limit at -1.480 rad the walking workspace
/// (whose lowest femur angle is -1.4785 rad at the default geometry), the
/// stow point (-1.064) and the touch-down points are in reach, but the
/// stow path rising from the disc's edge needs -1.4819 rad on its way:
/// disabling a leg is refused before anything changes.
#[test]
fn a_stow_path_out_of_reach_on_its_way_is_an_error() {
    let mut cfg = EngineConfig::default();
    for leg in &mut cfg.geometry.legs {
        leg.limits[1] = crate::JointLimit::new(-1.480, leg.limits[1].max_rad);
    }
    let mut e = GaitEngine::new(cfg).unwrap();
    let n = e.neutral_feet_m()[Leg::RM.index()];
    let stow = [n[0], n[1], n[2] + cfg.lift_height_m];
    assert!(cfg.geometry.inverse(Leg::RM, stow).is_ok());
    let before = e;
    assert!(matches!(
        e.disable_leg(Leg::RM),
        Err(Error::Kinematics { leg: Leg::RM, .. })
    ));
    assert_eq!(e, before);
    // 0.01 rad more room and it is allowed.
    for leg in &mut cfg.geometry.legs {
        leg.limits[1] = crate::JointLimit::new(-1.490, leg.limits[1].max_rad);
    }
    let mut e = GaitEngine::new(cfg).unwrap();
    e.disable_leg(Leg::RM).unwrap();
}
