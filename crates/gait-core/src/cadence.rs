//! Gait selection and stepping frequency: which gait one tick walks
//! (fixed, blended in a transition, or from the speed) and how fast it
//! steps so that no stance stroke exceeds `max_stride_m`.

use crate::command::BodyCommand;
use crate::config::{EngineConfig, GaitMode};
use crate::gait::Gait;
use crate::leg::{LEG_COUNT, Leg};
use crate::math;

/// A gait transition in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Transition {
    /// The gait blended from.
    pub(crate) from: Gait,
    /// Progress in [0, 1].
    pub(crate) progress: f32,
}

/// The gait in effect for one tick.
pub(crate) struct GaitChoice {
    /// The gait.
    pub(crate) gait: Gait,
    /// Its duty factor.
    pub(crate) duty: f32,
    /// `1 - duty`: the fraction of the cycle in swing.
    pub(crate) swing_fraction: f32,
    /// Feet that must stay on the ground (3 during a transition or in the
    /// speed-driven mode).
    pub(crate) min_feet_down: u8,
}

/// Gait selection: the gait `mode` asks for at body velocity `velocity`
/// (the five-leg gait whatever the mode while a leg is `disabled`),
/// blended while a transition runs.
#[inline]
pub(crate) fn select_gait(
    cfg: &EngineConfig,
    mode: &GaitMode,
    transition: &Option<Transition>,
    velocity: &BodyCommand,
    disabled: Option<Leg>,
) -> GaitChoice {
    // The speed (a square root) only matters in the speed-driven mode.
    let target = match (disabled, mode) {
        (Some(leg), _) => Gait::five_leg(leg),
        (None, GaitMode::Fixed(g)) => *g,
        (None, GaitMode::SpeedDriven) => mode_gait(mode, speed_fraction(cfg, velocity)),
    };
    // A transition at progress 1 waits for the target's feet down (see
    // `end_transition`): the target gait, with its own minimum.
    let blending = transition.filter(|t| t.progress < 1.0);
    let gait = match blending {
        Some(t) => Gait::blend(&t.from, &target, t.progress),
        None => target,
    };
    let duty = gait.duty_factor();
    let min_feet_down = if blending.is_some() {
        3
    } else {
        settled_min_feet(mode, disabled)
    };
    GaitChoice {
        gait,
        duty,
        swing_fraction: 1.0 - duty,
        min_feet_down,
    }
}

/// The square of the fastest ground speed among `ground_v_m_s` (m²/s²):
/// the one the stride rule steps for.
#[inline]
pub(crate) fn fastest_sq(ground_v_m_s: &[[f32; 2]; LEG_COUNT]) -> f32 {
    ground_v_m_s
        .iter()
        .fold(0.0f32, |m, gv| m.max(gv[0] * gv[0] + gv[1] * gv[1]))
}

/// The highest stepping frequency (Hz) of a gait whose swing takes
/// `swing_fraction` of a cycle: the one whose swing lasts
/// `min_swing_s`, the shortest swing the engine asks of the servos.
#[inline]
pub(crate) fn max_frequency_hz(cfg: &EngineConfig, swing_fraction: f32) -> f32 {
    swing_fraction / cfg.min_swing_s
}

/// Frequency: the stepping frequency (Hz) at which no stance stroke is
/// longer than `max_stride_m`, at most [`max_frequency_hz`] (the body's
/// speed is held to what that allows, `GaitEngine::top_speed_m_s`), moved
/// from the last tick's `last_hz` by at most `max_frequency_rate_hz_s`.
/// `ground_v_m_s` is the ground velocity under each neutral point (body
/// frame, m/s).
#[inline]
pub(crate) fn frequency(
    cfg: &EngineConfig,
    mode: &GaitMode,
    choice: &GaitChoice,
    ground_v_m_s: &[[f32; 2]; LEG_COUNT],
    last_hz: f32,
    dt_s: f32,
) -> f32 {
    let fastest_sq = fastest_sq(ground_v_m_s);
    let base_hz = match mode {
        GaitMode::Fixed(_) => cfg.min_frequency_hz,
        GaitMode::SpeedDriven => cfg
            .min_frequency_hz
            .max(choice.swing_fraction / cfg.swing_duration_s),
    };
    let fastest_m_s = math::sqrt(fastest_sq);
    let wanted_hz = base_hz
        .max(fastest_m_s * choice.duty / cfg.max_stride_m)
        .min(max_frequency_hz(cfg, choice.swing_fraction));
    let max_step_hz = cfg.max_frequency_rate_hz_s * dt_s;
    last_hz + (wanted_hz - last_hz).clamp(-max_step_hz, max_step_hz)
}

/// The fastest body motion as a fraction of the limits, in [0, 1].
fn speed_fraction(config: &EngineConfig, v: &BodyCommand) -> f32 {
    let lin = v.speed_m_s() / config.limits.max_speed_m_s;
    let yaw = math::abs(v.yaw_rate_rad_s) / config.limits.max_yaw_rate_rad_s;
    lin.max(yaw).clamp(0.0, 1.0)
}

/// The gait a mode asks for at `speed_fraction`.
pub(crate) fn mode_gait(mode: &GaitMode, speed_fraction: f32) -> Gait {
    match mode {
        GaitMode::Fixed(g) => *g,
        // The fraction is clamped to [0, 1], so this cannot fail; the
        // tripod is a harmless fallback all the same.
        GaitMode::SpeedDriven => Gait::for_speed(speed_fraction).unwrap_or_else(|_| Gait::tripod()),
    }
}

/// Moves a running transition on by `cycles` of a `transition_cycles` long
/// blend, up to its end (progress 1).
#[inline]
pub(crate) fn advance_transition(
    transition: &mut Option<Transition>,
    cycles: f32,
    transition_cycles: f32,
) {
    if let Some(t) = transition {
        t.progress = (t.progress + cycles / transition_cycles).min(1.0);
    }
}

/// Feet that must stay on the ground outside a transition: the fixed gait's
/// minimum, 3 in the speed-driven mode, 4 of the five legs while one is
/// disabled.
pub(crate) fn settled_min_feet(mode: &GaitMode, disabled: Option<Leg>) -> u8 {
    match (disabled, mode) {
        (Some(leg), _) => Gait::five_leg(leg).min_feet_down(),
        (None, GaitMode::Fixed(g)) => g.min_feet_down(),
        (None, GaitMode::SpeedDriven) => 3,
    }
}

/// Ends a transition that has reached progress 1 once `feet_down` feet are
/// on the ground, at least `min_feet` ([`settled_min_feet`]), so that this
/// minimum holds from the first tick after
/// the transition: swings started under the transition's three-feet rule
/// may still be in the air when the blend ends, and until they land no leg
/// lifts that would break the new minimum (`select_gait`).
#[inline]
pub(crate) fn end_transition(transition: &mut Option<Transition>, min_feet: u8, feet_down: usize) {
    if transition.is_some_and(|t| t.progress >= 1.0) && feet_down >= min_feet as usize {
        *transition = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn choice(mode: GaitMode, progress: Option<f32>) -> GaitChoice {
        let cfg = EngineConfig::default();
        let transition = progress.map(|progress| Transition {
            from: Gait::tripod(),
            progress,
        });
        select_gait(&cfg, &mode, &transition, &BodyCommand::default(), None)
    }

    #[test]
    fn a_blend_keeps_three_feet_and_a_finished_one_the_new_gaits_minimum() {
        let wave = GaitMode::Fixed(Gait::wave());
        // Mid-blend: the three-feet rule of a transition.
        assert_eq!(choice(wave, Some(0.5)).min_feet_down, 3);
        // Progress 1, waiting for the swings to land: the wave gait itself
        // (duty 5/6) with its own minimum, five feet down (one leg swings at
        // a time; the project's reference notes, section 2).
        let done = choice(wave, Some(1.0));
        assert_eq!(done.gait, Gait::wave());
        assert_eq!(done.min_feet_down, 5);
        assert!((done.duty - 5.0 / 6.0).abs() < 1e-6);
        assert!((done.swing_fraction - 1.0 / 6.0).abs() < 1e-6);
        // Settled: the same.
        assert_eq!(choice(wave, None).min_feet_down, 5);
        // The speed-driven mode keeps three feet down outside a transition.
        assert_eq!(choice(GaitMode::SpeedDriven, None).min_feet_down, 3);
    }
}
