//! Reward schemes: what one move earns and whether it ends the episode.
//!
//! A scheme is a pure function of the transition (cell, action, outcome). The
//! trainer evaluates it once for every (state, action) pair before training
//! and then learns from that table, which keeps the inner loop branch-light.

use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::{Action, Cell, Error, Maze};

/// What an attempted move runs into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Outcome {
    /// Onto a free cell that is not the goal.
    Moved,
    /// Into the grid's border: the agent stays put ("sits idle").
    Border,
    /// Into a wall cell.
    Wall,
    /// Onto the goal. The episode always ends here.
    Goal,
}

/// One attempted move, as a reward scheme sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transition {
    /// Where the agent is.
    pub from: Cell,
    /// What it tries.
    pub action: Action,
    /// The cell it tries to enter (`from` itself on [`Outcome::Border`]; the
    /// wall cell on [`Outcome::Wall`]).
    pub to: Cell,
    /// What happens.
    pub outcome: Outcome,
    /// Shortest number of moves from `from` to the goal through free cells
    /// (`None` if `from` is a wall or cut off from the goal).
    pub from_goal_moves: Option<usize>,
    /// The same for `to` (`None` for a wall).
    pub to_goal_moves: Option<usize>,
}

/// A scheme's answer for one transition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Feedback {
    /// Reward for the move; must be finite.
    pub reward: f64,
    /// Whether the episode ends. Ignored on the goal (always ends). A wall
    /// move that does not end the episode leaves the agent where it was.
    pub ends: bool,
}

/// Maps a transition to a reward and an end-of-episode flag.
pub trait RewardScheme {
    /// The feedback for `transition` in `maze`.
    fn feedback(&self, maze: &Maze, transition: &Transition) -> Feedback;
}

impl<F: Fn(&Maze, &Transition) -> Feedback> RewardScheme for F {
    fn feedback(&self, maze: &Maze, transition: &Transition) -> Feedback {
        self(maze, transition)
    }
}

/// The reference code's scheme: goal +1 and end, obstacle -1 and end, a move
/// into the border stays put with 0, any other move 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceRewards {
    /// Reward on reaching the goal.
    pub goal: f64,
    /// Reward on hitting a wall (ends the episode).
    pub obstacle: f64,
    /// Reward for a move onto a free cell.
    pub step: f64,
    /// Reward for a move into the border.
    pub border: f64,
}

impl Default for ReferenceRewards {
    fn default() -> Self {
        Self {
            goal: 1.0,
            obstacle: -1.0,
            step: 0.0,
            border: 0.0,
        }
    }
}

impl RewardScheme for ReferenceRewards {
    fn feedback(&self, _maze: &Maze, t: &Transition) -> Feedback {
        let (reward, ends) = match t.outcome {
            Outcome::Goal => (self.goal, true),
            Outcome::Wall => (self.obstacle, true),
            Outcome::Border => (self.border, false),
            Outcome::Moved => (self.step, false),
        };
        Feedback { reward, ends }
    }
}

/// The paper's text: +1 when the agent moves closer to the destination, -1
/// when it hits an obstacle (which ends the episode, as in the reference
/// environment), 0 when it sits idle (a move into the border). Reaching the
/// goal is a move closer.
///
/// Two things the paper leaves open are settled here, by measurement on the
/// paper's maze with the default training parameters (100 seeds each):
///
/// - "Closer" is measured by [`Closeness`]: by default the number of moves
///   still needed through the maze (breadth-first distance), so a move is
///   rewarded exactly when it lies on a shortest route. The straight-line
///   reading rewards moves into the dead ends beside the walled-in goal
///   (7 of 100 seeds find a 16-move route).
/// - A move away from the goal earns `away` = -1, the mirror of `closer`
///   (the reward is then minus the change of distance, which cannot be farmed).
///   With 0, a step away and back earns +1 every two moves; the agent learns
///   to oscillate and only 8 of 100 seeds find a 16-move route, against 100
///   of 100 with -1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperRewards {
    /// Reward for a move that brings the agent closer to the goal.
    pub closer: f64,
    /// Reward for a move onto a free cell farther from the goal.
    pub away: f64,
    /// Reward on hitting a wall (ends the episode).
    pub obstacle: f64,
    /// Reward for a move into the border.
    pub idle: f64,
    /// How "closer to the destination" is measured.
    pub closeness: Closeness,
}

/// The distance that decides whether a move brings the agent closer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Closeness {
    /// Moves still needed through the maze's free cells (breadth-first).
    #[default]
    MazePath,
    /// Straight-line distance to the goal, ignoring walls.
    StraightLine,
}

impl Default for PaperRewards {
    fn default() -> Self {
        Self {
            closer: 1.0,
            away: -1.0,
            obstacle: -1.0,
            idle: 0.0,
            closeness: Closeness::MazePath,
        }
    }
}

impl RewardScheme for PaperRewards {
    fn feedback(&self, maze: &Maze, t: &Transition) -> Feedback {
        let goal = maze.goal();
        let (reward, ends) = match t.outcome {
            Outcome::Wall => (self.obstacle, true),
            Outcome::Border => (self.idle, false),
            Outcome::Goal => (self.closer, true),
            Outcome::Moved => {
                let closer = match self.closeness {
                    Closeness::StraightLine => t.to.manhattan(goal) < t.from.manhattan(goal),
                    Closeness::MazePath => match (t.to_goal_moves, t.from_goal_moves) {
                        (Some(to), Some(from)) => to < from,
                        _ => false,
                    },
                };
                (if closer { self.closer } else { self.away }, false)
            }
        };
        Feedback { reward, ends }
    }
}

/// The built-in schemes, by name (`reference`, `paper`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Rewards {
    /// [`ReferenceRewards`].
    Reference(ReferenceRewards),
    /// [`PaperRewards`].
    Paper(PaperRewards),
}

impl Default for Rewards {
    fn default() -> Self {
        Rewards::Reference(ReferenceRewards::default())
    }
}

impl RewardScheme for Rewards {
    fn feedback(&self, maze: &Maze, t: &Transition) -> Feedback {
        match self {
            Rewards::Reference(r) => r.feedback(maze, t),
            Rewards::Paper(r) => r.feedback(maze, t),
        }
    }
}

impl FromStr for Rewards {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "reference" => Ok(Rewards::Reference(ReferenceRewards::default())),
            "paper" => Ok(Rewards::Paper(PaperRewards::default())),
            other => Err(Error::UnknownRewards {
                name: other.to_owned(),
            }),
        }
    }
}

/// The transition for `action` from `from`. Runs a breadth-first search for
/// the goal distances; the trainer uses [`transition_with`] with one search.
pub fn transition(maze: &Maze, from: Cell, action: Action) -> Transition {
    transition_with(
        maze,
        &crate::bfs::distances_from(maze, maze.goal()),
        from,
        action,
    )
}

/// The transition for `action` from `from`, given the goal distances of
/// [`crate::bfs::distances_from`]`(maze, maze.goal())`.
pub fn transition_with(
    maze: &Maze,
    goal_moves: &[Option<usize>],
    from: Cell,
    action: Action,
) -> Transition {
    let (to, outcome) = match maze.neighbour(from, action) {
        None => (from, Outcome::Border),
        Some(to) if !maze.is_free(to) => (to, Outcome::Wall),
        Some(to) if to == maze.goal() => (to, Outcome::Goal),
        Some(to) => (to, Outcome::Moved),
    };
    Transition {
        from,
        action,
        to,
        outcome,
        from_goal_moves: goal_moves[maze.index(from)],
        to_goal_moves: goal_moves[maze.index(to)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_scheme_on_the_paper_maze() {
        let maze = Maze::paper();
        let r = ReferenceRewards::default();
        let at = |col, row, a| r.feedback(&maze, &transition(&maze, Cell::new(col, row), a));
        // Up from the start is the border: stay, 0, go on.
        let t = transition(&maze, Cell::new(0, 0), Action::Up);
        assert_eq!((t.outcome, t.to), (Outcome::Border, Cell::new(0, 0)));
        assert_eq!(
            at(0, 0, Action::Up),
            Feedback {
                reward: 0.0,
                ends: false
            }
        );
        // Right from the start is the wall at (1, 0).
        assert_eq!(
            at(0, 0, Action::Right),
            Feedback {
                reward: -1.0,
                ends: true
            }
        );
        assert_eq!(
            at(0, 0, Action::Down),
            Feedback {
                reward: 0.0,
                ends: false
            }
        );
        // Into the goal at (6, 6) from (6, 7).
        assert_eq!(
            at(6, 7, Action::Up),
            Feedback {
                reward: 1.0,
                ends: true
            }
        );
    }

    #[test]
    fn paper_scheme_rewards_getting_closer() {
        let maze = Maze::paper();
        let r: Rewards = "paper".parse().unwrap();
        let at = |col, row, a| r.feedback(&maze, &transition(&maze, Cell::new(col, row), a));
        assert_eq!(at(0, 0, Action::Down).reward, 1.0);
        assert_eq!(at(0, 0, Action::Up).reward, 0.0);
        assert_eq!(at(0, 1, Action::Up).reward, -1.0);
        assert_eq!(
            at(0, 0, Action::Right),
            Feedback {
                reward: -1.0,
                ends: true
            }
        );
        assert_eq!(
            at(6, 7, Action::Up),
            Feedback {
                reward: 1.0,
                ends: true
            }
        );
        // (4, 6) -> (4, 7) is farther in a straight line but on the only way
        // round the walls that enclose the goal.
        assert_eq!(at(4, 6, Action::Down).reward, 1.0);
        assert_eq!(at(4, 6, Action::Up).reward, -1.0);
        let straight = PaperRewards {
            closeness: Closeness::StraightLine,
            ..PaperRewards::default()
        };
        let t = transition(&maze, Cell::new(4, 6), Action::Down);
        assert_eq!(straight.feedback(&maze, &t).reward, -1.0);
        assert!("sarsa".parse::<Rewards>().is_err());
    }

    /// With straight-line closeness a move toward the goal is rewarded as
    /// closer and one away from it as away (on a grid every move changes the
    /// Manhattan distance by one, so there is no tie).
    #[test]
    fn straight_line_closeness_rewards_moves_toward_the_goal() {
        let maze = Maze::parse("S...\n.#..\n...G\n").unwrap();
        let r = PaperRewards {
            closeness: Closeness::StraightLine,
            ..PaperRewards::default()
        };
        let at = |col, row, a| {
            r.feedback(&maze, &transition(&maze, Cell::new(col, row), a))
                .reward
        };
        assert_eq!(at(0, 0, Action::Right), 1.0);
        assert_eq!(at(2, 1, Action::Down), 1.0);
        assert_eq!(at(2, 1, Action::Up), -1.0);
        assert_eq!(at(2, 0, Action::Left), -1.0);
    }
}
