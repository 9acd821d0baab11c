//! The four moves, in the reference environment's order.

use std::fmt;

use serde::{Deserialize, Serialize};

/// A move of one cell. The discriminants are the reference code's action
/// numbers and the Q-table's column order: up, down, right, left.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    /// One cell up on the screen (pixel y - cell size; world +y, north).
    Up = 0,
    /// One cell down on the screen (pixel y + cell size; world -y, south).
    Down = 1,
    /// One cell right (pixel x + cell size; world +x, east).
    Right = 2,
    /// One cell left (pixel x - cell size; world -x, west).
    Left = 3,
}

impl Action {
    /// All actions in the reference order (the Q-table's columns).
    pub const ALL: [Action; 4] = [Action::Up, Action::Down, Action::Right, Action::Left];

    /// The action with reference number `index` (0 up, 1 down, 2 right, 3 left).
    pub fn from_index(index: usize) -> Option<Self> {
        Self::ALL.get(index).copied()
    }

    /// The reference number (0 up, 1 down, 2 right, 3 left).
    pub fn index(self) -> usize {
        self as usize
    }

    /// (column, row) change of the move, in grid cells (row grows downwards).
    pub fn delta(self) -> (isize, isize) {
        match self {
            Action::Up => (0, -1),
            Action::Down => (0, 1),
            Action::Right => (1, 0),
            Action::Left => (-1, 0),
        }
    }

    /// The column title in the paper's Table 1.
    pub fn name(self) -> &'static str {
        match self {
            Action::Up => "Up",
            Action::Down => "Down",
            Action::Right => "Right",
            Action::Left => "Left",
        }
    }

    /// Heading of the move in the world frame (x east, y north, yaw about +z,
    /// counter-clockwise positive), in radians.
    pub fn heading_rad(self) -> f64 {
        use std::f64::consts::{FRAC_PI_2, PI};
        match self {
            Action::Right => 0.0,
            Action::Up => FRAC_PI_2,
            Action::Left => PI,
            Action::Down => -FRAC_PI_2,
        }
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
