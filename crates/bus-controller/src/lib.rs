//! The firmware's control step, shared with the host.
//!
//! Each control tick the firmware hands [`Controller::step`] what the bus
//! gave it (the six foot forces from the foot-sensor board and the body
//! command from the commander, each `None` when that read failed) and sends
//! the 18 goal positions it returns. The SITL runs the same function on the
//! host with the inputs it served, so any difference between its goal
//! positions and the ones on the bus is a difference of arithmetic or
//! transport, not of logic.
//!
//! Fault handling (what a failed read does):
//! - foot forces missing: that tick runs open loop (no contact feedback);
//!   gait-core's timing alone keeps the gait.
//! - command missing: the last good command is kept for
//!   [`ControllerConfig::command_timeout_ticks`], then the robot is
//!   commanded to stand (zero velocity, gait-core decelerates).
//! - gait-core error (cannot happen with clamped commands, but typed): the
//!   last goal positions are held.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use gait_core::{
    BodyCommand, EngineConfig, Gait, GaitEngine, GaitKind, GaitMode, Inputs, RobotGeometry,
};
use servo_bus::layout::SERVO_COUNT;
use servo_bus::units::rad_to_ticks;

/// Control rate, Hz (the sim-rapier Walker's: 2 physics steps of 1/240 s).
pub const CONTROL_HZ: u32 = 120;

/// The body command block the commander holds (8 bytes at
/// [`servo_bus::layout::commander::COMMAND`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CommandBlock {
    /// Forward velocity, mm/s.
    pub vx_mm_s: i16,
    /// Leftward velocity, mm/s.
    pub vy_mm_s: i16,
    /// Yaw rate, mrad/s (counter-clockwise positive).
    pub yaw_mrad_s: i16,
    /// Gait: 0 tripod, 1 tetrapod, 2 wave (others ignored).
    pub gait: u8,
    /// Flags ([`servo_bus::layout::commander::FLAG_HALT`]).
    pub flags: u8,
}

impl CommandBlock {
    /// Parses the 8 bytes.
    pub fn from_bytes(b: &[u8]) -> Option<Self> {
        if b.len() != 8 {
            return None;
        }
        let i16_at = |i: usize| i16::from_le_bytes([b[i], b[i + 1]]);
        Some(Self {
            vx_mm_s: i16_at(0),
            vy_mm_s: i16_at(2),
            yaw_mrad_s: i16_at(4),
            gait: b[6],
            flags: b[7],
        })
    }

    /// The 8 bytes.
    pub fn to_bytes(&self) -> [u8; 8] {
        let mut b = [0u8; 8];
        b[0..2].copy_from_slice(&self.vx_mm_s.to_le_bytes());
        b[2..4].copy_from_slice(&self.vy_mm_s.to_le_bytes());
        b[4..6].copy_from_slice(&self.yaw_mrad_s.to_le_bytes());
        b[6] = self.gait;
        b[7] = self.flags;
        b
    }

    /// The command in SI units.
    pub fn body_command(&self) -> BodyCommand {
        BodyCommand {
            vx_m_s: f32::from(self.vx_mm_s) * 1e-3,
            vy_m_s: f32::from(self.vy_mm_s) * 1e-3,
            yaw_rate_rad_s: f32::from(self.yaw_mrad_s) * 1e-3,
        }
    }
}

/// The gait of a command's gait code: the index in [`GaitKind::ALL`]
/// (0 tripod, 1 tetrapod, 2 wave).
pub fn gait_of(code: u8) -> Option<Gait> {
    GaitKind::ALL.get(usize::from(code)).map(|k| k.gait())
}

/// Controller parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    /// The gait engine (geometry from the URDF).
    pub engine: EngineConfig,
    /// Control period, s.
    pub dt_s: f32,
    /// A foot is in contact when its force exceeds this, mN (the Walker's
    /// 1 N).
    pub contact_threshold_mn: u16,
    /// Ticks a stale command is kept before the robot is told to stand.
    pub command_timeout_ticks: u32,
}

impl ControllerConfig {
    /// The sim-rapier Walker's engine settings on `geometry` with a tripod.
    pub fn new(geometry: RobotGeometry) -> Self {
        let mut engine = EngineConfig {
            geometry,
            mode: GaitMode::Fixed(Gait::tripod()),
            ..EngineConfig::default()
        };
        // As the Walker: the servos allow a faster walk than the default.
        engine.limits.max_speed_m_s = 0.25;
        Self {
            engine,
            dt_s: 1.0 / CONTROL_HZ as f32,
            contact_threshold_mn: 1000,
            command_timeout_ticks: CONTROL_HZ / 2,
        }
    }
}

/// Inputs of one step as the bus delivered them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BusInputs {
    /// Foot forces (mN), `None` if the foot-board read failed.
    pub feet_mn: Option<[u16; 6]>,
    /// Body command, `None` if the commander read failed.
    pub command: Option<CommandBlock>,
}

/// The control step's state.
#[derive(Debug, Clone)]
pub struct Controller {
    config: ControllerConfig,
    engine: GaitEngine,
    goal: [u32; SERVO_COUNT],
    command: CommandBlock,
    command_age: u32,
    gait: u8,
    /// Steps on which gait-core failed (goals held).
    pub engine_errors: u32,
}

impl Controller {
    /// A controller standing in gait-core's initial pose.
    pub fn new(config: ControllerConfig) -> Result<Self, gait_core::Error> {
        let engine = GaitEngine::new(config.engine)?;
        let mut c = Self {
            config,
            engine,
            goal: [servo_bus::units::CENTRE; SERVO_COUNT],
            command: CommandBlock::default(),
            command_age: 0,
            gait: 0,
            engine_errors: 0,
        };
        c.goal = quantise(&c.engine.output().joint_angles_rad);
        Ok(c)
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The gait engine.
    pub fn engine(&self) -> &GaitEngine {
        &self.engine
    }

    /// The goal positions now (servo order: ID 1..=18).
    pub fn goal(&self) -> &[u32; SERVO_COUNT] {
        &self.goal
    }

    /// The command in effect.
    pub fn command(&self) -> &CommandBlock {
        &self.command
    }

    /// One control tick.
    pub fn step(&mut self, inputs: &BusInputs) -> &[u32; SERVO_COUNT] {
        match inputs.command {
            Some(c) => {
                self.command = c;
                self.command_age = 0;
            }
            None => {
                self.command_age = self.command_age.saturating_add(1);
                if self.command_age > self.config.command_timeout_ticks {
                    self.command = CommandBlock {
                        gait: self.command.gait,
                        ..CommandBlock::default()
                    };
                }
            }
        }
        if self.command.gait != self.gait
            && let Some(g) = gait_of(self.command.gait)
        {
            self.engine.set_gait(g);
            self.gait = self.command.gait;
        }
        let body = clamp(self.command.body_command(), &self.config.engine);
        let thr = self.config.contact_threshold_mn;
        let engine_inputs = match inputs.feet_mn {
            // The foot board's loads too (N), for gait-core's load sharing
            // when the engine configuration turns it on.
            Some(f) => Inputs::with_loads(
                body,
                f.map(|mn| mn > thr),
                f.map(|mn| f32::from(mn) / 1000.0),
            ),
            None => Inputs::open_loop(body),
        };
        match self.engine.tick(self.config.dt_s, &engine_inputs) {
            Ok(out) => self.goal = quantise(&out.joint_angles_rad),
            Err(_) => self.engine_errors = self.engine_errors.saturating_add(1),
        }
        &self.goal
    }
}

/// The command within gait-core's limits (direction kept), so a wild
/// command slows the robot instead of freezing it.
fn clamp(c: BodyCommand, cfg: &EngineConfig) -> BodyCommand {
    let lim = &cfg.limits;
    // 0.1 % inside the limits, so rounding cannot push a clamped command out.
    let max_v = lim.max_speed_m_s * 0.999;
    let max_w = lim.max_yaw_rate_rad_s * 0.999;
    let v = gait_core::math::hypot(c.vx_m_s, c.vy_m_s);
    let k = if v > max_v { max_v / v } else { 1.0 };
    BodyCommand {
        vx_m_s: c.vx_m_s * k,
        vy_m_s: c.vy_m_s * k,
        yaw_rate_rad_s: c.yaw_rate_rad_s.clamp(-max_w, max_w),
    }
}

/// Joint angles to goal positions, servo order.
pub fn quantise(angles_rad: &[[f32; 3]; 6]) -> [u32; SERVO_COUNT] {
    let mut g = [0u32; SERVO_COUNT];
    for (leg, a) in angles_rad.iter().enumerate() {
        for (joint, q) in a.iter().enumerate() {
            g[3 * leg + joint] = rad_to_ticks(*q);
        }
    }
    g
}

/// CRC-16 over the geometry's f32 bits (mounts, yaws, segments, limits), so
/// the host can check that the firmware was built with the same robot.
pub fn geometry_crc(g: &RobotGeometry) -> u16 {
    let mut crc = 0u16;
    for l in &g.legs {
        let [m0, m1, m2] = l.mount_body_m;
        let [c, f, t] = l.limits;
        let values = [
            m0,
            m1,
            m2,
            l.mount_yaw_rad,
            l.coxa_m,
            l.femur_m,
            l.tibia_m,
            c.min_rad,
            c.max_rad,
            f.min_rad,
            f.max_rad,
            t.min_rad,
            t.max_rad,
        ];
        for v in values {
            crc = servo_bus::crc::update(crc, &v.to_bits().to_le_bytes());
        }
    }
    crc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_block_round_trips() {
        let c = CommandBlock {
            vx_mm_s: 150,
            vy_mm_s: -20,
            yaw_mrad_s: -300,
            gait: 1,
            flags: 1,
        };
        assert_eq!(CommandBlock::from_bytes(&c.to_bytes()), Some(c));
        assert_eq!(CommandBlock::from_bytes(&[0; 7]), None);
    }

    #[test]
    fn foot_board_loads_reach_gait_cores_load_sharing() {
        // With sharing on, one step with a stance foot at 0 mN and the
        // others at 5 N lowers that foot against the same step with even
        // loads: the loads reach gait-core, in newtons.
        let mut config = ControllerConfig::new(RobotGeometry::phantomx());
        config.engine.load_sharing_m_s_n = 0.002;
        let mut even = Controller::new(config).unwrap();
        let walk = CommandBlock {
            vx_mm_s: 50,
            ..CommandBlock::default()
        };
        let step = |c: &mut Controller, feet_mn| {
            c.step(&BusInputs {
                feet_mn: Some(feet_mn),
                command: Some(walk),
            });
        };
        for _ in 0..200 {
            step(&mut even, [5000; 6]);
        }
        let i = (0..6).find(|&i| even.engine().output().stance[i]).unwrap();
        let mut uneven = even.clone();
        let mut feet_mn = [5000; 6];
        feet_mn[i] = 0;
        step(&mut even, [5000; 6]);
        step(&mut uneven, feet_mn);
        let z = |c: &Controller| c.engine().output().foot_body_m[i][2];
        let dt_s = even.config().dt_s;
        assert!(uneven.engine().output().stance[i]);
        // 0.002 m/s/N x the stance feet's mean load x dt lower: on the
        // tripod's three stance feet, two at 5 N and this one at 0, 10/3 N.
        let want_m = 0.002 * (10.0 / 3.0) * dt_s;
        let got_m = z(&even) - z(&uneven);
        assert!(
            (got_m - want_m).abs() < 1e-6,
            "{got_m} m lower, want {want_m}"
        );
    }

    #[test]
    fn stale_command_times_out_and_faults_do_not_stop_the_step() {
        let mut c = Controller::new(ControllerConfig::new(RobotGeometry::phantomx())).unwrap();
        let walk = CommandBlock {
            vx_mm_s: 100,
            ..CommandBlock::default()
        };
        c.step(&BusInputs {
            feet_mn: Some([5000; 6]),
            command: Some(walk),
        });
        for _ in 0..c.config().command_timeout_ticks {
            c.step(&BusInputs::default());
            assert_eq!(c.command().vx_mm_s, 100);
        }
        c.step(&BusInputs::default());
        assert_eq!(c.command().vx_mm_s, 0);
        // A wild command is clamped, not an engine error.
        c.step(&BusInputs {
            feet_mn: None,
            command: Some(CommandBlock {
                vx_mm_s: i16::MAX,
                yaw_mrad_s: i16::MIN,
                ..walk
            }),
        });
        assert_eq!(c.engine_errors, 0);
    }
}
