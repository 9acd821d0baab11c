//! The gait engine: body command and contacts in, 18 joint targets out.
//!
//! One [`GaitEngine::tick`] does, in order: validate the inputs; slew the
//! body velocity within the acceleration limits (towards the command, scaled
//! down to the gait's top speed and if a stance foot could not otherwise
//! stay in its workspace); pick
//! the gait (fixed, in transition, or from the speed); choose the stepping
//! frequency so that no stance stroke exceeds `max_stride_m` (rate-limited,
//! so touch-down targets never jump; at most the frequency whose swing
//! lasts `min_swing_s`, which sets each gait's top speed); advance the coupled
//! oscillators (a swinging leg's phase no faster than a `min_swing_s` swing:
//! a leg a gate held behind the pattern catches up in stance, not by a
//! shorter swing than the servos were planned for); end
//! swings (phase reached the end of swing, or early touch-down sensed);
//! start swings at each leg's phase wrap or posterior extreme position
//! unless a gate holds it; move the feet (stance: straight line with the
//! ground; swing: smooth curve to the next touch-down point); solve the
//! inverse kinematics. State is committed only when every step succeeded,
//! so an error leaves the engine unchanged.
//!
//! Lift-off gates (a held leg keeps its phase just before the wrap):
//! - feet-down gate: a leg never lifts if fewer than the gait's minimum
//!   number of feet (3 during a transition or in the speed-driven mode, 4
//!   of the five while a leg is disabled) would stay on the ground. No timeout: this is the safety invariant.
//!   A transition ends only once the new gait's minimum is on the ground
//!   (swings begun under the three-feet rule have landed), so the gait's
//!   minimum holds at every tick outside a transition.
//! - neighbour gate (Walknet rule 1 and the load rule): a leg does not lift
//!   while an anterior, posterior or contralateral neighbour swings, or,
//!   with contact sensing, has no ground contact; at most
//!   `max_liftoff_delay_cycles`, then the leg lifts anyway.
//!
//! Posterior extreme position (Cruse's PEP): a stance foot that has moved
//! 85 % of `max_stride_m` from its neutral point lifts off at once (feet-down
//! gate permitting), whatever its phase; the coupling then pulls the phase
//! back into the pattern.
//!
//! Early touch-down: with contact sensing, contact late in a swing (the foot
//! within a quarter of the lift height of its path) ends it where the foot
//! is, and resets the leg's phase to the start of stance.
//!
//! Workspace: [`EngineConfig::validate`] checks that every foot reaches a
//! disc of radius `max_stride_m` around its neutral point (on the ground and
//! raised by an early touch-down) and every swing from its edge. The body
//! velocity is planned so stance feet stay inside; if a foot would still
//! leave it (only when a gate holds a leg at the edge), the body is slowed
//! at once, the one case where the acceleration limits give way.
//!
//! Settling: from any initial phases ([`GaitEngine::with_phases`]) and
//! after any gait change the oscillators must lock onto the gait's offsets,
//! never onto another pattern (see the `oscillator` module for the wrong
//! tetrapod pairing this rules out). A run is *stuck* when, after
//! [`SETTLE_S`] of walking straight ahead at [`SETTLE_SPEED_M_S`] in
//! [`SETTLE_DT_S`] ticks (counted from the start or from the gait change),
//! [`GaitEngine::pattern_error_cycles`] is [`STUCK_ERROR_CYCLES`] or more:
//! some leg's phase relative to LH (RH while LH is disabled) is that far
//! from the gait's offsets.
//! Tests and the `gait` example's `--survey` count stuck runs from seeded
//! random starts and random gait-change moments; none is allowed.

// Where the stages live: `tick` calls them in order. Slew, feet and IK are
// here; the workspace planning inside the slew and the governor after the
// gates in `governor.rs`; gait selection and frequency in `cadence.rs`;
// swing ends in `touchdown.rs`; the lift-off gates and the PEP in
// `gates.rs`; swing curves in `trajectory.rs`; the body -> leg frame change
// and the IK in `geometry.rs`.

use crate::cadence::{self, GaitChoice, Transition};
use crate::command::BodyCommand;
use crate::config::neutral_feet;
use crate::error::{Error, in_range};
use crate::gait::Gait;
use crate::gates::GateInputs;
use crate::geometry;
use crate::governor;
use crate::leg::{LEG_COUNT, Leg};
use crate::leg_state::LegState;
use crate::limb_state::LimbState;
use crate::math;
use crate::oscillator::Oscillators;
use crate::touchdown::{SwingEnds, touchdown_target};
use crate::trajectory;

pub use crate::config::{EngineConfig, GaitMode};

/// Largest accepted time step (s).
pub const MAX_DT_S: f32 = 0.05;

/// Settling check: seconds of walking after which the pattern must be
/// locked (see the module documentation).
pub const SETTLE_S: f32 = 12.0;
/// Settling check: the forward speed walked (m/s).
pub const SETTLE_SPEED_M_S: f32 = 0.08;
/// Settling check: the time step (s).
pub const SETTLE_DT_S: f32 = 0.004;
/// Settling check: a pattern error of this many cycles or more after
/// [`SETTLE_S`] is a stuck run.
pub const STUCK_ERROR_CYCLES: f32 = 0.02;

/// Inputs of one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Inputs {
    /// Desired body velocity.
    pub command: BodyCommand,
    /// Sensed ground contact per leg (threshold a load sensor yourself);
    /// `None` walks open loop.
    pub contacts: Option<[bool; LEG_COUNT]>,
    /// Sensed normal force per foot (N, finite and >= 0), e.g. a load
    /// cell's mean over the control period: with it the stance feet share
    /// the body's weight (see [`EngineConfig::load_sharing_m_s_n`]).
    /// `None`: no load sharing.
    pub loads_n: Option<[f32; LEG_COUNT]>,
}

impl Inputs {
    /// A command without contact sensing.
    pub const fn open_loop(command: BodyCommand) -> Self {
        Self {
            command,
            contacts: None,
            loads_n: None,
        }
    }

    /// A command with sensed contacts.
    pub const fn with_contacts(command: BodyCommand, contacts: [bool; LEG_COUNT]) -> Self {
        Self {
            command,
            contacts: Some(contacts),
            loads_n: None,
        }
    }

    /// A command with sensed contacts and foot loads (N).
    pub const fn with_loads(
        command: BodyCommand,
        contacts: [bool; LEG_COUNT],
        loads_n: [f32; LEG_COUNT],
    ) -> Self {
        Self {
            command,
            contacts: Some(contacts),
            loads_n: Some(loads_n),
        }
    }

    /// Checks the foot loads: each finite and >= 0.
    fn check(&self) -> Result<(), Error> {
        for f in self.loads_n.iter().flatten() {
            in_range("foot load (N)", *f, 0.0, f32::MAX)?;
        }
        Ok(())
    }
}

/// Outputs of one tick (arrays indexed by leg).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Output {
    /// Oscillator phase per leg (cycles, 0..1, 0 = lift-off).
    pub phase: [f32; LEG_COUNT],
    /// The paper's limb state per leg (quantised phase).
    pub limb_state: [LimbState; LEG_COUNT],
    /// True when the leg is in stance.
    pub stance: [bool; LEG_COUNT],
    /// Foot target in the body frame (m).
    pub foot_body_m: [[f32; 3]; LEG_COUNT],
    /// Joint targets (coxa, femur, tibia) per leg (rad).
    pub joint_angles_rad: [[f32; 3]; LEG_COUNT],
    /// Body velocity: the command after the acceleration limits, the
    /// gait's top speed ([`GaitEngine::top_speed_m_s`]) and the workspace.
    pub velocity: BodyCommand,
    /// Stepping frequency (Hz).
    pub frequency_hz: f32,
    /// Duty factor of the gait in effect.
    pub duty_factor: f32,
}

/// Everything a tick changes; committed only when the whole tick succeeded.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct State {
    osc: Oscillators,
    legs: [LegState; LEG_COUNT],
    velocity: BodyCommand,
    mode: GaitMode,
    gait: Gait,
    transition: Option<Transition>,
    /// Phase rates of the last tick (cycles/s).
    rates: [f32; LEG_COUNT],
    /// The disabled leg, if any (`disable_leg`).
    disabled: Option<Leg>,
    /// Turn of each neutral point about its coxa (rad): the legs beside a
    /// disabled leg step closer to the gap; 0 with six legs.
    turn_rad: [f32; LEG_COUNT],
}

/// The gait engine. No allocation, no clock: time comes in as `dt_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GaitEngine {
    config: EngineConfig,
    neutral_m: [[f32; 3]; LEG_COUNT],
    /// Sine and cosine of each mount yaw, for the body -> leg frame change.
    mount_sin_cos: [(f32, f32); LEG_COUNT],
    state: State,
    output: Output,
}

impl GaitEngine {
    /// An engine standing on all six feet at their neutral points, phases
    /// set to the gait's pattern with LF about to lift.
    pub fn new(config: EngineConfig) -> Result<Self, Error> {
        let gait = cadence::mode_gait(&config.mode, 0.0);
        let phases = Leg::ALL.map(|leg| gait.leg_phase(leg, 0.99));
        Self::with_phases(config, phases)
    }

    /// An engine standing on all six feet with the given initial oscillator
    /// phases (cycles, index = leg index).
    pub fn with_phases(config: EngineConfig, phases: [f32; LEG_COUNT]) -> Result<Self, Error> {
        config.validate()?;
        let neutral_m = neutral_feet(&config);
        let osc = Oscillators::new(phases, config.coupling_hz, config.max_phase_correction)?;
        let gait = cadence::mode_gait(&config.mode, 0.0);
        let legs = neutral_m.map(|foot_m| LegState {
            stance: true,
            swing_u: 0.0,
            swing_start_m: foot_m,
            foot_m,
            held_s: 0.0,
            disabled: false,
            stowed: false,
        });
        let mut joint_angles_rad = [[0.0; 3]; LEG_COUNT];
        for (leg, q) in Leg::ALL.iter().zip(joint_angles_rad.iter_mut()) {
            *q = config.geometry.inverse(*leg, neutral_m[leg.index()])?;
        }
        let state = State {
            osc,
            legs,
            velocity: BodyCommand::ZERO,
            mode: config.mode,
            gait,
            transition: None,
            rates: [config.min_frequency_hz; LEG_COUNT],
            disabled: None,
            turn_rad: [0.0; LEG_COUNT],
        };
        let output = Output {
            phase: osc.phases(),
            limb_state: [LimbState::S3; LEG_COUNT],
            stance: [true; LEG_COUNT],
            foot_body_m: neutral_m,
            joint_angles_rad,
            velocity: BodyCommand::ZERO,
            frequency_hz: config.min_frequency_hz,
            duty_factor: gait.duty_factor(),
        };
        let mount_sin_cos = config.geometry.legs.map(|l| math::sin_cos(l.mount_yaw_rad));
        Ok(Self {
            config,
            neutral_m,
            mount_sin_cos,
            state,
            output,
        })
    }

    /// The configuration.
    pub const fn config(&self) -> &EngineConfig {
        &self.config
    }

    /// The last output (after `new`, the standing pose).
    pub const fn output(&self) -> &Output {
        &self.output
    }

    /// Neutral foot points in the body frame (m).
    pub const fn neutral_feet_m(&self) -> &[[f32; 3]; LEG_COUNT] {
        &self.neutral_m
    }

    /// The gait in effect (blended while a transition runs).
    pub const fn gait(&self) -> &Gait {
        &self.state.gait
    }

    /// The current gait mode.
    pub const fn mode(&self) -> GaitMode {
        self.state.mode
    }

    /// Pattern error (cycles, 0..0.5): the largest deviation of any leg's
    /// oscillator phase relative to LH (RH while LH is disabled) from the
    /// relative phase the gait in
    /// effect asks for; 0 when locked. [`STUCK_ERROR_CYCLES`] or more after
    /// [`SETTLE_S`] is a stuck run.
    pub fn pattern_error_cycles(&self) -> f32 {
        self.state
            .osc
            .offset_error(&self.state.gait.offsets_cycles())
    }

    /// The top speed of the gait in effect (m/s, the fastest the ground may
    /// move under a neutral point; [`EngineConfig::top_speed_m_s`]): a
    /// faster command is walked at this speed, in its direction
    /// ([`Output::velocity`] says so).
    pub fn top_speed_m_s(&self) -> f32 {
        self.config.top_speed_m_s(&self.state.gait)
    }

    /// True while a gait transition runs.
    pub const fn in_transition(&self) -> bool {
        self.state.transition.is_some()
    }

    /// Switches to another gait while walking: duty factor and offsets blend
    /// over `transition_cycles`, and at least three feet stay down.
    pub fn set_gait(&mut self, gait: Gait) {
        self.set_mode(GaitMode::Fixed(gait));
    }

    /// Switches the gait mode (fixed gait or speed-driven) while walking.
    pub fn set_mode(&mut self, mode: GaitMode) {
        self.state.transition = Some(Transition {
            from: self.state.gait,
            progress: 0.0,
        });
        self.state.mode = mode;
    }

    /// Advances the engine by `dt_s` seconds (0 < dt_s <= 0.05). Errors
    /// (non-finite or out-of-limit command, bad time step, unreachable foot)
    /// leave the engine unchanged.
    pub fn tick(&mut self, dt_s: f32, inputs: &Inputs) -> Result<&Output, Error> {
        in_range("time step (s)", dt_s, 1e-7, MAX_DT_S)?;
        self.config.limits.check(&inputs.command)?;
        inputs.check()?;
        let cfg = &self.config;
        let mut st = self.state;
        st.turn_rad = self.turn_step(dt_s);
        let neutral = self.turned_neutral(&st);
        st.velocity = self.slew(&neutral, &inputs.command, dt_s);
        let choice = cadence::select_gait(cfg, &st.mode, &st.transition, &st.velocity, st.disabled);
        let mut ground_v_m_s = neutral.map(|n| st.velocity.ground_velocity_at(n));
        let last_hz = self.output.frequency_hz;
        let frequency_hz = cadence::frequency(cfg, &st.mode, &choice, &ground_v_m_s, last_hz, dt_s);
        let stepping = Stepping {
            stance_s: choice.duty / frequency_hz,
            choice,
            frequency_hz,
        };
        cadence::advance_transition(
            &mut st.transition,
            frequency_hz * dt_s,
            cfg.transition_cycles,
        );
        let lifted = self.step_legs(
            &mut st,
            &neutral,
            &stepping,
            &ground_v_m_s,
            inputs.contacts,
            dt_s,
        );
        let feet_down = st.legs.iter().filter(|l| l.stance && !l.disabled).count();
        let min_feet = cadence::settled_min_feet(&st.mode, st.disabled);
        cadence::end_transition(&mut st.transition, min_feet, feet_down);
        governor::govern(
            &mut st.velocity,
            &mut ground_v_m_s,
            &st.legs,
            &lifted,
            &neutral,
            cfg.max_stride_m,
            dt_s,
        );
        let feet = Feet {
            neutral_body_m: &neutral,
            ground_v_m_s: &ground_v_m_s,
            stance_s: stepping.stance_s,
        };
        self.move_feet(&mut st.legs, &lifted, &feet, dt_s);
        if let Some(loads_n) = inputs.loads_n {
            self.share_load(&mut st.legs, &lifted, &neutral, &loads_n, dt_s);
        }

        let phases = st.osc.phases();
        let mut out = self.output;
        legs_out(&mut out, &st.legs, &phases, &stepping.choice);
        self.solve_ik(&mut out)?;
        out.phase = phases;
        out.velocity = st.velocity;
        out.frequency_hz = frequency_hz;
        out.duty_factor = stepping.choice.duty;
        st.gait = stepping.choice.gait;
        self.state = st;
        self.output = out;
        Ok(&self.output)
    }

    /// The legs' stages: the oscillators propose this tick's phases, swings
    /// end, the lift-off gates start new ones, and the oscillators step
    /// (held legs stay put, reset legs jump). Returns the legs that lifted.
    #[inline]
    fn step_legs(
        &self,
        st: &mut State,
        neutral: &[[f32; 3]; LEG_COUNT],
        stepping: &Stepping,
        ground_v_m_s: &[[f32; 2]; LEG_COUNT],
        contacts: Option<[bool; LEG_COUNT]>,
        dt_s: f32,
    ) -> [bool; LEG_COUNT] {
        let cfg = &self.config;
        let choice = &stepping.choice;
        let mut rates_hz = st
            .osc
            .rates(stepping.frequency_hz, &choice.gait.offsets_cycles());
        // No swing shorter than `min_swing_s`: the coupling may slow a
        // swinging leg, never speed it past that swing's rate.
        let swing_cap_hz = cadence::max_frequency_hz(cfg, choice.swing_fraction);
        for (r, leg) in rates_hz.iter_mut().zip(st.legs.iter()) {
            if !leg.stance && !leg.stowed {
                *r = r.min(swing_cap_hz);
            }
        }
        let mut proposed_phase = st.osc.phases();
        for (p, r) in proposed_phase.iter_mut().zip(rates_hz.iter()) {
            *p += r * dt_s;
        }
        let reset_to_stance = SwingEnds {
            neutral_body_m: neutral,
            ground_v_m_s,
            proposed_phase: &proposed_phase,
            contacts,
            swing_fraction: choice.swing_fraction,
            lift_crispness: cfg.lift_crispness,
            stance_s: stepping.stance_s,
        }
        .end_swings(&mut st.legs);
        let lift = GateInputs {
            neutral_body_m: neutral,
            ground_v_m_s,
            proposed_phase: &proposed_phase,
            rates_hz: &rates_hz,
            contacts,
            swing_fraction: choice.swing_fraction,
            min_feet_down: choice.min_feet_down,
            max_stride_m: cfg.max_stride_m,
            max_delay_s: cfg.max_liftoff_delay_cycles / stepping.frequency_hz,
            dt_s,
            disabled: st.disabled,
        }
        .start_swings(&mut st.legs);
        advance_phases(
            &mut st.osc,
            &rates_hz,
            dt_s,
            &lift,
            &reset_to_stance,
            choice.swing_fraction,
        );
        st.rates = rates_hz;
        lift.lifted
    }

    /// Slew: the body velocity moves towards the command within the
    /// acceleration limits, no faster than the gait's top speed and than
    /// every stance foot can still brake before the edge of its workspace.
    #[inline]
    fn slew(
        &self,
        neutral: &[[f32; 3]; LEG_COUNT],
        command: &BodyCommand,
        dt_s: f32,
    ) -> BodyCommand {
        let within_top = governor::top_speed_limited(neutral, self.top_speed_m_s(), command);
        let target = governor::reserve_limited(
            &self.config,
            neutral,
            &self.state.legs,
            &self.state.osc.phases(),
            &self.state.rates,
            &within_top,
        );
        self.config.limits.slew(&self.state.velocity, &target, dt_s)
    }

    /// Feet: a stance foot that stays down moves with the ground in a
    /// straight line; a swing foot follows its curve from its lift-off point
    /// to its touch-down target; a disabled leg's foot moves to its stow
    /// point and stays there.
    #[inline]
    fn move_feet(
        &self,
        legs: &mut [LegState; LEG_COUNT],
        lifted: &[bool; LEG_COUNT],
        feet: &Feet,
        dt_s: f32,
    ) {
        let cfg = &self.config;
        let ground_v_m_s = feet.ground_v_m_s;
        for (i, leg) in legs.iter_mut().enumerate() {
            if leg.stance {
                if !lifted[i] {
                    leg.foot_m[0] += ground_v_m_s[i][0] * dt_s;
                    leg.foot_m[1] += ground_v_m_s[i][1] * dt_s;
                }
            } else if leg.stowed {
                self.stow(leg, i, dt_s);
            } else {
                let n = feet.neutral_body_m[i];
                let target = touchdown_target(n, ground_v_m_s[i], feet.stance_s);
                leg.foot_m = trajectory::swing_point(
                    leg.swing_start_m,
                    target,
                    trajectory::swing_lift_m(cfg.lift_height_m, leg.swing_start_m[2] - n[2]),
                    cfg.lift_crispness,
                    leg.swing_u,
                );
            }
        }
    }

    /// Load sharing: each stance foot that stays down moves down if it
    /// carries less than the stance feet's mean load and up if more, at
    /// `load_sharing_m_s_n` per newton of difference, so the moves add up
    /// to nothing (the body keeps its height) while the weight spreads over
    /// every foot. A foot stays between `load_sharing_max_m` below the
    /// ground plane and as high as an early touch-down leaves it (the
    /// checked workspace).
    #[inline]
    fn share_load(
        &self,
        legs: &mut [LegState; LEG_COUNT],
        lifted: &[bool; LEG_COUNT],
        neutral: &[[f32; 3]; LEG_COUNT],
        loads_n: &[f32; LEG_COUNT],
        dt_s: f32,
    ) {
        let cfg = &self.config;
        if cfg.load_sharing_m_s_n == 0.0 {
            return;
        }
        let sharing = |i: usize, leg: &LegState| leg.stance && !lifted[i] && !leg.disabled;
        let (mut count, mut total_n) = (0u8, 0.0f32);
        for (i, leg) in legs.iter().enumerate() {
            if sharing(i, leg) {
                count += 1;
                total_n += loads_n[i];
            }
        }
        // (With no foot sharing there is nothing to move.)
        let mean_n = total_n / f32::from(count.max(1));
        let [_, raised_m, _] = cfg.stance_heights_m();
        for (i, leg) in legs.iter_mut().enumerate() {
            if sharing(i, leg) {
                let plane_m = neutral[i][2];
                let z = leg.foot_m[2] + cfg.load_sharing_m_s_n * (loads_n[i] - mean_n) * dt_s;
                leg.foot_m[2] = z.clamp(plane_m - cfg.load_sharing_max_m, plane_m + raised_m);
            }
        }
    }

    /// IK: the joint angles (rad) of `out` for its feet; the first leg out
    /// of reach is the error.
    #[inline]
    fn solve_ik(&self, out: &mut Output) -> Result<(), Error> {
        for (((leg, q), foot_body_m), sin_cos) in Leg::ALL
            .iter()
            .zip(out.joint_angles_rad.iter_mut())
            .zip(out.foot_body_m.iter())
            .zip(self.mount_sin_cos.iter())
        {
            let g = self.config.geometry.leg(*leg);
            let foot_leg_m = geometry::leg_from_body(g.mount_body_m, *sin_cos, *foot_body_m);
            *q = g
                .inverse_leg_frame(foot_leg_m)
                .map_err(|error| Error::Kinematics { leg: *leg, error })?;
        }
        Ok(())
    }
}

/// Where the feet of one tick go: neutral points (turned while a leg is
/// disabled) and the ground under them (body frame).
struct Feet<'a> {
    neutral_body_m: &'a [[f32; 3]; LEG_COUNT],
    ground_v_m_s: &'a [[f32; 2]; LEG_COUNT],
    /// Duration of a stance (s).
    stance_s: f32,
}

/// The gait and stepping rate of one tick.
struct Stepping {
    choice: GaitChoice,
    /// Stepping frequency (Hz).
    frequency_hz: f32,
    /// Duration of a stance at this frequency (s).
    stance_s: f32,
}

mod five_legs;
mod phases;
use phases::{advance_phases, legs_out};
#[cfg(test)]
mod tests;
