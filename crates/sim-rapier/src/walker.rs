//! The closed loop: body command -> gait-core -> joint targets -> servos, with the
//! sensed foot contacts fed back into gait-core every control tick. Physics runs
//! at its own (integer multiple) rate.

use std::fs::File;

use gait_core::{BodyCommand, EngineConfig, Gait, GaitEngine, GaitMode, Inputs, Leg, Output};
use robot_urdf::gait_geometry;

use crate::mcap_log::McapLog;
use crate::metrics::{Recorder, Sample, Summary};
use crate::{RobotDescription, Sim, SimConfig, SimError};

/// Closed-loop parameters.
#[derive(Debug, Clone, Copy)]
pub struct WalkerConfig {
    /// Physics parameters.
    pub sim: SimConfig,
    /// Gait engine parameters (its geometry is replaced by the one read from the URDF).
    pub engine: EngineConfig,
    /// Physics steps per control tick (control rate = 1 / (dt * this)).
    pub physics_steps_per_control: u32,
    /// Feed the sensed foot contacts back into gait-core.
    pub contact_feedback: bool,
    /// Contact sensing as a load cell: a foot is sensed down when its normal force,
    /// averaged over the control period, exceeds this fraction of its share of the
    /// body weight (`m g / 6`). In `[0, 1]`.
    pub contact_load_fraction: f32,
    /// Heading-hold gain (1/s): the commanded yaw rate is integrated into a reference
    /// heading and `gain * (reference - measured heading)` is added to the yaw rate sent
    /// to gait-core, so foot slip does not make the body turn slower than commanded or
    /// drift while walking straight. 0 turns the loop off.
    pub heading_hold_gain_per_s: f32,
    /// Largest heading error the hold loop keeps (rad); beyond it the reference is
    /// pulled along with the body, so a turn the robot cannot follow does not wind up.
    pub heading_hold_max_error_rad: f32,
}

impl Default for WalkerConfig {
    fn default() -> Self {
        let mut engine = EngineConfig::default();
        // Our robot's servos allow a faster walk than gait-core's conservative default
        // (its yaw-rate limit stays: faster turns on the spot leave the tibia's range).
        engine.limits.max_speed_m_s = 0.25;
        // Load sharing from the walker's sensed foot loads: gait-core's gain is per
        // newton, so it is the robot's (2.0 kg, kp 150 servos). 0.0005 m/s/N brings
        // every gait's measured duty factor within 0.05 of nominal
        // (docs/performance/sim-rapier.md); off, the wave's hind feet stand unloaded.
        // The feet then move under 1 mm below the ground plane: a 3 mm cap (gait-core's
        // 10 mm default is checked against the legs' reach) keeps tall stances reachable.
        engine.load_sharing_m_s_n = 0.0005;
        engine.load_sharing_max_m = 0.003;
        Self {
            sim: SimConfig::default(),
            engine,
            physics_steps_per_control: 2,
            contact_feedback: true,
            contact_load_fraction: 0.1,
            heading_hold_gain_per_s: 1.5,
            heading_hold_max_error_rad: 0.25,
        }
    }
}

impl WalkerConfig {
    /// The throughput preset: [`SimConfig::fast`] physics (dt 1/60 s, one solver
    /// iteration with 8 velocity passes, servo damping compensated for the step) with
    /// gait-core ticking every physics step (60 Hz control). About 6x the default's
    /// throughput (130-185x real time on one core in `make bench-sim`); what it costs in
    /// accuracy is measured in `docs/performance/sim-rapier.md` (the tripod's measured
    /// stance is 0.02-0.05 of the cycle longer: the neighbour's touch-down is sensed a
    /// 60 Hz tick later, and the lifting foot stays loaded for a tick; the wave's is
    /// up to 0.084 shorter, which [`WalkerConfig::balanced`] fixes).
    pub fn fast() -> Self {
        Self {
            sim: SimConfig::fast(),
            physics_steps_per_control: 1,
            ..Self::default()
        }
    }

    /// The fast preset's 1/60 s step and 60 Hz control with the step split into two
    /// substeps ([`SimConfig::balanced`]): about 1.7 times the fast preset's cost per
    /// step, under a third of the default's per simulated second (98-104x real time on
    /// one core of the 2-core benchmark VM at its usual speed). What the second substep
    /// buys: the fast preset's wave has legs measuring a duty factor up to 0.084 under
    /// nominal (a foot landing hard in one 1/60 s substep kicks its neighbours off the
    /// ground for a tick); this preset keeps every gait's within 0.05, as the default
    /// does, and passes the default's walking checks (`docs/performance/sim-rapier.md`).
    pub fn balanced() -> Self {
        Self {
            sim: SimConfig::balanced(),
            ..Self::fast()
        }
    }
}

/// The robot under closed-loop gait control in physics.
pub struct Walker {
    sim: Sim,
    engine: GaitEngine,
    config: WalkerConfig,
    recorder: Recorder,
    last: Output,
    log: Option<McapLog<File>>,
    /// Reference heading of the heading-hold loop (rad, world yaw).
    heading_ref_rad: f64,
    /// Each foot's mean normal force over the last control period (N); a foot
    /// is sensed down above `contact_load_n` ([`Walker::sensed_contacts`]).
    loads_n: [f32; 6],
    /// The load above which a foot is sensed down (N).
    contact_load_n: f32,
    /// Set when the run failed after its state had advanced, or on `close`: every
    /// later tick is [`SimError::Stopped`] (time and cause).
    stopped: Option<(f64, String)>,
}

impl std::fmt::Debug for Walker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Walker")
            .field("sim", &self.sim)
            .finish_non_exhaustive()
    }
}

impl Walker {
    /// Builds the gait engine from the URDF's geometry and the simulation standing in
    /// the engine's initial pose.
    pub fn new(desc: RobotDescription, mut config: WalkerConfig) -> Result<Self, SimError> {
        if config.physics_steps_per_control == 0 {
            return Err(SimError::BadParameter {
                name: "physics_steps_per_control",
                value: 0.0,
                why: "must be >= 1",
            });
        }
        if !(0.0..=1.0).contains(&config.contact_load_fraction) {
            return Err(SimError::BadParameter {
                name: "contact_load_fraction",
                value: config.contact_load_fraction as f64,
                why: "must be in [0, 1]",
            });
        }
        for (name, value) in [
            ("heading_hold_gain_per_s", config.heading_hold_gain_per_s),
            (
                "heading_hold_max_error_rad",
                config.heading_hold_max_error_rad,
            ),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::BadParameter {
                    name,
                    value: value as f64,
                    why: "must be finite and >= 0",
                });
            }
        }
        let control_dt = config.sim.dt_s * config.physics_steps_per_control as f32;
        // (A non-finite dt_s is SimConfig's error, reported by Sim::new.)
        let too_long = control_dt > gait_core::MAX_DT_S || control_dt.is_infinite();
        if config.sim.dt_s.is_finite() && too_long {
            return Err(SimError::BadParameter {
                name: "physics_steps_per_control",
                value: config.physics_steps_per_control as f64,
                why: "dt_s * physics_steps_per_control (the control period) must be <= gait_core::MAX_DT_S",
            });
        }
        config.engine.geometry = gait_geometry(&desc)?;
        let engine = GaitEngine::new(config.engine)?;
        let out = *engine.output();
        let sim = Sim::new(desc, config.sim, out.joint_angles_rad)?;
        let control_dt = config.sim.dt_s as f64 * config.physics_steps_per_control as f64;
        let nominal = config.engine.stand_height_m + sim.description().legs[0].foot_radius_m;
        let heading_ref_rad = sim.body_state().roll_pitch_yaw_rad[2] as f64;
        let contact_load_n = config.contact_load_fraction * sim.total_mass_kg() * 9.81 / 6.0;
        let loads_n = sim.foot_contacts().map(|c| c.normal_force_n);
        let recorder = Recorder::new(
            control_dt,
            nominal as f64,
            sim.description().body_length_m as f64,
            sim.body_state(),
        );
        Ok(Self {
            sim,
            engine,
            config,
            recorder,
            last: out,
            log: None,
            heading_ref_rad,
            loads_n,
            contact_load_n,
            stopped: None,
        })
    }

    /// The default robot (`assets/hexapod.urdf`) with a gait.
    pub fn hexapod(gait: Gait) -> Result<Self, SimError> {
        let mut config = WalkerConfig::default();
        config.engine.mode = GaitMode::Fixed(gait);
        Self::new(RobotDescription::hexapod()?, config)
    }

    /// Control period, seconds.
    pub fn control_dt_s(&self) -> f32 {
        self.config.sim.dt_s * self.config.physics_steps_per_control as f32
    }

    /// The simulation.
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// Mutable simulation access (to add walls).
    pub fn sim_mut(&mut self) -> &mut Sim {
        &mut self.sim
    }

    /// The gait engine.
    pub fn engine(&self) -> &GaitEngine {
        &self.engine
    }

    /// The configuration.
    pub fn config(&self) -> &WalkerConfig {
        &self.config
    }

    /// The last tick's gait output.
    pub fn last_tick(&self) -> &Output {
        &self.last
    }

    /// Changes the gait while walking (gait-core blends it in).
    pub fn set_gait(&mut self, gait: Gait) {
        self.engine.set_gait(gait);
    }

    /// Disables a leg while walking: gait-core stows it and walks the
    /// five-leg gait (`GaitEngine::disable_leg`).
    pub fn disable_leg(&mut self, leg: Leg) -> Result<(), SimError> {
        Ok(self.engine.disable_leg(leg)?)
    }

    /// Enables a disabled leg again (`GaitEngine::enable_leg`).
    pub fn enable_leg(&mut self, leg: Leg) {
        self.engine.enable_leg(leg);
    }

    /// The metrics recorder.
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// Mutable recorder access (to mark goal times).
    pub fn recorder_mut(&mut self) -> &mut Recorder {
        &mut self.recorder
    }

    /// One control tick: gait-core with the last sensed contacts, joint targets to the
    /// servos, then the physics steps of one control period.
    ///
    /// A command that is not finite or outside the engine's limits
    /// (`config.engine.limits`: speed, yaw rate) is an error that leaves the walker
    /// unchanged. An error after the state has advanced (a divergence, leaving the
    /// ground, a failed log write) stops the walker: every later tick returns
    /// [`SimError::Stopped`].
    pub fn tick(&mut self, command: BodyCommand) -> Result<&Output, SimError> {
        self.check_command(&command)?;
        let dt = self.control_dt_s();
        let (engine_command, heading_ref_rad) = self.heading_hold(command, dt as f64);
        let inputs = if self.config.contact_feedback {
            Inputs::with_loads(engine_command, self.sensed_contacts(), self.loads_n)
        } else {
            Inputs::open_loop(engine_command)
        };
        // An Err from gait-core leaves the engine (and so the walker) unchanged.
        let out = *self.engine.tick(dt, &inputs)?;
        self.heading_ref_rad = heading_ref_rad;
        if let Err(e) = self.advance(command, out) {
            self.stopped = Some((self.sim.time_s(), e.to_string()));
            return Err(e);
        }
        Ok(&self.last)
    }

    /// What [`Walker::tick`] checks before it changes anything: an error if the
    /// walker is stopped, or `command` is not finite or outside the engine's limits
    /// (so a batch of walkers can check every command before stepping any).
    pub fn check_command(&self, command: &BodyCommand) -> Result<(), SimError> {
        if let Some((time_s, cause)) = &self.stopped {
            return Err(SimError::Stopped {
                time_s: *time_s,
                cause: cause.clone(),
            });
        }
        for (field, v) in [
            ("vx_m_s", command.vx_m_s),
            ("vy_m_s", command.vy_m_s),
            ("yaw_rate_rad_s", command.yaw_rate_rad_s),
        ] {
            if !v.is_finite() {
                return Err(SimError::NonFiniteCommand {
                    field,
                    value: v as f64,
                });
            }
        }
        self.config.engine.limits.check(command)?;
        Ok(())
    }

    /// The rest of a tick once gait-core has advanced: servos, physics, metrics, log.
    fn advance(&mut self, command: BodyCommand, out: Output) -> Result<(), SimError> {
        self.sim.set_joint_targets(&out.joint_angles_rad)?;
        for _ in 0..self.config.physics_steps_per_control {
            self.sim.step()?;
        }
        self.last = out;
        self.loads_n = self.sim.take_mean_foot_forces_n();
        let feet = self.sim.foot_positions_world_m();
        let com = self.sim.center_of_mass_m();
        let stance_now = self.sensed_contacts();
        let margin = gait_core::stability_margin_m(&feet, &stance_now, [com[0], com[1]]);
        self.recorder.push(Sample {
            time_s: self.sim.time_s(),
            body: self.sim.body_state(),
            contacts: stance_now,
            command,
            stability_margin_m: margin,
            duty_factor_nominal: out.duty_factor,
        });
        if self.sim.touches_wall() {
            self.recorder.wall_contact_ticks += 1;
        }
        if let Some(log) = &mut self.log {
            log.maybe_log(&self.sim, &self.last)?;
        }
        Ok(())
    }

    /// Whether the walker is stopped (see [`Walker::tick`]), and why.
    pub fn stopped(&self) -> Option<&str> {
        self.stopped.as_ref().map(|(_, cause)| cause.as_str())
    }

    /// Finishes the log and stops the walker: later ticks are [`SimError::Stopped`].
    pub fn close(&mut self) -> Result<(), SimError> {
        if self.stopped.is_none() {
            self.stopped = Some((self.sim.time_s(), "closed".to_owned()));
        }
        self.finish_log()
    }

    /// The command sent to gait-core and the new reference heading: the user's
    /// command (already checked against the limits), with the heading-hold
    /// correction added to its yaw rate. The sum is kept within gait-core's yaw-rate
    /// limit: an internal controller saturating, not a user command being clamped.
    fn heading_hold(&self, command: BodyCommand, dt_s: f64) -> (BodyCommand, f64) {
        let gain = self.config.heading_hold_gain_per_s as f64;
        if gain == 0.0 {
            return (command, self.heading_ref_rad);
        }
        let yaw = self.sim.body_state().roll_pitch_yaw_rad[2] as f64;
        let reference = self.heading_ref_rad + command.yaw_rate_rad_s as f64 * dt_s;
        let max_err = self.config.heading_hold_max_error_rad as f64;
        let err = crate::metrics::wrap_rad(reference - yaw).clamp(-max_err, max_err);
        let limit = self.config.engine.limits.max_yaw_rate_rad_s as f64;
        let yaw_rate = (command.yaw_rate_rad_s as f64 + gain * err).clamp(-limit, limit);
        let engine_command = BodyCommand {
            yaw_rate_rad_s: yaw_rate as f32,
            ..command
        };
        (engine_command, yaw + err)
    }

    /// Logs the run to an MCAP file from now on (walls and route set on the log first).
    pub fn attach_log(&mut self, mut log: McapLog<File>) {
        let walls: Vec<_> = self.sim.walls().copied().collect();
        if !walls.is_empty() {
            log.set_walls(&walls);
        }
        self.log = Some(log);
    }

    /// Mutable access to the attached log.
    pub fn log_mut(&mut self) -> Option<&mut McapLog<File>> {
        self.log.as_mut()
    }

    /// Finishes the attached log (also after an error, so the file stays readable).
    pub fn finish_log(&mut self) -> Result<(), SimError> {
        match self.log.as_mut() {
            Some(log) => log.finish(),
            None => Ok(()),
        }
    }

    /// Runs control ticks with a constant command for `seconds` of simulated time
    /// (rounded to whole control ticks; finite and at least half a tick, else
    /// [`SimError::BadParameter`] naming `seconds`).
    pub fn run(&mut self, command: BodyCommand, seconds: f64) -> Result<(), SimError> {
        let n = self.ticks_in(seconds)?;
        for _ in 0..n {
            self.tick(command)?;
        }
        Ok(())
    }

    /// Whole control ticks in `seconds`: an error unless `seconds` is finite and
    /// at least half a control period.
    pub fn ticks_in(&self, seconds: f64) -> Result<u64, SimError> {
        let n = (seconds / self.control_dt_s() as f64).round();
        if !(seconds.is_finite() && n >= 1.0) {
            return Err(SimError::BadParameter {
                name: "seconds",
                value: seconds,
                why: "must be finite and at least half a control period",
            });
        }
        Ok(n as u64)
    }

    /// Metrics over everything recorded since the start.
    pub fn summary(&self) -> Summary {
        let mut s = self
            .recorder
            .summary(self.sim.steps(), self.config.sim.dt_s as f64);
        s.mechanical_energy_j = self.sim.mechanical_energy_j();
        let weight_n = f64::from(self.sim.total_mass_kg()) * 9.81;
        s.cost_of_transport =
            (s.path_length_m > 1e-3).then(|| s.mechanical_energy_j / (weight_n * s.path_length_m));
        s
    }

    /// Feet sensed down over the last control period (see
    /// [`WalkerConfig::contact_load_fraction`]): what gait-core is fed back.
    pub fn sensed_contacts(&self) -> [bool; 6] {
        self.loads_n.map(|f| f > self.contact_load_n)
    }

    /// Each foot's normal force averaged over the last control period (N, paper
    /// order): the load cells' reading that [`Walker::sensed_contacts`] thresholds and
    /// gait-core's load sharing is fed.
    pub fn foot_loads_n(&self) -> [f32; 6] {
        self.loads_n
    }
}
