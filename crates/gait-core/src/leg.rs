//! Legs, joints and joint states (the paper's limb states built from them are
//! in `limb_state.rs`).

use core::fmt;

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

    /// The leg named `name` as in the paper (`"RM"`) or in lower case
    /// (`"rm"`).
    pub fn from_name(name: &str) -> Option<Leg> {
        Leg::ALL
            .into_iter()
            .find(|l| l.name().eq_ignore_ascii_case(name))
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

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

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

    /// The names other tools read: the paper's leg names (Fig. 2), the
    /// URDF's `<leg>_<joint>_joint` names (`assets/hexapod.urdf`, e.g.
    /// `lh_coxa_joint`), and the phase names of the CSV and MCAP logs.
    #[test]
    fn names_are_the_papers_and_the_urdfs() {
        let legs = [
            (Leg::LH, "LH", "lh"),
            (Leg::RH, "RH", "rh"),
            (Leg::LM, "LM", "lm"),
            (Leg::RM, "RM", "rm"),
            (Leg::LF, "LF", "lf"),
            (Leg::RF, "RF", "rf"),
        ];
        for (leg, paper, urdf) in legs {
            assert_eq!(leg.name(), paper);
            assert_eq!(leg.urdf_prefix(), urdf);
            assert_eq!(Leg::from_name(paper), Some(leg));
            assert_eq!(Leg::from_name(urdf), Some(leg));
        }
        assert_eq!(Leg::from_name("lx"), None);
        assert_eq!(Leg::from_name(""), None);
        let joints = [
            (Joint::Tc, "coxa", "TC"),
            (Joint::CTr, "femur", "CTr"),
            (Joint::FTi, "tibia", "FTi"),
        ];
        for (joint, robot, paper) in joints {
            assert_eq!(joint.robot_name(), robot);
            assert_eq!(std::format!("{joint}"), paper);
        }
        assert_eq!(Phase::Swing.name(), "swing");
        assert_eq!(Phase::Stance.name(), "stance");
        assert_eq!(
            std::format!("{} {}", Phase::Swing, Phase::Stance),
            "swing stance"
        );
    }
}
