//! Walking on five legs: a leg disabled at run time (a failed servo, a
//! damaged leg) is held up at its stow point and the other five walk the
//! five-leg gait ([`Gait::five_leg`](crate::Gait::five_leg)); re-enabled, it swings back down and
//! the six-leg gait returns. Both changes run as gait transitions (three
//! feet down at all times). While the leg is out, the other legs on its
//! side step closer to the gap (their neutral points turn about the coxa by
//! `EngineConfig::five_leg_turn_rad`), so that the body's centre stays
//! inside the support polygon of the five.

use super::{GaitEngine, State};
use crate::cadence::Transition;
use crate::error::Error;
use crate::leg::{LEG_COUNT, Leg, Side};
use crate::leg_state::LegState;
use crate::math;
use crate::trajectory;

impl GaitEngine {
    /// Disables `leg`: it leaves the pattern at once, ends a swing under way
    /// as usual, and is lifted to its stow point (above its neutral point,
    /// at the lift height) at its next lift-off, once the other legs keep
    /// their feet-down minimum without it. The other five switch to [`Gait::five_leg`](crate::Gait::five_leg) over
    /// one transition, whatever the gait mode, and the legs beside the gap
    /// step closer to it (see the module documentation). Disabling the disabled leg again does nothing.
    ///
    /// Errors, leaving the engine unchanged: another leg is disabled
    /// already ([`Error::LegAlreadyDisabled`]: one at a time), or the
    /// shifted workspace or the stow point and its paths are out of reach
    /// ([`Error::Kinematics`]).
    pub fn disable_leg(&mut self, leg: Leg) -> Result<(), Error> {
        match self.state.disabled {
            Some(d) if d == leg => return Ok(()),
            Some(disabled) => {
                return Err(Error::LegAlreadyDisabled {
                    disabled,
                    requested: leg,
                });
            }
            None => {}
        }
        let neutral = turned(&self.config, &self.neutral_m, &self.turn_target(Some(leg)));
        self.config.check_workspace(&neutral, Some(leg))?;
        self.check_stow(leg)?;
        let st = &mut self.state;
        st.disabled = Some(leg);
        st.osc.set_disabled(Some(leg));
        st.legs[leg.index()].disabled = true;
        self.begin_transition();
        Ok(())
    }

    /// Enables `leg` again: a stowed leg swings down from its stow point to
    /// its touch-down point (its phase restarts at lift-off and the
    /// coupling pulls it into the pattern), and the gait mode's six-leg
    /// gait returns over one transition. Enabling a leg that is not
    /// disabled does nothing.
    pub fn enable_leg(&mut self, leg: Leg) {
        if self.state.disabled != Some(leg) {
            return;
        }
        let st = &mut self.state;
        st.disabled = None;
        st.osc.set_disabled(None);
        let l = &mut st.legs[leg.index()];
        l.disabled = false;
        if l.stowed {
            // Swing down from where the foot is.
            l.stowed = false;
            l.swing_start_m = l.foot_m;
            l.swing_u = 0.0;
            st.osc.set_phase(leg.index(), 0.0);
        }
        self.begin_transition();
    }

    /// The disabled leg, if any.
    pub const fn disabled_leg(&self) -> Option<Leg> {
        self.state.disabled
    }

    /// A transition from the gait in effect to the one now asked for.
    fn begin_transition(&mut self) {
        self.state.transition = Some(Transition {
            from: self.state.gait,
            progress: 0.0,
        });
    }

    /// Each leg's neutral-point turn about its coxa with `disabled` out
    /// (rad, counter-clockwise seen from above): the operated side's other
    /// legs turn `five_leg_turn_rad` towards the gap, the rest not at all.
    fn turn_target(&self, disabled: Option<Leg>) -> [f32; LEG_COUNT] {
        let Some(gone) = disabled else {
            return [0.0; LEG_COUNT];
        };
        let rank = |l: Leg| l.segment() as u8;
        let turn = self.config.five_leg_turn_rad;
        Leg::ALL.map(|leg| {
            if leg == gone || leg.side() != gone.side() {
                return 0.0;
            }
            // Forward if the gap is ahead; a counter-clockwise turn moves a
            // left foot backward and a right foot forward.
            let forward = if rank(gone) > rank(leg) { 1.0 } else { -1.0 };
            let side = if leg.side() == Side::Left { -1.0 } else { 1.0 };
            forward * side * turn
        })
    }

    /// This tick's turns: the last ones moved towards their targets by at
    /// most `five_leg_turn_rad` per `transition_cycles` at the last tick's
    /// frequency, so touch-down points move on gradually.
    pub(super) fn turn_step(&self, dt_s: f32) -> [f32; LEG_COUNT] {
        let to = self.turn_target(self.state.disabled);
        let cfg = &self.config;
        let max_rad =
            cfg.five_leg_turn_rad * self.output.frequency_hz * dt_s / cfg.transition_cycles;
        let mut out = self.state.turn_rad;
        for (a, t) in out.iter_mut().zip(to) {
            *a += (t - *a).clamp(-max_rad, max_rad);
        }
        out
    }

    /// The neutral points of state `st`: each turned about its coxa.
    pub(super) fn turned_neutral(&self, st: &State) -> [[f32; 3]; LEG_COUNT] {
        turned(&self.config, &self.neutral_m, &st.turn_rad)
    }

    /// A disabled leg's stow point (body frame, m): above its unshifted
    /// neutral point by the lift height.
    fn stow_point(&self, i: usize) -> [f32; 3] {
        let n = self.neutral_m[i];
        [n[0], n[1], n[2] + self.config.lift_height_m]
    }

    /// Moves a stowing leg's foot on along its path to the stow point (one
    /// swing duration of the speed-driven mode, `swing_duration_s`).
    pub(super) fn stow(&self, leg: &mut LegState, i: usize, dt_s: f32) {
        let cfg = &self.config;
        leg.swing_u = (leg.swing_u + dt_s / cfg.swing_duration_s).min(1.0);
        leg.foot_m = stow_path(leg.swing_start_m, self.stow_point(i), cfg, leg.swing_u);
    }

    /// Every foot target of stowing and of the swing back down is in reach
    /// (sampled): stowing from the workspace's edge (16 directions) on the
    /// ground and raised by an early touch-down (a leg stows from stance),
    /// and swinging down to the farthest touch-down points from the stow
    /// point and from a quarter, half and three quarters along a stow (a leg
    /// enabled mid-stow). A target out of reach later would fail every tick.
    fn check_stow(&self, leg: Leg) -> Result<(), Error> {
        let cfg = &self.config;
        let i = leg.index();
        let (n, stow) = (self.neutral_m[i], self.stow_point(i));
        let (r_m, lift_m) = (cfg.max_stride_m, cfg.lift_height_m);
        cfg.geometry.inverse(leg, stow)?;
        for k in 0..16 {
            let (s, c) = math::sin_cos(k as f32 * math::TAU / 16.0);
            let edge = |raised_m: f32| [n[0] + r_m * c, n[1] + r_m * s, n[2] + raised_m];
            let landing = [n[0] + 0.5 * r_m * c, n[1] + 0.5 * r_m * s, n[2]];
            let along = [0.25, 0.5, 0.75].map(|u| stow_path(edge(0.0), stow, cfg, u));
            for j in 1..20 {
                let u = j as f32 / 20.0;
                for raised_m in cfg.stance_heights_m() {
                    cfg.geometry
                        .inverse(leg, stow_path(edge(raised_m), stow, cfg, u))?;
                }
                for from in [stow, along[0], along[1], along[2]] {
                    let lift = trajectory::swing_lift_m(lift_m, from[2] - n[2]);
                    let down = trajectory::swing_point(from, landing, lift, cfg.lift_crispness, u);
                    cfg.geometry.inverse(leg, down)?;
                }
            }
        }
        Ok(())
    }
}

/// The path from `start_m` to the stow point `stow_m` at progress `u`: a
/// swing curve with half the lift height, so the foot clears the ground as
/// it rises to the stow point.
fn stow_path(start_m: [f32; 3], stow_m: [f32; 3], cfg: &crate::EngineConfig, u: f32) -> [f32; 3] {
    trajectory::swing_point(
        start_m,
        stow_m,
        0.5 * cfg.lift_height_m,
        cfg.lift_crispness,
        u,
    )
}

/// `neutral` with each point turned by `turn_rad` about its leg's coxa axis.
fn turned(
    cfg: &crate::EngineConfig,
    neutral: &[[f32; 3]; LEG_COUNT],
    turn_rad: &[f32; LEG_COUNT],
) -> [[f32; 3]; LEG_COUNT] {
    let mut out = *neutral;
    for ((n, a), g) in out.iter_mut().zip(turn_rad).zip(cfg.geometry.legs.iter()) {
        if *a != 0.0 {
            let m = g.mount_body_m;
            let (s, c) = math::sin_cos(*a);
            let (dx, dy) = (n[0] - m[0], n[1] - m[1]);
            n[0] = m[0] + c * dx - s * dy;
            n[1] = m[1] + s * dx + c * dy;
        }
    }
    out
}
