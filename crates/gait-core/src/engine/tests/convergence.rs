//! Convergence onto a gait's offsets from random initial phases and after
//! gait changes at random moments: never a wrong pattern (the settling
//! check of the `engine` module documentation).

use super::*;
use crate::gait::GaitKind;
use crate::oscillator::random_phases;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// From random initial phases the engine settles into the gait's
    /// offsets (tripod and wave; the tetrapod is tested below).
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

const WALK: Inputs = Inputs::open_loop(BodyCommand {
    vx_m_s: SETTLE_SPEED_M_S,
    vy_m_s: 0.0,
    yaw_rate_rad_s: 0.0,
});

/// Walks [`SETTLE_S`] from phases `p` in `gait` (asserting its feet down)
/// and returns the pattern error.
fn settled_error_from(gait: Gait, p: [f32; 6]) -> f32 {
    let mut e = GaitEngine::with_phases(EngineConfig::with_gait(gait), p).unwrap();
    let outs = run(&mut e, &WALK, SETTLE_S, SETTLE_DT_S);
    assert!(outs.iter().map(stance_count).min().unwrap() >= gait.min_feet_down() as usize);
    e.pattern_error_cycles()
}

fn tetrapod_offset_error_from(p: [f32; 6]) -> f32 {
    settled_error_from(Gait::tetrapod(), p)
}

/// The tetrapod reaches its offsets from every one of these 200 starts
/// (the all-to-all coupling missed 3: see the `oscillator` module).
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
        .filter(|_| {
            tetrapod_offset_error_from(core::array::from_fn(|_| next())) >= STUCK_ERROR_CYCLES
        })
        .count();
    assert!(
        stuck == 0,
        "{stuck} of {starts} starts did not reach the offsets"
    );
}

/// From these phases the all-to-all coupling locked the tetrapod's pairs
/// (RH, LM), (RM, LF) and (LH, RF) in reversed order; the neighbour
/// coupling splits them and locks the right order.
#[test]
fn tetrapod_breaks_a_wrong_pairing() {
    let p = [0.9799495, 0.0, 0.13956723, 0.0, 0.7049532, 0.0];
    assert!(tetrapod_offset_error_from(p) < STUCK_ERROR_CYCLES);
    // More starts the all-to-all coupling left in the reversed order.
    for p in [
        [
            0.6129667, 0.743201, 0.80194366, 0.8933255, 0.9602004, 0.31492448,
        ],
        [
            0.39853078, 0.7087354, 0.8440881, 0.05036366, 0.12268871, 0.3816523,
        ],
        [
            0.8676317, 0.154903, 0.50054985, 0.66856235, 0.702614, 0.20872146,
        ],
    ] {
        assert!(tetrapod_offset_error_from(p) < STUCK_ERROR_CYCLES, "{p:?}");
    }
    // The reversed order itself, exactly: pairs (LF, RM) at 0, (LM, RH)
    // lifting 1/3 and (LH, RF) 2/3 of a cycle after them.
    let reversed = [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.0, 0.0, 1.0 / 3.0]
        .map(|o: f32| math::wrap01(0.99 - (1.0 - o)));
    assert!(tetrapod_offset_error_from(reversed) < STUCK_ERROR_CYCLES);
}

/// Seeded random starts ([`random_phases`] of seeds `0..STARTS`) for every
/// gait: none stuck. `cargo run --release --example gait -- --survey N`
/// counts the same for larger N.
#[test]
fn no_gait_stays_in_a_wrong_pattern_from_random_starts() {
    const STARTS: u64 = 300;
    for kind in GaitKind::ALL {
        let stuck: Vec<u64> = (0..STARTS)
            .filter(|seed| {
                settled_error_from(kind.gait(), random_phases(*seed)) >= STUCK_ERROR_CYCLES
            })
            .collect();
        assert!(
            stuck.is_empty(),
            "{}: stuck from seeds {stuck:?}",
            kind.name()
        );
    }
}

/// Gait changes at random moments while walking (seeded as the `gait`
/// example's `--survey`: from seed `s`, `p = random_phases(s)` picks the
/// gait walked from by `p[0]`, the other one changed to by `p[1]`, and the
/// moment `1 + 5 p[2]` s after the start): none ends in a wrong pattern,
/// and the new gait's minimum feet down holds from the end of the
/// transition on.
#[test]
fn no_gait_change_at_a_random_moment_ends_in_a_wrong_pattern() {
    const CHANGES: u64 = 300;
    let mut stuck = Vec::new();
    for seed in 0..CHANGES {
        let p = random_phases(seed);
        let from = (p[0] * 3.0) as usize % 3;
        let to = (from + 1 + (p[1] * 2.0) as usize % 2) % 3;
        let (from, to) = (GaitKind::ALL[from].gait(), GaitKind::ALL[to].gait());
        let mut e = GaitEngine::new(EngineConfig::with_gait(from)).unwrap();
        run(&mut e, &WALK, 1.0 + 5.0 * p[2], SETTLE_DT_S);
        e.set_gait(to);
        for _ in 0..(SETTLE_S / SETTLE_DT_S) as usize {
            let o = *e.tick(SETTLE_DT_S, &WALK).unwrap();
            // Three feet down in the transition, the new gait's minimum
            // from the first tick after it.
            let min = if e.in_transition() {
                3
            } else {
                to.min_feet_down()
            };
            assert!(stance_count(&o) >= min as usize, "seed {seed}");
        }
        assert!(!e.in_transition());
        if e.pattern_error_cycles() >= STUCK_ERROR_CYCLES {
            stuck.push(seed);
        }
    }
    assert!(
        stuck.is_empty(),
        "stuck after the changes of seeds {stuck:?}"
    );
}

#[test]
fn random_phases_are_in_range_and_differ_by_seed() {
    for seed in 0..1000 {
        assert!(random_phases(seed).iter().all(|p| (0.0..1.0).contains(p)));
    }
    assert_ne!(random_phases(1), random_phases(2));
    assert_eq!(random_phases(7), random_phases(7));
}

/// The pattern error is the largest phase deviation from the gait's
/// offsets: every leg in phase is half a cycle off the tripod (its two
/// tripods alternate, the paper's Table 2), and it falls to near zero as the
/// oscillators lock.
#[test]
fn pattern_error_is_half_a_cycle_in_phase_and_near_zero_locked() {
    let cfg = EngineConfig::default();
    let mut e = GaitEngine::with_phases(cfg, [0.0; 6]).unwrap();
    assert!(
        (e.pattern_error_cycles() - 0.5).abs() < 1e-6,
        "{}",
        e.pattern_error_cycles()
    );
    let mut e2 = GaitEngine::with_phases(cfg, [0.0, 0.5, 0.5, 0.0, 0.0, 0.5]).unwrap();
    let locked = e2.pattern_error_cycles();
    assert!(locked < 1e-6, "tripod phases: {locked}");
    run(&mut e, &cmd(0.05, 0.0, 0.0), 20.0, DT);
    assert!(
        e.pattern_error_cycles() < 0.02,
        "{}",
        e.pattern_error_cycles()
    );
    run(&mut e2, &cmd(0.05, 0.0, 0.0), 1.0, DT);
    assert!(e2.pattern_error_cycles() < 0.02);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// From any phases, while the oscillators find their offsets and the
    /// lift-off gates hold legs at their phase wrap, every foot in stance
    /// stays inside its workspace disc (`max_stride_m` round its neutral
    /// point), also turning: the governor slows the body when a held foot
    /// reaches the edge.
    #[test]
    fn stance_feet_stay_inside_their_discs_from_random_phases(
        p in proptest::array::uniform6(0.0f32..1.0),
        gait in 0usize..3,
        turn in proptest::bool::ANY,
    ) {
        let gait = [Gait::tripod(), Gait::tetrapod(), Gait::wave()][gait];
        let cfg = EngineConfig::with_gait(gait);
        let mut e = GaitEngine::with_phases(cfg, p).unwrap();
        let walk = if turn { cmd(0.1, 0.0, 0.4) } else { cmd(0.12, 0.0, 0.0) };
        let neutral = *e.neutral_feet_m();
        let mut worst = 0.0f32;
        for _ in 0..(3.0 / DT) as usize {
            let o = *e.tick(DT, &walk).unwrap();
            for (i, n) in neutral.iter().enumerate() {
                if o.stance[i] {
                    let f = e.state.legs[i].foot_m;
                    worst = worst.max((f[0] - n[0]).hypot(f[1] - n[1]));
                }
            }
        }
        prop_assert!(worst <= cfg.max_stride_m + 1e-5, "a stance foot {} m from its neutral point", worst);
    }
}
