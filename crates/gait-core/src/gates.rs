//! Lift-off: which stance legs start their swing this tick.
//!
//! A stance leg asks to lift at its phase wrap, or at once at its
//! posterior extreme position (Cruse's PEP: the foot has moved
//! [`PEP_FRACTION`] of `max_stride_m` out from its neutral point). Two gates
//! stand in its way (see the `engine` module documentation): the feet-down
//! gate, never passed, and the neighbour gate (Walknet rule 1 and the load
//! rule), passed anyway after `max_liftoff_delay_cycles` or at the PEP. A
//! held leg keeps its phase just before the wrap.

use crate::leg::{LEG_COUNT, Leg};
use crate::leg_state::LegState;
use crate::math;
use crate::oscillator;

/// A stance foot this far from its neutral point (as a fraction of the
/// workspace radius `max_stride_m`), moving outward, lifts off at once.
pub(crate) const PEP_FRACTION: f32 = 0.85;

/// What the gates read in one tick (arrays indexed by leg).
pub(crate) struct GateInputs<'a> {
    /// Neutral foot points (body frame, m).
    pub(crate) neutral_body_m: &'a [[f32; 3]; LEG_COUNT],
    /// Ground velocity under each neutral point (body frame, m/s).
    pub(crate) ground_v_m_s: &'a [[f32; 2]; LEG_COUNT],
    /// Phases after this tick's oscillator step, before any hold (cycles;
    /// 1 or more at the wrap).
    pub(crate) proposed_phase: &'a [f32; LEG_COUNT],
    /// This tick's phase rates (cycles/s).
    pub(crate) rates_hz: &'a [f32; LEG_COUNT],
    /// Sensed ground contact, if any.
    pub(crate) contacts: Option<[bool; LEG_COUNT]>,
    /// Fraction of the cycle spent in swing.
    pub(crate) swing_fraction: f32,
    /// Feet that must stay on the ground.
    pub(crate) min_feet_down: u8,
    /// Workspace radius (m).
    pub(crate) max_stride_m: f32,
    /// Longest lift-off delay by the neighbour gate (s).
    pub(crate) max_delay_s: f32,
    /// Time step (s).
    pub(crate) dt_s: f32,
    /// The disabled leg, if any: not a neighbour of any leg (its front and
    /// hind neighbours become each other's, see [`oscillator::edges`]).
    pub(crate) disabled: Option<Leg>,
}

/// What the gates decided (arrays indexed by leg).
pub(crate) struct LiftOffs {
    /// The leg lifted off this tick.
    pub(crate) lifted: [bool; LEG_COUNT],
    /// A gate held the leg at its phase wrap: its phase must not advance.
    pub(crate) held: [bool; LEG_COUNT],
    /// The leg lifted at the PEP before its phase wrapped: its phase
    /// restarts at 0 (lift-off).
    pub(crate) pep_reset: [bool; LEG_COUNT],
}

impl GateInputs<'_> {
    /// Starts the swings the gates let through, legs in index order (a leg
    /// that lifts counts as off the ground for the legs after it), and
    /// counts the time a held leg waits.
    #[inline]
    pub(crate) fn start_swings(&self, legs: &mut [LegState; LEG_COUNT]) -> LiftOffs {
        let mut out = LiftOffs {
            lifted: [false; LEG_COUNT],
            held: [false; LEG_COUNT],
            pep_reset: [false; LEG_COUNT],
        };
        let mut on_ground = legs.iter().filter(|l| l.stance && !l.disabled).count();
        let (edges, n_edges) = oscillator::edges(self.disabled);
        for leg in Leg::ALL {
            let i = leg.index();
            if !legs[i].stance {
                continue;
            }
            let at_pep = self.at_pep(i, &legs[i]);
            let wrapped = self.proposed_phase[i] >= 1.0;
            if !wrapped && !at_pep {
                continue;
            }
            // A disabled leg still down no longer counts among the feet on
            // the ground (`on_ground`) and lifts to be stowed once the others
            // hold their minimum without it.
            let min = self.min_feet_down as usize;
            let feet_ok = if legs[i].disabled {
                on_ground >= min
            } else {
                on_ground > min
            };
            // The neighbour gate: every anterior, posterior and contralateral
            // neighbour is down and, with contact sensing, loaded. A
            // neighbour that lands within the next tick counts as down: ties
            // at exact touch-down times must not stall the gait. (A closure,
            // not a method: the thumbv7em build inlines it, 150 B less.)
            let neighbours_ok = edges[..n_edges].iter().all(|&(a, b)| {
                let j = if a == i {
                    b
                } else if b == i {
                    a
                } else {
                    return true;
                };
                let landing =
                    self.proposed_phase[j] + self.rates_hz[j] * self.dt_s >= self.swing_fraction;
                let down = legs[j].stance || landing;
                let loaded = self.contacts.is_none_or(|c| c[j]);
                down && loaded
            });
            let timed_out = legs[i].held_s >= self.max_delay_s;
            if feet_ok && (neighbours_ok || timed_out || at_pep) {
                out.lifted[i] = true;
                on_ground -= usize::from(!legs[i].disabled);
                let l = &mut legs[i];
                l.stance = false;
                l.held_s = 0.0;
                l.swing_start_m = l.foot_m;
                l.stowed = l.disabled;
                if wrapped && !l.disabled {
                    l.swing_u = math::wrap01(self.proposed_phase[i]) / self.swing_fraction;
                } else {
                    // A swing from its start, or a disabled leg's stowing.
                    l.swing_u = 0.0;
                    out.pep_reset[i] = !wrapped;
                }
            } else if wrapped {
                out.held[i] = true;
                legs[i].held_s += self.dt_s;
            }
        }
        out
    }

    /// Posterior extreme position (Cruse): the stance foot of leg `i` is
    /// far out along its stance motion and still moving outward.
    fn at_pep(&self, i: usize, leg: &LegState) -> bool {
        let (px, py) = leg.offset_from_m(self.neutral_body_m[i]);
        let gv = self.ground_v_m_s[i];
        let outward = px * gv[0] + py * gv[1] > 0.0;
        let pep_m = PEP_FRACTION * self.max_stride_m;
        outward && px * px + py * py >= pep_m * pep_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        /// One stance leg, mid-stance (its phase not wrapped), the others at
        /// their neutral points: it lifts off exactly when its foot is 0.85
        /// of the workspace radius or more from its neutral point (the PEP
        /// fraction documented in this module) and the ground under it moves
        /// it further out (offset · velocity > 0), and then its phase
        /// restarts. Cases within 1e-4 of either boundary are skipped.
        #[test]
        fn a_foot_lifts_at_the_pep_and_only_there(
            leg in 0usize..LEG_COUNT,
            frac in 0.0f32..1.3, angle in -3.2f32..3.2,
            speed in 0.0f32..0.3, heading in -3.2f32..3.2,
            stride in 0.02f32..0.12,
        ) {
            let neutral: [[f32; 3]; LEG_COUNT] = core::array::from_fn(|i| {
                let yaw = i as f32 * 1.047 + 0.5;
                [0.16 * yaw.cos(), 0.16 * yaw.sin(), -0.09]
            });
            let (ox, oy) = (frac * stride * angle.cos(), frac * stride * angle.sin());
            let (vx, vy) = (speed * heading.cos(), speed * heading.sin());
            let along = ox * vx + oy * vy;
            prop_assume!((frac - 0.85).abs() > 1e-4 && along.abs() > 1e-7);
            let mut ground_v = [[0.0f32; 2]; LEG_COUNT];
            ground_v[leg] = [vx, vy];
            let mut legs = [LegState {
                stance: true, swing_u: 0.0, swing_start_m: [0.0; 3], foot_m: [0.0; 3],
                held_s: 0.0, disabled: false, stowed: false,
            }; LEG_COUNT];
            for (l, n) in legs.iter_mut().zip(&neutral) {
                l.foot_m = *n;
            }
            legs[leg].foot_m = [neutral[leg][0] + ox, neutral[leg][1] + oy, -0.09];
            let inputs = GateInputs {
                neutral_body_m: &neutral,
                ground_v_m_s: &ground_v,
                proposed_phase: &[0.3; LEG_COUNT],
                rates_hz: &[1.0; LEG_COUNT],
                contacts: None,
                swing_fraction: 0.5,
                min_feet_down: 3,
                max_stride_m: stride,
                max_delay_s: 1.0,
                dt_s: 0.01,
                disabled: None,
            };
            let out = inputs.start_swings(&mut legs);
            let expected = frac >= 0.85 && along > 0.0;
            prop_assert_eq!(out.lifted[leg], expected, "offset {:?} v {:?}", (ox, oy), (vx, vy));
            prop_assert_eq!(out.pep_reset[leg], expected);
            prop_assert_eq!(legs[leg].stance, !expected);
            for j in (0..LEG_COUNT).filter(|&j| j != leg) {
                prop_assert!(!out.lifted[j], "leg {} at its neutral point lifted", j);
            }
        }
    }
}
