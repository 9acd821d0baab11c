//! Physics and servo parameters, with their validation.

use crate::SimError;

/// Servo model parameters (a PD position loop with a torque cap and a slew rate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoParams {
    /// Position gain, N·m/rad.
    pub stiffness_nm_per_rad: f32,
    /// Velocity gain, N·m·s/rad, as given to rapier's implicit motor, whose effective
    /// damping is this plus substep × stiffness ([`SimConfig::with_dt`] keeps that sum
    /// when it changes the step).
    pub damping_nms_per_rad: f32,
    /// Scale on the URDF effort (1.0 = the URDF's torque cap).
    pub effort_scale: f32,
    /// Whether the setpoint slews at most at the URDF velocity limit (like a servo's speed setting).
    pub velocity_limited: bool,
    /// Joint armature, kg·m²: the gearbox's reflected rotor inertia (rotor inertia times
    /// the gear ratio squared), added to the diagonal of the multibody mass matrix for
    /// each of the 18 servo joints (rapier's `Multibody::armature_mut`; MuJoCo's joint
    /// `armature`), not for the free base. Finite and >= 0. The default is
    /// [`SERVO_ARMATURE_KG_M2`]. Only multibody joints have one: see [`Topology`].
    pub armature_kg_m2: f32,
}

/// The default [`ServoParams::armature_kg_m2`], kg·m²: the reflected inertia of a servo
/// of the class `assets/hexapod.urdf` models (ROBOTIS Dynamixel XL430-W250: stall torque
/// 1.5 N·m at 12 V, the URDF's effort), rotor inertia times gear ratio squared:
///
/// - gear ratio 258.5 : 1 (ROBOTIS e-Manual, XL430-W250 specifications);
/// - rotor inertia about 1.09e-7 kg·m², an estimate: ROBOTIS publishes none for the
///   XL430's cored motor. The nearest identified servo is the Feetech STS3215 (cored
///   motor, same case size, 12 V, 345 : 1, stall 2.94 N·m), which MuJoCo Menagerie models
///   with `armature="0.028"` (`robotstudio_so101/so101.xml`, class `sts3215`): 2.35e-7
///   kg·m² at its motor shaft. The XL430's motor delivers 1.5 / 258.5 = 5.80 mN·m at
///   stall against the STS3215's 2.94 / 345 = 8.52 mN·m, and the rotor inertia of motors
///   of one design and length grows with the square of their torque (torque ∝ D², inertia
///   ∝ D⁴ in the rotor diameter D): 2.35e-7 × (5.80 / 8.52)² = 1.09e-7 kg·m².
///
/// 1.09e-7 × 258.5² = 0.0073 kg·m² (the gear ratios cancel: 0.028 × (1.5 / 2.94)²).
/// Bounds: with the STS3215's rotor unscaled it would be 0.0157; Menagerie's Robotis OP3
/// (`robotis_op3/op3.xml`, XM430-W350, coreless motor, 353.5 : 1) uses 0.045. The leg
/// links' own inertia about their joints is 0.0003 (tibia) to about 0.002 kg·m² (coxa,
/// leg stretched): the armature dominates, as on the real robot.
/// `docs/performance/sim-rapier.md` has the walk with and without it.
pub const SERVO_ARMATURE_KG_M2: f32 = 0.0073;

/// The default [`ServoParams::damping_nms_per_rad`], N·m·s/rad: a critically damped
/// position loop on the armature. Its effective damping (rapier's implicit motor adds
/// substep × stiffness, 150 / 480 = 0.3125 at [`REFERENCE_SUBSTEP_S`]) is
/// 2 √(stiffness × armature) = 2 √(150 × 0.0073) = 2.093, damping ratio 1, as MuJoCo
/// Menagerie's Dynamixel test bench sets its servos (`dynamixel_2r/dynamixel_2r.xml`:
/// `<position kp="50" dampratio="1"/>`): 2.093 - 0.3125 = 1.78. The links' own inertia
/// puts the 18 joints at 0.87-0.98 of critical. Before the armature it was 2.25
/// (effective 2.5625): with the armature that is 1.22 times critical, sluggish enough
/// that the tripod on five legs (RF disabled) walked at 0.28 body lengths/s, below the
/// 0.3 of its check.
pub const SERVO_DAMPING_NMS_PER_RAD: f32 = 1.78;

impl Default for ServoParams {
    fn default() -> Self {
        // Stiff like a digital servo's position loop: a loaded stance leg sags well
        // under a millimetre, so touch-down and lift-off happen where the gait puts them
        // (softer servos measurably lengthen the stance phase).
        Self {
            stiffness_nm_per_rad: 150.0,
            damping_nms_per_rad: SERVO_DAMPING_NMS_PER_RAD,
            effort_scale: 1.0,
            velocity_limited: true,
            armature_kg_m2: SERVO_ARMATURE_KG_M2,
        }
    }
}

/// Simulation parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Physics time step, seconds.
    pub dt_s: f32,
    /// Solver iterations per step (rapier's substeps: each one rebuilds the multibody
    /// mass matrix, the dominant cost).
    pub solver_iterations: usize,
    /// Velocity-solver (PGS) passes per solver iteration (rapier's
    /// `num_internal_pgs_iterations`). They reuse the iteration's mass matrix, so they cost
    /// little; with a single iteration per step the 18 servo rows and the foot contacts need
    /// several passes to converge (one leaves the body bouncing on its legs).
    pub velocity_iterations: usize,
    /// Typical size of the robot's parts, metres (rapier's `length_unit`): contacts are
    /// predicted within 2 % of it. rapier's default, 1 m, suits metre-sized bodies and here
    /// makes every link within 2 cm of the ground a speculative contact.
    pub length_unit_m: f32,
    /// Servo parameters, the same for all 18 joints.
    pub servo: ServoParams,
    /// Coulomb friction coefficient of the ground (and walls).
    pub ground_friction: f32,
    /// Friction coefficient of the robot's colliders.
    pub robot_friction: f32,
    /// A foot counts as in contact when its normal force exceeds this, newtons.
    pub contact_force_threshold_n: f32,
    /// The body is declared exploded above this speed, m/s.
    pub max_body_speed_m_s: f32,
    /// Half the side of the square ground, metres (centred on the start, in
    /// (0, [`MAX_GROUND_HALF_EXTENT_M`]]). A base beyond its edge stops the run
    /// with [`SimError::LeftGround`]. The default, 50 m, is 200 s of walking
    /// straight at 0.25 m/s; `examples/walk.rs` sizes it from `--seconds`.
    pub ground_half_extent_m: f32,
    /// How the robot's joints are built in rapier (the default: one multibody).
    /// `docs/performance/topologies.md` compares the three.
    pub topology: Topology,
}

/// How the URDF robot's joints are built in rapier. The same [`crate::Sim`] and
/// [`crate::Walker`] run all three: the same URDF, servo gains, contact sensing and gait.
///
/// Armature: rapier adds joint armature only to multibody degrees of freedom
/// (`Multibody::armature_mut`); an impulse joint has none. [`Topology::LegMultibodies`]
/// applies [`ServoParams::armature_kg_m2`] to the femur and tibia joints and none to the
/// six coxa joints; [`Topology::ImpulseJoints`] can apply none, so it refuses an armature
/// above zero ([`SimError::BadParameter`] naming `servo.armature_kg_m2`) rather than
/// dropping it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Topology {
    /// The whole robot one multibody in reduced coordinates: the free base and the 18 leg
    /// joints, 24 degrees of freedom, one dense 24 x 24 mass matrix.
    #[default]
    SingleMultibody,
    /// One multibody per leg (coxa, femur and tibia links; the femur and tibia joints in
    /// reduced coordinates, the coxa link its free root: 8 degrees of freedom each), held
    /// to the base (a plain rigid body) by the coxa joint as an impulse joint. No armature
    /// on the coxa joints.
    LegMultibodies,
    /// Every joint an impulse joint between plain rigid bodies (full coordinates, the
    /// joint held by constraint rows, its gap corrected per substep). No armature: needs
    /// `servo.armature_kg_m2 == 0`. The default's 2 solver iterations cannot hold the
    /// light links to the base (the standing robot folds up): it needs about 16
    /// (`docs/performance/topologies.md`).
    ImpulseJoints,
}

impl Topology {
    /// All three, the default first.
    pub const ALL: [Topology; 3] = [
        Topology::SingleMultibody,
        Topology::LegMultibodies,
        Topology::ImpulseJoints,
    ];

    /// A short name: `single`, `legs` or `impulse`.
    pub fn name(self) -> &'static str {
        match self {
            Topology::SingleMultibody => "single",
            Topology::LegMultibodies => "legs",
            Topology::ImpulseJoints => "impulse",
        }
    }

    /// The topology of a [`Topology::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// Largest [`SimConfig::ground_half_extent_m`], metres: 10 km, where an f32
/// position still resolves a millimetre.
pub const MAX_GROUND_HALF_EXTENT_M: f32 = 10_000.0;

/// Largest [`SimConfig::solver_iterations`] and [`SimConfig::velocity_iterations`]
/// (the defaults use 2 and 1, the fast preset 1 and 8; each solver iteration
/// rebuilds the 24-DoF mass matrix).
pub const MAX_SOLVER_ITERATIONS: usize = 64;

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt_s: 1.0 / 240.0,
            solver_iterations: 2,
            velocity_iterations: 1,
            length_unit_m: 0.1,
            servo: ServoParams::default(),
            ground_friction: 1.0,
            robot_friction: 1.0,
            contact_force_threshold_n: 1.0,
            max_body_speed_m_s: 20.0,
            ground_half_extent_m: 50.0,
            topology: Topology::SingleMultibody,
        }
    }
}

/// The physics substep of [`SimConfig::default`] (dt 1/240 s, 2 solver iterations), s:
/// the servo damping is tuned at it, and [`SimConfig::with_dt`] keeps the effective damping
/// of every other substep at its value.
pub const REFERENCE_SUBSTEP_S: f32 = 1.0 / 480.0;

/// Velocity passes [`SimConfig::with_dt`] sets for a substep coarser than
/// [`REFERENCE_SUBSTEP_S`] (the fast preset's): one pass over the 18 servo rows and the
/// foot contacts per solver iteration does not converge for the 24-DoF multibody.
pub const COARSE_VELOCITY_ITERATIONS: usize = 8;

impl SimConfig {
    /// The throughput preset: dt 1/60 s with one solver iteration (one multibody mass
    /// matrix per 1/60 s instead of eight) and 8 velocity passes on it, servo damping
    /// compensated for the longer step, everything else as the default. See
    /// [`crate::WalkerConfig::fast`] for what it costs in accuracy.
    ///
    /// Its servos are more damped than the default's: at a 1/60 s substep rapier's implicit
    /// motor alone damps by substep × stiffness = 2.5 N·m·s/rad, more than the default's
    /// effective 2.093 ([`SERVO_DAMPING_NMS_PER_RAD`]), so [`SimConfig::with_dt`] refuses
    /// `(1/60, 1)`. The preset keeps the effective damping of the default before the
    /// armature, 2.5625 (damping 2.25 + 150 × (1/480 - 1/60) = 0.0625), 1.22 times critical.
    pub fn fast() -> Self {
        let dt_s = 1.0 / 60.0;
        let default = Self::default();
        Self {
            dt_s,
            solver_iterations: 1,
            velocity_iterations: COARSE_VELOCITY_ITERATIONS,
            servo: ServoParams {
                damping_nms_per_rad: 2.25
                    + default.servo.stiffness_nm_per_rad * (REFERENCE_SUBSTEP_S - dt_s),
                ..default.servo
            },
            ..default
        }
    }

    /// The fast preset with its 1/60 s step split into two substeps (rapier's solver
    /// iterations; two multibody mass matrices per step instead of one), the same 8
    /// velocity passes and the same effective servo damping, 2.5625 N·m·s/rad (damping
    /// 0.0625 + 150 × (1/60 - 1/120) = 1.3125): [`SimConfig::fast`] retimed to
    /// `(1/60, 2)` by [`SimConfig::with_dt`]. See [`crate::WalkerConfig::balanced`] for
    /// what the second substep buys.
    pub fn balanced() -> Self {
        let fast = Self::fast();
        Self {
            solver_iterations: 2,
            servo: ServoParams {
                damping_nms_per_rad: fast.compensated_damping(fast.dt_s / 2.0),
                ..fast.servo
            },
            ..fast
        }
    }

    /// The physics substep, s: `dt_s / solver_iterations` (rapier's implicit motors and
    /// contacts are integrated per substep).
    pub fn substep_s(&self) -> f32 {
        self.dt_s / self.solver_iterations as f32
    }

    /// [`SimConfig::with_dt`] with either value optional (the other kept); this
    /// configuration unchanged when neither is given. What `walk --dt
    /// --solver-iterations` and pyhexapod's `Walker(dt_s=, solver_iterations=)` do.
    pub fn retimed(
        self,
        dt_s: Option<f32>,
        solver_iterations: Option<usize>,
    ) -> Result<Self, SimError> {
        if dt_s.is_none() && solver_iterations.is_none() {
            return Ok(self);
        }
        self.with_dt(
            dt_s.unwrap_or(self.dt_s),
            solver_iterations.unwrap_or(self.solver_iterations),
        )
    }

    /// This configuration at another time step and solver iteration count, with the same
    /// effective servo damping: rapier's implicit position motor damps the joint velocity by
    /// `damping + substep * stiffness`, so the servo damping is set to keep that sum at this
    /// configuration's (for the default, its value at [`REFERENCE_SUBSTEP_S`]; a longer
    /// substep would otherwise leave the servos more damped, lagging the gait). A substep
    /// coarser than [`REFERENCE_SUBSTEP_S`] also gets [`COARSE_VELOCITY_ITERATIONS`]
    /// velocity passes. Everything else is kept.
    ///
    /// [`SimError::BadParameter`] if this configuration is invalid, if `dt_s` or
    /// `solver_iterations` is out of range (as [`Sim::new`](crate::Sim::new) checks them),
    /// or if the substep is so coarse that the
    /// compensated damping would be negative: longer than
    /// `(damping + substep * stiffness) / stiffness`, 1/71.7 s for the default (use
    /// [`SimConfig::fast`] at 1/60 s).
    pub fn with_dt(self, dt_s: f32, solver_iterations: usize) -> Result<Self, SimError> {
        // Its own substep and damping enter the compensation.
        self.validate()?;
        let retimed = Self {
            dt_s,
            solver_iterations,
            ..self
        };
        retimed.validate()?;
        let substep = retimed.substep_s();
        let damping = self.compensated_damping(substep);
        if damping < 0.0 {
            return Err(SimError::BadParameter {
                name: "dt_s",
                value: dt_s as f64,
                why: "the substep dt_s / solver_iterations is too coarse: the servo damping \
                      that keeps damping + substep * stiffness would be negative (use more \
                      solver iterations or a shorter dt)",
            });
        }
        let velocity_iterations = if substep > REFERENCE_SUBSTEP_S {
            COARSE_VELOCITY_ITERATIONS
        } else {
            self.velocity_iterations
        };
        Ok(Self {
            velocity_iterations,
            servo: ServoParams {
                damping_nms_per_rad: damping,
                ..self.servo
            },
            ..retimed
        })
    }

    /// The servo damping that gives a motor at `substep_s` this configuration's effective
    /// damping `damping + substep * stiffness` (may be negative).
    fn compensated_damping(&self, substep_s: f32) -> f32 {
        self.servo.damping_nms_per_rad
            + self.servo.stiffness_nm_per_rad * (self.substep_s() - substep_s)
    }

    pub(crate) fn validate(&self) -> Result<(), SimError> {
        let checks: [(&'static str, f32, bool, &'static str); 11] = [
            (
                "dt_s",
                self.dt_s,
                self.dt_s > 0.0 && self.dt_s <= 0.05,
                "must be in (0, 0.05] s",
            ),
            (
                "length_unit_m",
                self.length_unit_m,
                self.length_unit_m > 0.0,
                "must be > 0",
            ),
            (
                "servo.stiffness_nm_per_rad",
                self.servo.stiffness_nm_per_rad,
                self.servo.stiffness_nm_per_rad > 0.0,
                "must be > 0",
            ),
            (
                "servo.damping_nms_per_rad",
                self.servo.damping_nms_per_rad,
                self.servo.damping_nms_per_rad >= 0.0,
                "must be >= 0",
            ),
            (
                "servo.armature_kg_m2",
                self.servo.armature_kg_m2,
                self.servo.armature_kg_m2 >= 0.0,
                "must be >= 0",
            ),
            (
                "servo.effort_scale",
                self.servo.effort_scale,
                self.servo.effort_scale > 0.0,
                "must be > 0",
            ),
            (
                "ground_friction",
                self.ground_friction,
                self.ground_friction >= 0.0,
                "must be >= 0",
            ),
            (
                "robot_friction",
                self.robot_friction,
                self.robot_friction >= 0.0,
                "must be >= 0",
            ),
            (
                "contact_force_threshold_n",
                self.contact_force_threshold_n,
                self.contact_force_threshold_n >= 0.0,
                "must be >= 0",
            ),
            (
                "max_body_speed_m_s",
                self.max_body_speed_m_s,
                self.max_body_speed_m_s > 0.0,
                "must be > 0",
            ),
            (
                "ground_half_extent_m",
                self.ground_half_extent_m,
                self.ground_half_extent_m > 0.0
                    && self.ground_half_extent_m <= MAX_GROUND_HALF_EXTENT_M,
                "must be in (0, 10000] m",
            ),
        ];
        for (name, value, ok, why) in checks {
            if !value.is_finite() || !ok {
                return Err(SimError::BadParameter {
                    name,
                    value: value as f64,
                    why,
                });
            }
        }
        for (name, n) in [
            ("solver_iterations", self.solver_iterations),
            ("velocity_iterations", self.velocity_iterations),
        ] {
            if n == 0 || n > MAX_SOLVER_ITERATIONS {
                return Err(SimError::BadParameter {
                    name,
                    value: n as f64,
                    why: "must be in 1..=64",
                });
            }
        }
        if self.topology == Topology::ImpulseJoints && self.servo.armature_kg_m2 != 0.0 {
            return Err(SimError::BadParameter {
                name: "servo.armature_kg_m2",
                value: self.servo.armature_kg_m2 as f64,
                why: "rapier's impulse joints have no armature: set it to 0 with \
                      Topology::ImpulseJoints",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_armature_is_the_xl430_class_estimate() {
        // Rotor inertia times gear ratio squared for the XL430-W250 (258.5 : 1, stall
        // 1.5 N·m at 12 V: ROBOTIS e-Manual), its rotor scaled from the Feetech STS3215
        // that MuJoCo Menagerie's robotstudio_so101/so101.xml identifies (armature 0.028
        // kg·m² at 345 : 1, stall 2.94 N·m) by the square of the motor torque.
        let sts3215_rotor = 0.028 / (345.0f64 * 345.0);
        let torque_ratio = (1.5 / 258.5) / (2.94 / 345.0);
        let xl430 = sts3215_rotor * torque_ratio * torque_ratio * 258.5 * 258.5;
        assert!((xl430 - 0.00729).abs() < 1e-5, "{xl430}");
        assert_eq!(SERVO_ARMATURE_KG_M2, 0.0073);
        assert_eq!(ServoParams::default().armature_kg_m2, SERVO_ARMATURE_KG_M2);
        assert_eq!(SimConfig::fast().servo.armature_kg_m2, SERVO_ARMATURE_KG_M2);
    }

    #[test]
    fn armature_must_be_finite_and_not_negative() {
        for bad in [-1e-6, f32::NAN, f32::INFINITY] {
            let mut config = SimConfig::default();
            config.servo.armature_kg_m2 = bad;
            assert!(
                matches!(
                    config.validate(),
                    Err(SimError::BadParameter {
                        name: "servo.armature_kg_m2",
                        ..
                    })
                ),
                "{bad}"
            );
        }
        let mut config = SimConfig::default();
        config.servo.armature_kg_m2 = 0.0;
        config.validate().unwrap();
    }

    #[test]
    fn fast_preset_is_unchanged_by_the_armature() {
        // dt 1/60, one iteration, 8 passes, damping 2.25 + 150 * (1/480 - 1/60) = 0.0625
        // N·m·s/rad (effective 2.5625), as before the armature and its damping.
        let fast = SimConfig::fast();
        let default = SimConfig::default();
        let expected = SimConfig {
            dt_s: 1.0 / 60.0,
            solver_iterations: 1,
            velocity_iterations: 8,
            servo: ServoParams {
                damping_nms_per_rad: 2.25 + 150.0 * (1.0 / 480.0 - 1.0 / 60.0),
                ..default.servo
            },
            ..default
        };
        assert_eq!(fast, expected);
        assert!((fast.servo.damping_nms_per_rad - 0.0625).abs() < 1e-6);
        // The default's effective damping cannot be had at a 1/60 s substep; the preset
        // retimed to its own step is itself.
        assert!(default.with_dt(1.0 / 60.0, 1).is_err());
        assert_eq!(fast.with_dt(1.0 / 60.0, 1).unwrap(), fast);
    }

    #[test]
    fn balanced_preset_is_the_fast_one_in_two_substeps() {
        // dt 1/60, two iterations, 8 passes, damping 0.0625 + 150 * (1/60 - 1/120) =
        // 1.3125 N·m·s/rad: the fast preset's effective 2.5625 at a 1/120 s substep.
        let balanced = SimConfig::balanced();
        let fast = SimConfig::fast();
        assert_eq!(balanced.dt_s, 1.0 / 60.0);
        assert_eq!(balanced.solver_iterations, 2);
        assert_eq!(balanced.velocity_iterations, 8);
        assert_eq!(balanced.substep_s(), 1.0 / 120.0);
        assert!((balanced.servo.damping_nms_per_rad - 1.3125).abs() < 1e-6);
        // Bit for bit what `with_dt` makes of the fast preset; all else is the fast one's.
        assert_eq!(balanced, fast.with_dt(1.0 / 60.0, 2).unwrap());
        assert_eq!(
            SimConfig {
                solver_iterations: 1,
                servo: fast.servo,
                ..balanced
            },
            fast
        );
        balanced.validate().unwrap();
    }

    #[test]
    fn default_servo_damping_is_critical_on_the_armature() {
        // Damping ratio 1 as MuJoCo Menagerie's dynamixel_2r/dynamixel_2r.xml
        // (<position dampratio="1"/>): 2 sqrt(150 * 0.0073) = 2.093 effective, less the
        // implicit motor's 150/480 at the reference substep.
        let servo = ServoParams::default();
        assert_eq!(SERVO_DAMPING_NMS_PER_RAD, 1.78);
        assert_eq!(servo.damping_nms_per_rad, SERVO_DAMPING_NMS_PER_RAD);
        let effective =
            servo.damping_nms_per_rad + REFERENCE_SUBSTEP_S * servo.stiffness_nm_per_rad;
        let critical = 2.0 * (servo.stiffness_nm_per_rad * servo.armature_kg_m2).sqrt();
        assert!(
            (effective / critical - 1.0).abs() < 1e-3,
            "{effective} vs {critical}"
        );
    }

    #[test]
    fn with_dt_keeps_the_effective_servo_damping_of_the_reference_substep() {
        let default = SimConfig::default();
        assert_eq!(default.substep_s(), REFERENCE_SUBSTEP_S);
        assert_eq!(default.with_dt(default.dt_s, 2).unwrap(), default);
        let effective = |c: &SimConfig| {
            c.servo.damping_nms_per_rad + c.substep_s() * c.servo.stiffness_nm_per_rad
        };
        let reference = effective(&default);
        assert!((reference - 2.0925).abs() < 1e-6);
        for (dt, n) in [
            (1.0 / 1000.0, 1),
            (1.0 / 480.0, 1),
            (1.0 / 240.0, 1),
            (1.0 / 120.0, 1),
            (1.0 / 72.0, 1),
            (1.0 / 60.0, 2),
            (1.0 / 60.0, 4),
            (0.05, 4),
        ] {
            let c = default.with_dt(dt, n).unwrap();
            assert_eq!((c.dt_s, c.solver_iterations), (dt, n));
            assert!((effective(&c) - reference).abs() < 1e-5, "{dt} {n}: {c:?}");
            let passes = if dt / n as f32 > REFERENCE_SUBSTEP_S {
                8
            } else {
                1
            };
            assert_eq!(c.velocity_iterations, passes, "{dt} {n}");
            // Retiming back gives the default's damping again.
            let back = c.with_dt(default.dt_s, 2).unwrap();
            assert!((back.servo.damping_nms_per_rad - 1.78).abs() < 1e-5);
        }
    }

    #[test]
    fn with_dt_rejects_a_substep_too_coarse_to_compensate() {
        let default = SimConfig::default();
        // The limit is (1.78 + 150/480) / 150 s = 1/71.7 s.
        assert!(default.with_dt(1.0 / 71.0, 1).is_err());
        default.with_dt(1.0 / 72.0, 1).unwrap();
        for (dt, n, name) in [
            (0.02, 1, "dt_s"),
            (0.05, 2, "dt_s"),
            (0.0, 1, "dt_s"),
            (f32::NAN, 1, "dt_s"),
            (1.0 / 60.0, 0, "solver_iterations"),
            (1.0 / 60.0, MAX_SOLVER_ITERATIONS + 1, "solver_iterations"),
        ] {
            let e = default.with_dt(dt, n).unwrap_err();
            assert!(
                matches!(e, SimError::BadParameter { name: got, .. } if got == name),
                "{dt} {n}: {e}"
            );
        }
        let e = default.with_dt(0.02, 1).unwrap_err();
        assert!(e.to_string().contains("too coarse"), "{e}");
        // An invalid configuration is not retimed into a valid-looking one.
        let broken = SimConfig {
            solver_iterations: 0,
            ..default
        };
        assert!(matches!(
            broken.with_dt(1.0 / 240.0, 2),
            Err(SimError::BadParameter {
                name: "solver_iterations",
                ..
            })
        ));
    }
}
