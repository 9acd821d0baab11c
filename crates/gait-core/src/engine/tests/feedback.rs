//! Contact feedback: the neighbour gate, early touch-down, stuck sensors.

use super::*;
use crate::gait::GaitKind;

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
    // LM never reads loaded, so LF waits out the whole timeout:
    // `max_liftoff_delay_cycles` of the stepping cycle.
    assert!(
        ((b - a) as f32 - max_delay).abs() <= 3.0,
        "delay {} ticks, the timeout is {max_delay}",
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

/// A stance foot held by the neighbour gate lifts at its posterior extreme
/// position (Cruse's PEP, 0.85 of `max_stride_m` behind its neutral point)
/// rather than waiting out the whole delay: walking the tripod at full
/// speed with LM never reading loaded, the held feet reach the PEP and go
/// no further than one tick's motion past it.
#[test]
fn a_held_foot_lifts_at_its_posterior_extreme_position() {
    let cfg = EngineConfig::default();
    let v = cfg.limits.max_speed_m_s;
    let pep_m = 0.85 * cfg.max_stride_m;
    // Straight, and turning (the feet then move sideways too).
    for (w, legs) in [
        (0.0, [Leg::LH, Leg::LF, Leg::RM]),
        (0.3, [Leg::LH, Leg::LF, Leg::RM]),
    ] {
        let walk = cmd(v, 0.0, w);
        let mut e = GaitEngine::new(cfg).unwrap();
        run(&mut e, &walk, 4.0, DT);
        let mut farthest = 0.0f32;
        for _ in 0..(6.0 / DT) as usize {
            let mut contacts = e.output().stance;
            contacts[Leg::LM.index()] = false;
            let o = *e
                .tick(DT, &Inputs::with_contacts(walk.command, contacts))
                .unwrap();
            for leg in legs {
                let i = leg.index();
                if o.stance[i] {
                    let n = e.neutral_feet_m()[i];
                    farthest = farthest.max(math::hypot(
                        o.foot_body_m[i][0] - n[0],
                        o.foot_body_m[i][1] - n[1],
                    ));
                }
            }
        }
        // One tick's ground motion under a foot: at most v + w r (r < 0.2 m).
        let tick_m = (v + w * 0.2) * DT;
        assert!(
            farthest >= pep_m - 0.002,
            "w {w}: never reached the PEP: {farthest} m"
        );
        assert!(
            farthest <= pep_m + tick_m + 1e-4,
            "w {w}: past the PEP: {farthest} m, PEP {pep_m} m"
        );
    }
}

/// The neighbour gate holds a leg whose neighbour is in the air, and counts
/// a neighbour that lands within the next tick as down (so that ties at
/// touch-down do not stall the gait). Tripod standing, no phase coupling
/// (every phase advances by `f dt` a tick), all legs down at the start; LM
/// wraps and swings first, LF's cycle wraps 200 ticks in, when LM is either
/// mid-swing (LF waits out the lift-off delay) or lands in the next tick
/// (LF lifts at once).
#[test]
fn a_neighbour_in_the_air_holds_a_lift_off_unless_it_lands_next_tick() {
    let cfg = EngineConfig {
        coupling_hz: 0.0,
        ..EngineConfig::default()
    };
    let step = cfg.min_frequency_hz * DT;
    // LF's phase passes 1 in tick 200, half a tick's phase past it.
    let lf0 = 1.0 - 199.5 * step;
    let lf_lift_tick = |lm_ahead: f32| {
        let phases = [0.0, 0.0, lf0 + lm_ahead, 0.0, lf0, 0.0];
        let mut e = GaitEngine::with_phases(cfg, phases).unwrap();
        let still = cmd(0.0, 0.0, 0.0);
        let mut was_down = true;
        (1..1000)
            .find(|_| {
                let down = e.tick(DT, &still).unwrap().stance[Leg::LF.index()];
                let lifted = was_down && !down;
                was_down = down;
                lifted
            })
            .unwrap()
    };
    // LM 0.3 of a cycle ahead: mid-swing when LF wraps.
    let delay_ticks = cfg.max_liftoff_delay_cycles / cfg.min_frequency_hz / DT;
    let held = lf_lift_tick(0.3);
    assert!(
        (held as f32 - (200.0 + delay_ticks)).abs() <= 2.0,
        "LM mid-swing: LF lifted at tick {held}, want 200 + {delay_ticks}"
    );
    // LM half a cycle less one tick ahead: its swing (half a cycle) ends
    // half a tick's phase after LF wraps, within the next tick.
    let tie = lf_lift_tick(0.5 - step);
    assert_eq!(tie, 200, "LM landing next tick: LF lifted at tick {tie}");
}

/// A wave walk with load sharing at `gain` (m/s/N), settled.
fn sharing_wave(gain: f32) -> GaitEngine {
    let mut cfg = EngineConfig::with_gait(Gait::wave());
    cfg.load_sharing_m_s_n = gain;
    let mut e = GaitEngine::new(cfg).unwrap();
    run(&mut e, &cmd(0.05, 0.0, 0.0), 3.0, DT);
    e
}

/// Inputs with each stance foot sensed down and carrying `loads_n`.
fn loaded(e: &GaitEngine, loads_n: [f32; LEG_COUNT]) -> Inputs {
    Inputs::with_loads(
        BodyCommand::new(0.05, 0.0, 0.0).unwrap(),
        e.output().stance,
        loads_n,
    )
}

#[test]
fn load_sharing_moves_each_stance_foot_by_its_load_against_the_mean() {
    // One tick from the same state with even and with uneven loads: a
    // stance foot that stays down moves down 0.002 m/s per newton under
    // the stance feet's mean load, up per newton over it; the moves add up
    // to nothing, a swinging foot does not move.
    let gain = 0.002;
    let mut even = sharing_wave(gain);
    let mut uneven = even;
    let before = even.output().stance;
    let mut loads_n = [4.0; LEG_COUNT];
    loads_n[Leg::RH.index()] = 0.0;
    loads_n[Leg::LF.index()] = 9.0;
    let a = *even.tick(DT, &loaded(&even, [4.0; LEG_COUNT])).unwrap();
    let b = *uneven.tick(DT, &loaded(&uneven, loads_n)).unwrap();
    let sharing: Vec<usize> = (0..LEG_COUNT)
        .filter(|&i| before[i] && a.stance[i])
        .collect();
    assert!(sharing.len() >= 4, "{sharing:?}");
    assert!(sharing.contains(&Leg::RH.index()) && sharing.contains(&Leg::LF.index()));
    let mean_n = sharing.iter().map(|&i| loads_n[i]).sum::<f32>() / sharing.len() as f32;
    let mut total_m = 0.0;
    for (i, load_n) in loads_n.iter().enumerate() {
        let dz_m = b.foot_body_m[i][2] - a.foot_body_m[i][2];
        let want_m = if sharing.contains(&i) {
            gain * (load_n - mean_n) * DT
        } else {
            0.0
        };
        assert!(
            (dz_m - want_m).abs() < 1e-7,
            "leg {i}: {dz_m} m, want {want_m}"
        );
        total_m += dz_m;
        // Only the height changes.
        assert_eq!(b.foot_body_m[i][..2], a.foot_body_m[i][..2]);
    }
    assert!(total_m.abs() < 1e-7, "the moves add up to {total_m} m");
    assert!(b.foot_body_m[Leg::RH.index()][2] < a.foot_body_m[Leg::RH.index()][2]);
}

/// The lowest and highest foot heights of `leg` through its next stance
/// (from its touch-down) with `load_n` on it and 5 N on the others.
fn stance_heights_with_load(e: &mut GaitEngine, leg: Leg, load_n: f32) -> (f32, f32) {
    let i = leg.index();
    while e.output().stance[i] {
        e.tick(DT, &cmd(0.05, 0.0, 0.0)).unwrap();
    }
    while !e.output().stance[i] {
        e.tick(DT, &cmd(0.05, 0.0, 0.0)).unwrap();
    }
    let (mut lowest_m, mut highest_m) = (f32::MAX, f32::MIN);
    while e.output().stance[i] {
        let mut loads_n = [5.0; LEG_COUNT];
        loads_n[i] = load_n;
        let o = *e.tick(DT, &loaded(e, loads_n)).unwrap();
        if o.stance[i] {
            lowest_m = lowest_m.min(o.foot_body_m[i][2]);
            highest_m = highest_m.max(o.foot_body_m[i][2]);
        }
    }
    (lowest_m, highest_m)
}

#[test]
fn a_stance_foot_shares_load_within_its_checked_workspace() {
    // 0.01 m/s/N x 5 N is 0.05 m/s: an unloaded foot reaches the 10 mm
    // sharing depth well within its stance and goes no deeper; a foot
    // carrying 100 N rises as high as an early touch-down leaves a foot
    // (a quarter of the 38 mm lift height) and no higher.
    let mut e = sharing_wave(0.01);
    let cfg = *e.config();
    let rh_plane_m = e.neutral_feet_m()[Leg::RH.index()][2];
    let (lowest_m, _) = stance_heights_with_load(&mut e, Leg::RH, 0.0);
    let deepest_m = rh_plane_m - cfg.load_sharing_max_m;
    assert!(
        (lowest_m - deepest_m).abs() < 1e-6,
        "{lowest_m} against {deepest_m}"
    );
    let lf_plane_m = e.neutral_feet_m()[Leg::LF.index()][2];
    let (_, highest_m) = stance_heights_with_load(&mut e, Leg::LF, 100.0);
    let top_m = lf_plane_m + 0.25 * cfg.lift_height_m;
    assert!(
        (highest_m - top_m).abs() < 1e-6,
        "{highest_m} against {top_m}"
    );
}

#[test]
fn load_sharing_is_off_by_default_and_without_loads() {
    // Off by default: uneven loads walk as contacts alone.
    let mut loads_n = [4.0; LEG_COUNT];
    loads_n[Leg::RH.index()] = 0.0;
    let mut with_loads = sharing_wave(0.0);
    let mut contacts_only = with_loads;
    for _ in 0..300 {
        let i = loaded(&with_loads, loads_n);
        let a = *with_loads.tick(DT, &i).unwrap();
        let c = Inputs::with_contacts(i.command, i.contacts.unwrap());
        assert_eq!(&a, contacts_only.tick(DT, &c).unwrap());
    }
    assert_eq!(EngineConfig::default().load_sharing_m_s_n, 0.0);
    // On, but no loads sensed: nothing moves either.
    let mut on = sharing_wave(0.002);
    let mut off = sharing_wave(0.0);
    for _ in 0..300 {
        let c = Inputs::with_contacts(
            BodyCommand::new(0.05, 0.0, 0.0).unwrap(),
            on.output().stance,
        );
        assert_eq!(on.tick(DT, &c).unwrap(), off.tick(DT, &c).unwrap());
    }
}

#[test]
fn a_foot_load_that_is_not_finite_or_negative_is_an_error_that_changes_nothing() {
    let mut e = sharing_wave(0.002);
    let before = e;
    for (bad, negative) in [(f32::NAN, false), (f32::INFINITY, false), (-0.5, true)] {
        let mut loads_n = [4.0; LEG_COUNT];
        loads_n[Leg::LM.index()] = bad;
        let r = e.tick(DT, &loaded(&e, loads_n)).copied();
        match r {
            Err(Error::OutOfRange { what, value, .. }) if negative => {
                assert_eq!((what, value), ("foot load (N)", -0.5))
            }
            Err(Error::NonFinite { what }) if !negative => assert_eq!(what, "foot load (N)"),
            other => panic!("load {bad}: {other:?}"),
        }
        assert_eq!(e, before);
    }
}

#[test]
fn a_sharing_depth_out_of_the_legs_reach_is_refused() {
    // With sharing on, the workspace check covers a stance foot lowered by
    // the sharing depth: 10 mm is in reach, 15 cm below the ground is not.
    // With sharing off the depth is not checked.
    let mut cfg = EngineConfig {
        load_sharing_m_s_n: 0.001,
        load_sharing_max_m: 0.01,
        ..EngineConfig::default()
    };
    assert!(GaitEngine::new(cfg).is_ok());
    cfg.load_sharing_max_m = 0.15;
    assert!(matches!(
        GaitEngine::new(cfg),
        Err(Error::Kinematics { .. })
    ));
    cfg.load_sharing_m_s_n = 0.0;
    assert!(GaitEngine::new(cfg).is_ok());
}

#[test]
fn a_leg_held_at_lift_off_swings_no_faster_than_min_swing() {
    // The wave at its top speed swings for exactly `min_swing_s` (0.15 s,
    // 37.5 ticks). LM reads unloaded for 2 s, so its neighbour LF is held
    // at its phase wrap, up to `max_liftoff_delay_cycles`, behind the
    // pattern. The coupling pulls LF back, but in stance: each of its
    // swings still lasts `min_swing_s` (to the tick), where catching up in
    // the air would ask the servos for up to `1 + max_phase_correction`
    // times the planned speed.
    let cfg = EngineConfig::with_gait(Gait::wave());
    let mut e = GaitEngine::new(cfg).unwrap();
    let walk = cmd(0.12, 0.0, 0.0);
    run(&mut e, &walk, 4.0, DT);
    assert!((e.output().velocity.vx_m_s - e.top_speed_m_s()).abs() < 1e-4);
    let nominal = cfg.min_swing_s / DT;
    let lf = Leg::LF.index();
    let (mut lifted_at, mut swings, mut held) = (None, Vec::new(), 0usize);
    for k in 0..1500 {
        let mut contacts = e.output().stance;
        if k < 500 {
            contacts[Leg::LM.index()] = false;
        }
        let was_stance = e.output().stance[lf];
        let o = *e
            .tick(DT, &Inputs::with_contacts(walk.command, contacts))
            .unwrap();
        held += usize::from(was_stance && o.stance[lf] && e.state.legs[lf].held_s > 0.0);
        if was_stance && !o.stance[lf] {
            lifted_at = Some(k);
        }
        if let (Some(t0), false, true) = (lifted_at, was_stance, o.stance[lf]) {
            swings.push(k - t0);
            lifted_at = None;
        }
    }
    assert!(held > 10, "LF was held {held} ticks");
    // The catch-up happened in stance: LF is back in the pattern 4 s after.
    let err = e.pattern_error_cycles();
    assert!(err < 0.02, "pattern error {err} cycles");
    assert!(swings.len() >= 4, "{swings:?}");
    for s in &swings {
        assert!(
            (*s as f32 - nominal).abs() <= 1.0,
            "LF swings {swings:?} ticks, min swing {nominal}"
        );
    }
}
