//! Legs, joints, joint states and the paper's four limb states.

use core::fmt;

use crate::error::Error;

/// Number of legs.
pub const LEG_COUNT: usize = 6;

/// A leg, in the paper's order (`LH, RH, LM, RM, LF, RF` = index 0..5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Leg {
    /// Left hind.
    LH = 0,
    /// Right hind.
    RH = 1,
    /// Left middle.
    LM = 2,
    /// Right middle.
    RM = 3,
    /// Left front.
    LF = 4,
    /// Right front.
    RF = 5,
}

/// Body side of a leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Side {
    /// +y.
    Left,
    /// -y.
    Right,
}

/// Segment of the body a leg is mounted on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Segment {
    /// Rear pair.
    Hind,
    /// Middle pair.
    Middle,
    /// Front pair.
    Front,
}

impl Leg {
    /// All legs, in index order.
    pub const ALL: [Leg; LEG_COUNT] = [Leg::LH, Leg::RH, Leg::LM, Leg::RM, Leg::LF, Leg::RF];

    /// Index 0..5 of this leg in every `[_; 6]` array of the crate.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The leg with index `i`, or `None` for `i > 5`.
    pub const fn from_index(i: usize) -> Option<Leg> {
        match i {
            0 => Some(Leg::LH),
            1 => Some(Leg::RH),
            2 => Some(Leg::LM),
            3 => Some(Leg::RM),
            4 => Some(Leg::LF),
            5 => Some(Leg::RF),
            _ => None,
        }
    }

    /// Upper-case name as in the paper (`"LH"`).
    pub const fn name(self) -> &'static str {
        match self {
            Leg::LH => "LH",
            Leg::RH => "RH",
            Leg::LM => "LM",
            Leg::RM => "RM",
            Leg::LF => "LF",
            Leg::RF => "RF",
        }
    }

    /// Lower-case prefix of the URDF joint and link names (`"lh"`).
    pub const fn urdf_prefix(self) -> &'static str {
        match self {
            Leg::LH => "lh",
            Leg::RH => "rh",
            Leg::LM => "lm",
            Leg::RM => "rm",
            Leg::LF => "lf",
            Leg::RF => "rf",
        }
    }

    /// Body side.
    pub const fn side(self) -> Side {
        match self {
            Leg::LH | Leg::LM | Leg::LF => Side::Left,
            Leg::RH | Leg::RM | Leg::RF => Side::Right,
        }
    }

    /// Body segment.
    pub const fn segment(self) -> Segment {
        match self {
            Leg::LH | Leg::RH => Segment::Hind,
            Leg::LM | Leg::RM => Segment::Middle,
            Leg::LF | Leg::RF => Segment::Front,
        }
    }

    /// The leg on the other side of the same segment.
    pub const fn contralateral(self) -> Leg {
        match self {
            Leg::LH => Leg::RH,
            Leg::RH => Leg::LH,
            Leg::LM => Leg::RM,
            Leg::RM => Leg::LM,
            Leg::LF => Leg::RF,
            Leg::RF => Leg::LF,
        }
    }

    /// The next leg forward on the same side, if any.
    pub const fn anterior(self) -> Option<Leg> {
        match self {
            Leg::LH => Some(Leg::LM),
            Leg::LM => Some(Leg::LF),
            Leg::RH => Some(Leg::RM),
            Leg::RM => Some(Leg::RF),
            Leg::LF | Leg::RF => None,
        }
    }

    /// The next leg backward on the same side, if any.
    pub const fn posterior(self) -> Option<Leg> {
        match self {
            Leg::LM => Some(Leg::LH),
            Leg::LF => Some(Leg::LM),
            Leg::RM => Some(Leg::RH),
            Leg::RF => Some(Leg::RM),
            Leg::LH | Leg::RH => None,
        }
    }

    /// Neighbours in the Walknet sense: anterior, posterior, contralateral.
    pub fn neighbours(self) -> impl Iterator<Item = Leg> {
        [
            self.anterior(),
            self.posterior(),
            Some(self.contralateral()),
        ]
        .into_iter()
        .flatten()
    }
}

impl fmt::Display for Leg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The three joints of a leg, proximal to distal; array index 0..2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Joint {
    /// Thoraco-coxal joint (robot: coxa yaw, about +z).
    Tc = 0,
    /// Coxa-trochanteral joint (robot: femur pitch, about +y).
    CTr = 1,
    /// Femur-tibia joint (robot: tibia pitch, about +y).
    FTi = 2,
}

impl Joint {
    /// All joints, in array order.
    pub const ALL: [Joint; 3] = [Joint::Tc, Joint::CTr, Joint::FTi];

    /// Robot name of the joint (`"coxa"`, `"femur"`, `"tibia"`).
    pub const fn robot_name(self) -> &'static str {
        match self {
            Joint::Tc => "coxa",
            Joint::CTr => "femur",
            Joint::FTi => "tibia",
        }
    }
}

impl fmt::Display for Joint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Joint::Tc => "TC",
            Joint::CTr => "CTr",
            Joint::FTi => "FTi",
        })
    }
}

/// State of the thoraco-coxal joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum TcState {
    /// Leg swung forward.
    Protraction,
    /// Leg swung backward.
    Retraction,
}

/// State of the coxa-trochanteral joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum CtrState {
    /// Leg raised.
    Levitation,
    /// Leg lowered.
    Depression,
}

/// State of the femur-tibia joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum FtiState {
    /// Tibia stretched out.
    Extension,
    /// Tibia folded in.
    Flexion,
}

/// Swing (foot in the air) or stance (foot on the ground).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Phase {
    /// Foot in the air, moving forward.
    Swing,
    /// Foot on the ground, carrying load.
    Stance,
}

impl Phase {
    /// `"swing"` or `"stance"`.
    pub const fn name(self) -> &'static str {
        match self {
            Phase::Swing => "swing",
            Phase::Stance => "stance",
        }
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The paper's four allowed limb states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum LimbState {
    /// RLE: retraction, levitation, extension (swing).
    S1,
    /// PLE: protraction, levitation, extension (swing).
    S2,
    /// PDE: protraction, depression, extension (stance).
    S3,
    /// RDF: retraction, depression, flexion (stance).
    S4,
}

impl LimbState {
    /// All four states in CPG order.
    pub const ALL: [LimbState; 4] = [LimbState::S1, LimbState::S2, LimbState::S3, LimbState::S4];

    /// The limb state of a joint combination; the four combinations the
    /// limb's morphology forbids are an error.
    pub fn from_joints(tc: TcState, ctr: CtrState, fti: FtiState) -> Result<Self, Error> {
        use CtrState::*;
        use FtiState::*;
        use TcState::*;
        match (tc, ctr, fti) {
            (Retraction, Levitation, Extension) => Ok(LimbState::S1),
            (Protraction, Levitation, Extension) => Ok(LimbState::S2),
            (Protraction, Depression, Extension) => Ok(LimbState::S3),
            (Retraction, Depression, Flexion) => Ok(LimbState::S4),
            _ => Err(Error::ForbiddenJointCombination { tc, ctr, fti }),
        }
    }

    /// The joint states of this limb state (TC, CTr, FTi).
    pub const fn joints(self) -> (TcState, CtrState, FtiState) {
        use CtrState::*;
        use FtiState::*;
        use TcState::*;
        match self {
            LimbState::S1 => (Retraction, Levitation, Extension),
            LimbState::S2 => (Protraction, Levitation, Extension),
            LimbState::S3 => (Protraction, Depression, Extension),
            LimbState::S4 => (Retraction, Depression, Flexion),
        }
    }

    /// The CPG's successor: s1 -> s2 -> s3 -> s4 -> s1.
    pub const fn next(self) -> Self {
        match self {
            LimbState::S1 => LimbState::S2,
            LimbState::S2 => LimbState::S3,
            LimbState::S3 => LimbState::S4,
            LimbState::S4 => LimbState::S1,
        }
    }

    /// s1, s2 are swing; s3, s4 stance.
    pub const fn phase(self) -> Phase {
        match self {
            LimbState::S1 | LimbState::S2 => Phase::Swing,
            LimbState::S3 | LimbState::S4 => Phase::Stance,
        }
    }

    /// True in s3 and s4.
    pub const fn is_stance(self) -> bool {
        matches!(self.phase(), Phase::Stance)
    }

    /// The paper's three-letter code (`"RLE"`).
    pub const fn code(self) -> &'static str {
        match self {
            LimbState::S1 => "RLE",
            LimbState::S2 => "PLE",
            LimbState::S3 => "PDE",
            LimbState::S4 => "RDF",
        }
    }

    /// Quantisation of progress through a phase: the first half of swing is
    /// s1, the second s2; the first half of stance s3, the second s4.
    /// `progress` is clamped to `[0, 1]` (NaN counts as 0).
    pub fn quantise(phase: Phase, progress: f32) -> Self {
        let late = progress >= 0.5;
        match (phase, late) {
            (Phase::Swing, false) => LimbState::S1,
            (Phase::Swing, true) => LimbState::S2,
            (Phase::Stance, false) => LimbState::S3,
            (Phase::Stance, true) => LimbState::S4,
        }
    }
}

impl fmt::Display for LimbState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = match self {
            LimbState::S1 => 1,
            LimbState::S2 => 2,
            LimbState::S3 => 3,
            LimbState::S4 => 4,
        };
        write!(f, "s{n} ({})", self.code())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exactly_four_of_eight_combinations_are_allowed() {
        let mut allowed = 0;
        for tc in [TcState::Protraction, TcState::Retraction] {
            for ctr in [CtrState::Levitation, CtrState::Depression] {
                for fti in [FtiState::Extension, FtiState::Flexion] {
                    match LimbState::from_joints(tc, ctr, fti) {
                        Ok(s) => {
                            allowed += 1;
                            assert_eq!(s.joints(), (tc, ctr, fti));
                        }
                        Err(e) => {
                            assert_eq!(e, Error::ForbiddenJointCombination { tc, ctr, fti })
                        }
                    }
                }
            }
        }
        assert_eq!(allowed, 4);
        // One forbidden combination by name: protraction with flexion on the ground.
        assert!(
            LimbState::from_joints(
                TcState::Protraction,
                CtrState::Depression,
                FtiState::Flexion
            )
            .is_err()
        );
    }

    #[test]
    fn next_cycles_s1_to_s4_and_back() {
        let mut s = LimbState::S1;
        let mut seen = [LimbState::S1; 8];
        for slot in &mut seen {
            *slot = s;
            s = s.next();
        }
        use LimbState::*;
        assert_eq!(seen, [S1, S2, S3, S4, S1, S2, S3, S4]);
        assert_eq!(S1.phase(), Phase::Swing);
        assert_eq!(S2.phase(), Phase::Swing);
        assert_eq!(S3.phase(), Phase::Stance);
        assert_eq!(S4.phase(), Phase::Stance);
        assert_eq!(
            [S1.code(), S2.code(), S3.code(), S4.code()],
            ["RLE", "PLE", "PDE", "RDF"]
        );
    }

    #[test]
    fn leg_order_and_neighbours() {
        for (i, leg) in Leg::ALL.iter().enumerate() {
            assert_eq!(leg.index(), i);
            assert_eq!(Leg::from_index(i), Some(*leg));
            assert_eq!(leg.contralateral().contralateral(), *leg);
            assert_ne!(leg.contralateral().side(), leg.side());
            if let Some(a) = leg.anterior() {
                assert_eq!(a.posterior(), Some(*leg));
            }
        }
        assert_eq!(Leg::from_index(6), None);
        assert_eq!(Leg::LM.neighbours().count(), 3);
        assert_eq!(Leg::LH.neighbours().count(), 2);
    }
}
