//! The crate's one error type: every failure names what was wrong.

use std::path::PathBuf;

/// Everything that can go wrong loading, simulating or logging the robot.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The URDF text could not be parsed (malformed or truncated XML, missing attributes).
    #[error("URDF could not be parsed: {0}")]
    UrdfParse(String),
    /// Reading a file failed.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A joint the leg mapping needs is not in the URDF.
    #[error("URDF has no joint `{joint}` (needed for leg {leg} {role})")]
    MissingJoint {
        /// Leg name (LH, RH, LM, RM, LF, RF).
        leg: &'static str,
        /// coxa, femur or tibia.
        role: &'static str,
        /// The joint name that was looked for.
        joint: String,
    },
    /// A leg joint exists but is not revolute (or has a degenerate axis).
    #[error("joint `{joint}` must be revolute about a unit axis, found {found}")]
    BadJoint {
        /// The joint name.
        joint: String,
        /// What was found instead.
        found: String,
    },
    /// The leg chain is not coxa -> femur -> tibia as the mapping says.
    #[error("leg {leg}: {what}")]
    BadLegChain {
        /// Leg name.
        leg: &'static str,
        /// What is inconsistent.
        what: String,
    },
    /// The tibia link has no foot collision (a sphere, or a collision named `*foot*`).
    #[error(
        "leg {leg}: link `{link}` has no foot collision (a sphere or a collision named `*foot*`)"
    )]
    MissingFoot {
        /// Leg name.
        leg: &'static str,
        /// The tibia link.
        link: String,
    },
    /// A link has zero, negative or non-finite mass.
    #[error("link `{link}` has invalid mass {mass_kg} kg (must be finite and > 0)")]
    BadMass {
        /// The link name.
        link: String,
        /// The mass found.
        mass_kg: f64,
    },
    /// A joint limit is inverted, non-finite, or its effort/velocity is not positive.
    #[error("joint `{joint}`: invalid limit ({what})")]
    BadLimit {
        /// The joint name.
        joint: String,
        /// Which value is wrong.
        what: String,
    },
    /// A parameter is out of its valid range (negative gain, zero dt, ...).
    #[error("parameter `{name}` = {value} is invalid: {why}")]
    BadParameter {
        /// The parameter's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What the valid range is.
        why: &'static str,
    },
    /// A command contains NaN or infinity.
    #[error("command field `{field}` is not finite ({value})")]
    NonFiniteCommand {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A waypoint cannot be reached (off the map, inside a wall, or not finite).
    #[error("waypoint {index} at ({x_m}, {y_m}) m is unreachable: {why}")]
    UnreachableWaypoint {
        /// Index in the route.
        index: usize,
        /// x in the world frame.
        x_m: f64,
        /// y in the world frame.
        y_m: f64,
        /// Why.
        why: String,
    },
    /// The simulation diverged: NaN state or the body flew away.
    #[error("simulation diverged at t = {time_s:.4} s: {what}")]
    Diverged {
        /// Simulation time of detection.
        time_s: f64,
        /// What was detected.
        what: String,
    },
    /// The gait engine rejected a command or state.
    #[error("gait engine: {0}")]
    Gait(String),
    /// The escape network or loop failed.
    #[error("escape: {0}")]
    Escape(String),
    /// The maze or Q-learning failed.
    #[error("maze: {0}")]
    Maze(String),
    /// Writing the MCAP log failed.
    #[error("MCAP log: {0}")]
    Mcap(String),
    /// Writing a picture failed.
    #[error("plot: {0}")]
    Plot(String),
}

impl From<mcap::McapError> for SimError {
    fn from(e: mcap::McapError) -> Self {
        SimError::Mcap(e.to_string())
    }
}
