//! The engine's configuration: the robot, the gait selection and every
//! parameter of the walk, checked as a whole by [`EngineConfig::validate`].

use crate::command::CommandLimits;
use crate::error::{Error, in_range};
use crate::gait::Gait;
use crate::geometry::RobotGeometry;
use crate::leg::{LEG_COUNT, Leg};
use crate::math;
use crate::touchdown::EARLY_TOUCHDOWN_LIFT;
use crate::trajectory;

/// How the engine chooses its gait.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum GaitMode {
    /// One gait, whatever the speed.
    Fixed(Gait),
    /// Duty factor and offsets follow the commanded speed
    /// ([`Gait::for_speed`]): wave when slow, tripod at full speed.
    SpeedDriven,
}

/// Everything the engine needs to know about the robot and the walk.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EngineConfig {
    /// Leg mounts, segments and joint limits.
    pub geometry: RobotGeometry,
    /// Initial gait selection.
    pub mode: GaitMode,
    /// Height of the body origin above the ground (m); the ground is the
    /// plane z = -stand_height_m of the body frame.
    pub stand_height_m: f32,
    /// Horizontal distance of a neutral foot from its coxa mount, along the
    /// mount yaw (m).
    pub foot_radius_m: f32,
    /// Peak foot lift during swing (m).
    pub lift_height_m: f32,
    /// How crisply a swing foot leaves and meets the ground, in [0, 1]: 0
    /// is the softest curve, 1 a parabola (see [`trajectory`]).
    pub lift_crispness: f32,
    /// Longest stance stroke (m); the stepping frequency rises to keep it.
    pub max_stride_m: f32,
    /// Slowest stepping frequency (Hz), also used when standing still.
    pub min_frequency_hz: f32,
    /// Largest change of the stepping frequency (Hz per second), so that
    /// touch-down targets never jump when the mode or speed changes.
    pub max_frequency_rate_hz_s: f32,
    /// Speed-driven mode: the swing duration (s) held constant as speed
    /// changes, as in insects (stance carries the speed change).
    pub swing_duration_s: f32,
    /// The shortest swing (s) asked of the servos, in any gait: it caps the
    /// stepping frequency of each gait and with it the gait's top speed
    /// ([`EngineConfig::top_speed_m_s`]). Longer than `swing_duration_s`,
    /// it lengthens the speed-driven mode's swings too.
    pub min_swing_s: f32,
    /// Load sharing (m/s per N; 0, the default, turns it off): with sensed
    /// foot loads ([`Inputs::loads_n`](crate::Inputs)), each stance foot
    /// moves down at this rate per newton it carries under the stance
    /// feet's mean load, and up per newton over it. On four or more feet a
    /// body on stiff legs rests on whichever reach down furthest, so a foot
    /// can stand on the ground unloaded (the one diagonal to a swinging
    /// corner leg, a foot just landed): sharing loads it, and the body
    /// keeps its height (the moves add up to nothing). On the simulated
    /// hexapod 0.001 loads the wave's hind legs (see
    /// `docs/performance/sim-rapier.md`).
    pub load_sharing_m_s_n: f32,
    /// The deepest a stance foot goes below the ground plane to share load
    /// (m); with sharing on, the workspace check covers it.
    pub load_sharing_max_m: f32,
    /// Command limits and acceleration limits.
    pub limits: CommandLimits,
    /// Oscillator coupling (cycles/s).
    pub coupling_hz: f32,
    /// Largest oscillator correction as a fraction of the frequency.
    pub max_phase_correction: f32,
    /// Duration of a gait transition (cycles).
    pub transition_cycles: f32,
    /// Longest lift-off delay by the neighbour gate (cycles).
    pub max_liftoff_delay_cycles: f32,
    /// While a leg is disabled, the other legs on its side turn their
    /// neutral points this far about the coxa towards the gap (rad, in
    /// [0, 0.6]), so that the body's centre stays inside the support polygon
    /// of the five (see `GaitEngine::disable_leg`).
    pub five_leg_turn_rad: f32,
}

impl Default for EngineConfig {
    fn default() -> Self {
        Self {
            geometry: RobotGeometry::phantomx(),
            mode: GaitMode::Fixed(Gait::tripod()),
            stand_height_m: 0.09,
            foot_radius_m: 0.16,
            lift_height_m: 0.038,
            lift_crispness: 0.3,
            max_stride_m: 0.06,
            min_frequency_hz: 0.8,
            max_frequency_rate_hz_s: 3.0,
            swing_duration_s: 0.2,
            min_swing_s: 0.15,
            load_sharing_m_s_n: 0.0,
            load_sharing_max_m: 0.01,
            limits: CommandLimits::default(),
            coupling_hz: 1.0,
            max_phase_correction: 0.5,
            transition_cycles: 1.0,
            max_liftoff_delay_cycles: 0.2,
            five_leg_turn_rad: 20.0 * core::f32::consts::PI / 180.0,
        }
    }
}

impl EngineConfig {
    /// The default configuration with another gait.
    pub fn with_gait(gait: Gait) -> Self {
        Self {
            mode: GaitMode::Fixed(gait),
            ..Self::default()
        }
    }

    /// The fastest a foot's ground may move under its neutral point while
    /// `gait` walks (m/s; for a straight walk, the body's top speed): a
    /// stance stroke of `max_stride_m` at the highest stepping frequency,
    /// whose swing lasts `min_swing_s`. That is
    /// `max_stride_m * (1 - duty) / (duty * min_swing_s)`; with the
    /// defaults the tripod's is 0.4 m/s, the tetrapod's 0.2, the five-leg
    /// gait's 0.1 and the wave's 0.08 (a slow gait, as insects use it).
    /// The engine slows a faster command to it, in its direction (reported
    /// in [`Output::velocity`](crate::Output)).
    pub fn top_speed_m_s(&self, gait: &Gait) -> f32 {
        let duty = gait.duty_factor();
        self.max_stride_m * (1.0 - duty) / (duty * self.min_swing_s)
    }

    /// Checks every parameter and that every foot can reach its whole
    /// workspace: a disc of radius `max_stride_m` around its neutral point on
    /// the ground (stance feet never leave it) and every swing from its edge
    /// to a touch-down point.
    pub fn validate(&self) -> Result<(), Error> {
        self.geometry.validate()?;
        self.limits.validate()?;
        in_range("stand height (m)", self.stand_height_m, 1e-3, 10.0)?;
        in_range("foot radius (m)", self.foot_radius_m, 1e-3, 10.0)?;
        in_range("lift height (m)", self.lift_height_m, 0.0, 10.0)?;
        in_range("lift crispness", self.lift_crispness, 0.0, 1.0)?;
        in_range("max stride (m)", self.max_stride_m, 1e-3, 10.0)?;
        in_range("min frequency (Hz)", self.min_frequency_hz, 0.01, 20.0)?;
        in_range(
            "frequency rate (Hz/s)",
            self.max_frequency_rate_hz_s,
            0.01,
            1e4,
        )?;
        in_range("swing duration (s)", self.swing_duration_s, 0.01, 10.0)?;
        in_range("min swing (s)", self.min_swing_s, 0.01, 10.0)?;
        in_range("load sharing (m/s/N)", self.load_sharing_m_s_n, 0.0, 1.0)?;
        in_range("load sharing depth (m)", self.load_sharing_max_m, 0.0, 1.0)?;
        in_range("coupling (cycles/s)", self.coupling_hz, 0.0, 100.0)?;
        in_range("max phase correction", self.max_phase_correction, 0.0, 0.9)?;
        in_range("transition (cycles)", self.transition_cycles, 0.05, 100.0)?;
        in_range(
            "max lift-off delay (cycles)",
            self.max_liftoff_delay_cycles,
            0.0,
            1.0,
        )?;
        in_range("five-leg turn (rad)", self.five_leg_turn_rad, 0.0, 0.6)?;
        self.check_workspace(&neutral_feet(self), None)
    }

    /// The heights of a stance foot above the ground plane that bound its
    /// workspace (m): on it, raised as far as an early touch-down leaves
    /// it, and lowered by the deepest load sharing (when it is on).
    pub(crate) fn stance_heights_m(&self) -> [f32; 3] {
        let sharing = self.load_sharing_m_s_n > 0.0;
        [
            0.0,
            EARLY_TOUCHDOWN_LIFT * self.lift_height_m,
            if sharing {
                -self.load_sharing_max_m
            } else {
                0.0
            },
        ]
    }

    /// The workspace check of [`EngineConfig::validate`] for the neutral
    /// points `neutral`, every leg but `skip`.
    pub(crate) fn check_workspace(
        &self,
        neutral: &[[f32; 3]; LEG_COUNT],
        skip: Option<Leg>,
    ) -> Result<(), Error> {
        for leg in Leg::ALL.into_iter().filter(|l| Some(*l) != skip) {
            let n = neutral[leg.index()];
            self.geometry.inverse(leg, n)?;
            for raised_m in self.stance_heights_m() {
                for k in 0..16 {
                    let (s, c) = math::sin_cos(k as f32 * math::TAU / 16.0);
                    let r_m = self.max_stride_m;
                    let edge = [n[0] + r_m * c, n[1] + r_m * s, n[2] + raised_m];
                    self.geometry.inverse(leg, edge)?;
                    // Swing from the edge of the workspace to the farthest
                    // touch-down point on the other side.
                    let opposite = [n[0] - 0.5 * r_m * c, n[1] - 0.5 * r_m * s, n[2]];
                    for i in 1..20 {
                        let u = i as f32 / 20.0;
                        let p = trajectory::swing_point(
                            edge,
                            opposite,
                            self.lift_height_m,
                            self.lift_crispness,
                            u,
                        );
                        self.geometry.inverse(leg, p)?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// Neutral foot points in the body frame (m): `foot_radius_m` out from
/// each coxa mount along its yaw, on the ground.
pub(crate) fn neutral_feet(config: &EngineConfig) -> [[f32; 3]; LEG_COUNT] {
    Leg::ALL.map(|leg| {
        let g = config.geometry.leg(leg);
        g.body_from_leg([
            config.foot_radius_m,
            0.0,
            -config.stand_height_m - g.mount_body_m[2],
        ])
    })
}
