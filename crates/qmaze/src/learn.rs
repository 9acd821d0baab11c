//! Tabular Q-learning and SARSA with epsilon-greedy exploration.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::rewards::{Outcome, RewardScheme, transition_with};
use crate::{Action, Cell, Maze, Route};

/// The learning rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Algorithm {
    /// Off-policy: target `r + gamma * max_a' Q(s', a')` (the paper's update).
    #[default]
    QLearning,
    /// On-policy: target `r + gamma * Q(s', a')` with `a'` the next action
    /// actually chosen.
    Sarsa,
}

/// Training parameters. Defaults are the paper's (and the reference code's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Learning rate, in (0, 1].
    pub alpha: f64,
    /// Discount factor, in [0, 1].
    pub gamma: f64,
    /// Probability of the greedy action (the reference's "epsilon"), in
    /// [0, 1]; otherwise a uniformly random action.
    pub greedy: f64,
    /// Number of episodes, at least 1.
    pub episodes: usize,
    /// Seed of the random generator (ChaCha8: the same seed gives the same
    /// run on every platform).
    pub seed: u64,
    /// Q-learning or SARSA.
    pub algorithm: Algorithm,
    /// An episode that has not ended after this many moves is cut off
    /// (counted as [`EpisodeEnd::Truncated`]); at least 1.
    pub max_steps_per_episode: usize,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            alpha: 0.01,
            gamma: 0.9,
            greedy: 0.9,
            episodes: 1000,
            seed: 0,
            algorithm: Algorithm::QLearning,
            max_steps_per_episode: 100_000,
        }
    }
}

/// A parameter out of range, or a reward scheme that returned a non-finite
/// reward.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// `alpha` outside (0, 1].
    #[error("alpha must be in (0, 1], got {0}")]
    Alpha(f64),
    /// `gamma` outside [0, 1].
    #[error("gamma must be in [0, 1], got {0}")]
    Gamma(f64),
    /// `greedy` outside [0, 1].
    #[error("greedy probability must be in [0, 1], got {0}")]
    Greedy(f64),
    /// `episodes` is zero.
    #[error("episodes must be at least 1")]
    ZeroEpisodes,
    /// `max_steps_per_episode` is zero.
    #[error("max_steps_per_episode must be at least 1")]
    ZeroMaxSteps,
    /// The reward scheme returned NaN or an infinity.
    #[error("reward scheme gave a non-finite reward {reward} for {action} from {cell}")]
    NonFiniteReward {
        /// Where.
        cell: Cell,
        /// Which move.
        action: Action,
        /// The reward.
        reward: f64,
    },
}

impl Config {
    /// Checks every parameter's range (NaN is out of every range).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err(ConfigError::Alpha(self.alpha));
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(ConfigError::Gamma(self.gamma));
        }
        if !(0.0..=1.0).contains(&self.greedy) {
            return Err(ConfigError::Greedy(self.greedy));
        }
        if self.episodes == 0 {
            return Err(ConfigError::ZeroEpisodes);
        }
        if self.max_steps_per_episode == 0 {
            return Err(ConfigError::ZeroMaxSteps);
        }
        Ok(())
    }
}

/// Action values: one row of four (up, down, right, left) per cell.
/// Rows of walls and the goal stay zero (terminal or never entered).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QTable {
    width: usize,
    rows: Vec<[f64; 4]>,
}

impl QTable {
    /// A zero table for `maze`.
    pub fn zeros(maze: &Maze) -> Self {
        Self {
            width: maze.width(),
            rows: vec![[0.0; 4]; maze.cell_count()],
        }
    }

    /// Q(cell, action).
    pub fn get(&self, cell: Cell, action: Action) -> f64 {
        self.row(cell)[action.index()]
    }

    /// The four values of `cell` in the reference order.
    pub fn row(&self, cell: Cell) -> [f64; 4] {
        self.rows[cell.row * self.width + cell.col]
    }

    /// The greedy action at `cell`; ties go to the first in reference order.
    pub fn best_action(&self, cell: Cell) -> Action {
        let row = self.row(cell);
        let mut best = 0;
        for (i, &v) in row.iter().enumerate().skip(1) {
            if v > row[best] {
                best = i;
            }
        }
        Action::ALL[best]
    }

    /// All rows, row-major by cell (see [`Maze::index`]).
    pub fn rows(&self) -> &[[f64; 4]] {
        &self.rows
    }
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EpisodeEnd {
    /// Reached the goal.
    Goal,
    /// Ended on an obstacle (or another terminal move of the scheme).
    Obstacle,
    /// Cut off at `max_steps_per_episode`.
    Truncated,
}

/// One episode's curve values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpisodeStats {
    /// Moves made, counting border bumps and the final move.
    pub steps: usize,
    /// Sum of the updated Q(s, a) values (the reference code's "cost").
    pub cost: f64,
    /// Sum of rewards.
    pub reward: f64,
    /// How it ended.
    pub end: EpisodeEnd,
}

/// Why following the greedy policy from the start does not reach the goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum GreedyError {
    /// The greedy action at `cell` runs into a wall.
    #[error("greedy action {action} at {cell} runs into a wall")]
    HitsWall {
        /// Where.
        cell: Cell,
        /// The greedy action.
        action: Action,
    },
    /// The greedy policy comes back to `cell` (or bumps the border there).
    #[error("greedy policy loops at {cell}")]
    Loops {
        /// The first cell visited twice.
        cell: Cell,
    },
}

/// What training produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Training {
    /// The final Q-table.
    pub q: QTable,
    /// Per-episode steps, cost, reward and end.
    pub episodes: Vec<EpisodeStats>,
    /// The successful episode with the fewest moves (the first of equals),
    /// as walked; `None` if no episode reached the goal. Border bumps are not
    /// moves of the route (the agent stays in its cell).
    pub best_route: Option<Route>,
    /// Index of the episode that walked `best_route`.
    pub best_episode: Option<usize>,
}

impl Training {
    /// Moves made over all episodes.
    pub fn total_steps(&self) -> usize {
        self.episodes.iter().map(|e| e.steps).sum()
    }

    /// Number of episodes that reached the goal.
    pub fn successes(&self) -> usize {
        self.episodes
            .iter()
            .filter(|e| e.end == EpisodeEnd::Goal)
            .count()
    }

    /// The route of the greedy policy after training (ties to the first
    /// action in reference order), from start to goal.
    pub fn greedy_route(&self, maze: &Maze) -> Result<Route, GreedyError> {
        let goal_moves = crate::bfs::distances_from(maze, maze.goal());
        let mut visited = vec![false; maze.cell_count()];
        let mut cell = maze.start();
        let mut cells = vec![cell];
        visited[maze.index(cell)] = true;
        while cell != maze.goal() {
            let action = self.q.best_action(cell);
            let t = transition_with(maze, &goal_moves, cell, action);
            match t.outcome {
                Outcome::Wall => return Err(GreedyError::HitsWall { cell, action }),
                Outcome::Border => return Err(GreedyError::Loops { cell }),
                Outcome::Moved | Outcome::Goal => {}
            }
            let i = maze.index(t.to);
            if visited[i] {
                return Err(GreedyError::Loops { cell: t.to });
            }
            visited[i] = true;
            cell = t.to;
            cells.push(cell);
        }
        Ok(Route::from_cells_unchecked(cells))
    }
}

/// Precomputed result of one (state, action) pair.
#[derive(Debug, Clone, Copy)]
struct Step {
    next: u32,
    reward: f64,
    ends: bool,
    goal: bool,
}

/// Trains an agent on `maze` with `rewards`. Parameters are checked first;
/// the maze's goal is reachable by construction of [`Maze`].
pub fn train(
    maze: &Maze,
    config: &Config,
    rewards: &impl RewardScheme,
) -> Result<Training, ConfigError> {
    config.validate()?;
    let steps_table = step_table(maze, rewards)?;
    let n = maze.cell_count();
    let mut q = vec![[0.0f64; 4]; n];
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let start = maze.index(maze.start()) as u32;
    let (alpha, gamma, greedy) = (config.alpha, config.gamma, config.greedy);
    let sarsa = config.algorithm == Algorithm::Sarsa;

    let mut episodes = Vec::with_capacity(config.episodes);
    let mut path: Vec<u32> = Vec::new();
    let mut best: Option<(usize, Vec<u32>)> = None;

    for episode in 0..config.episodes {
        let mut s = start;
        path.clear();
        path.push(s);
        let (mut steps, mut cost, mut reward_sum) = (0usize, 0.0f64, 0.0f64);
        let mut a = choose(&q[s as usize], greedy, &mut rng);
        let end = loop {
            let step = steps_table[s as usize * 4 + a];
            steps += 1;
            reward_sum += step.reward;
            let next = step.next as usize;
            // The next action is needed for SARSA's target and is the
            // Q-learning agent's next choice too; draw it only if the
            // episode goes on, as the reference code does.
            let (target, next_a) = if step.ends {
                (step.reward, 0)
            } else {
                let na = if sarsa {
                    choose(&q[next], greedy, &mut rng)
                } else {
                    0
                };
                let future = if sarsa { q[next][na] } else { max4(&q[next]) };
                (step.reward + gamma * future, na)
            };
            let qa = &mut q[s as usize][a];
            *qa += alpha * (target - *qa);
            cost += *qa;
            if step.ends {
                break if step.goal {
                    path.push(step.next);
                    EpisodeEnd::Goal
                } else {
                    EpisodeEnd::Obstacle
                };
            }
            if step.next != s {
                path.push(step.next);
            }
            s = step.next;
            if steps >= config.max_steps_per_episode {
                break EpisodeEnd::Truncated;
            }
            a = if sarsa {
                next_a
            } else {
                choose(&q[next], greedy, &mut rng)
            };
        };
        if end == EpisodeEnd::Goal {
            let moves = path.len() - 1;
            if best.as_ref().is_none_or(|(_, b)| moves < b.len() - 1) {
                best = Some((episode, path.clone()));
            }
        }
        episodes.push(EpisodeStats {
            steps,
            cost,
            reward: reward_sum,
            end,
        });
    }

    let (best_episode, best_route) = match best {
        Some((e, p)) => (
            Some(e),
            Some(Route::from_cells_unchecked(
                p.into_iter().map(|i| maze.cell(i as usize)).collect(),
            )),
        ),
        None => (None, None),
    };
    Ok(Training {
        q: QTable {
            width: maze.width(),
            rows: q,
        },
        episodes,
        best_route,
        best_episode,
    })
}

fn step_table(maze: &Maze, rewards: &impl RewardScheme) -> Result<Vec<Step>, ConfigError> {
    let goal_moves = crate::bfs::distances_from(maze, maze.goal());
    let mut table = Vec::with_capacity(maze.cell_count() * 4);
    for i in 0..maze.cell_count() {
        let cell = maze.cell(i);
        for action in Action::ALL {
            let t = transition_with(maze, &goal_moves, cell, action);
            let fb = rewards.feedback(maze, &t);
            if !fb.reward.is_finite() {
                return Err(ConfigError::NonFiniteReward {
                    cell,
                    action,
                    reward: fb.reward,
                });
            }
            let goal = t.outcome == Outcome::Goal;
            // A wall that does not end the episode blocks: the agent stays.
            let next = match t.outcome {
                Outcome::Wall | Outcome::Border => cell,
                Outcome::Moved | Outcome::Goal => t.to,
            };
            table.push(Step {
                next: maze.index(next) as u32,
                reward: fb.reward,
                ends: fb.ends || goal,
                goal,
            });
        }
    }
    Ok(table)
}

#[inline]
fn max4(row: &[f64; 4]) -> f64 {
    row[0].max(row[1]).max(row[2].max(row[3]))
}

/// Epsilon-greedy choice with uniformly random tie breaking, drawn as the
/// reference code does: one uniform number against `greedy`, then one
/// choice among the tied (or all) actions.
#[inline]
fn choose(row: &[f64; 4], greedy: f64, rng: &mut ChaCha8Rng) -> usize {
    if rng.random::<f64>() < greedy {
        let m = max4(row);
        let mut ties = [0usize; 4];
        let mut n = 0;
        for (i, &v) in row.iter().enumerate() {
            if v == m {
                ties[n] = i;
                n += 1;
            }
        }
        if n == 1 {
            ties[0]
        } else {
            ties[rng.random_range(0..n)]
        }
    } else {
        rng.random_range(0..4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rewards::ReferenceRewards;

    #[test]
    fn out_of_range_parameters_are_typed_errors() {
        let maze = Maze::paper();
        let r = ReferenceRewards::default();
        let with = |f: fn(&mut Config)| {
            let mut c = Config::default();
            f(&mut c);
            train(&maze, &c, &r).err()
        };
        assert_eq!(with(|c| c.alpha = 0.0), Some(ConfigError::Alpha(0.0)));
        assert_eq!(with(|c| c.alpha = 1.5), Some(ConfigError::Alpha(1.5)));
        assert!(matches!(
            with(|c| c.alpha = f64::NAN),
            Some(ConfigError::Alpha(_))
        ));
        assert_eq!(with(|c| c.gamma = -0.1), Some(ConfigError::Gamma(-0.1)));
        assert_eq!(with(|c| c.gamma = 1.1), Some(ConfigError::Gamma(1.1)));
        assert_eq!(with(|c| c.greedy = 2.0), Some(ConfigError::Greedy(2.0)));
        assert_eq!(with(|c| c.episodes = 0), Some(ConfigError::ZeroEpisodes));
        assert_eq!(
            with(|c| c.max_steps_per_episode = 0),
            Some(ConfigError::ZeroMaxSteps)
        );
        // The edges of the ranges are allowed.
        assert_eq!(with(|c| c.alpha = 1.0), None);
        assert_eq!(
            with(|c| {
                c.gamma = 0.0;
                c.greedy = 0.0;
                c.episodes = 1;
            }),
            None
        );
    }

    #[test]
    fn non_finite_rewards_are_rejected() {
        let maze = Maze::paper();
        let nan = |_: &Maze, _: &crate::Transition| crate::Feedback {
            reward: f64::NAN,
            ends: false,
        };
        assert!(matches!(
            train(&maze, &Config::default(), &nan),
            Err(ConfigError::NonFiniteReward { .. })
        ));
    }

    #[test]
    fn one_step_update_matches_the_formula() {
        // S next to G: the only rewarding move gives Q = alpha * 1 at once.
        let maze = Maze::parse("SG\n").unwrap();
        let cfg = Config {
            episodes: 1,
            greedy: 1.0,
            alpha: 0.5,
            ..Config::default()
        };
        let t = train(&maze, &cfg, &ReferenceRewards::default()).unwrap();
        let ep = t.episodes[0];
        assert_eq!(ep.end, EpisodeEnd::Goal);
        // Every update before the goal adds 0 (all values 0, rewards 0).
        assert_eq!(t.q.get(maze.start(), Action::Right), 0.5);
        assert_eq!(ep.cost, 0.5);
        assert_eq!(ep.reward, 1.0);
    }

    #[test]
    fn same_seed_same_run_different_seed_different_run() {
        let maze = Maze::paper();
        let r = ReferenceRewards::default();
        let cfg = Config {
            episodes: 50,
            ..Config::default()
        };
        let a = train(&maze, &cfg, &r).unwrap();
        let b = train(&maze, &cfg, &r).unwrap();
        assert_eq!(a, b);
        let c = train(&maze, &Config { seed: 1, ..cfg }, &r).unwrap();
        assert_ne!(a.episodes, c.episodes);
    }

    #[test]
    fn truncation_cuts_long_episodes() {
        // Greedy 1 with all-zero values and no walls: a random walk that
        // cannot end within 3 moves on a 5-cell corridor from the far end.
        let maze = Maze::parse("S...G\n").unwrap();
        let cfg = Config {
            episodes: 1,
            max_steps_per_episode: 3,
            ..Config::default()
        };
        let t = train(&maze, &cfg, &ReferenceRewards::default()).unwrap();
        assert_eq!(t.episodes[0].end, EpisodeEnd::Truncated);
        assert_eq!(t.episodes[0].steps, 3);
        assert!(t.best_route.is_none());
    }
}
