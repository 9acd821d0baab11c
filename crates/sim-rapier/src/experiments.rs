//! The paper's two experiments in physics.
//!
//! - Experiment 1 (escape): a stationary toad; each iteration the stimulus angle is
//!   computed from the robot's and the toad's poses, the spiking escape network gives
//!   the turn, and the robot turns on the spot and runs for one time step while
//!   gait-core drives its legs (snn's [`run_escape`] loop with a physical body).
//! - Experiment 2 (maze): the maze's walls as colliders, the Q-learning route as
//!   waypoints, and a waypoint follower that walks from start to goal.

use gait_core::BodyCommand;
use serde::Serialize;
use snn::escape::{EscapeBody, EscapeLoopConfig, EscapeTrace, Pose2, TurnPolicy, run_escape};

use crate::SimError;
use crate::metrics::wrap_rad;
use crate::sim::WallBox;
use crate::walker::Walker;

/// How the robot turns and walks when following headings and waypoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerConfig {
    /// Forward speed when walking, m/s.
    pub speed_m_s: f32,
    /// Largest yaw rate used when turning, rad/s.
    pub max_yaw_rate_rad_s: f32,
    /// Heading gain: yaw rate per radian of heading error, 1/s.
    pub heading_gain: f32,
    /// A heading error above this turns on the spot before walking, radians.
    pub turn_in_place_rad: f32,
    /// Heading error accepted at the end of a turn, radians.
    pub heading_tolerance_rad: f32,
    /// Distance at which a waypoint counts as reached, metres.
    pub reach_tolerance_m: f32,
    /// Longest turn on the spot before giving up, seconds.
    pub max_turn_s: f64,
}

impl Default for FollowerConfig {
    fn default() -> Self {
        Self {
            speed_m_s: 0.15,
            max_yaw_rate_rad_s: 0.5,
            heading_gain: 2.5,
            turn_in_place_rad: 0.35,
            heading_tolerance_rad: 0.05,
            reach_tolerance_m: 0.05,
            max_turn_s: 10.0,
        }
    }
}

fn yaw_of(w: &Walker) -> f64 {
    w.sim().body_state().roll_pitch_yaw_rad[2] as f64
}

fn xy_of(w: &Walker) -> [f64; 2] {
    let p = w.sim().body_state().position_m;
    [p[0] as f64, p[1] as f64]
}

/// Turns on the spot until the heading is within tolerance of `heading_rad`.
pub fn turn_to(w: &mut Walker, f: &FollowerConfig, heading_rad: f64) -> Result<(), SimError> {
    if !heading_rad.is_finite() {
        return Err(SimError::NonFiniteCommand {
            field: "heading_rad",
            value: heading_rad,
        });
    }
    let ticks = (f.max_turn_s / w.control_dt_s() as f64).ceil() as u64;
    for _ in 0..ticks {
        let err = wrap_rad(heading_rad - yaw_of(w)) as f32;
        if err.abs() < f.heading_tolerance_rad {
            return Ok(());
        }
        let rate = (f.heading_gain * err).clamp(-f.max_yaw_rate_rad_s, f.max_yaw_rate_rad_s);
        w.tick(BodyCommand {
            vx_m_s: 0.0,
            vy_m_s: 0.0,
            yaw_rate_rad_s: rate,
        })?;
    }
    Ok(())
}

/// Walks forward for `seconds`, holding `heading_rad`.
pub fn walk_heading(
    w: &mut Walker,
    f: &FollowerConfig,
    heading_rad: f64,
    seconds: f64,
) -> Result<(), SimError> {
    let ticks = (seconds / w.control_dt_s() as f64).round() as u64;
    for _ in 0..ticks {
        let err = wrap_rad(heading_rad - yaw_of(w)) as f32;
        let rate = (f.heading_gain * err).clamp(-f.max_yaw_rate_rad_s, f.max_yaw_rate_rad_s);
        w.tick(BodyCommand {
            vx_m_s: f.speed_m_s,
            vy_m_s: 0.0,
            yaw_rate_rad_s: rate,
        })?;
    }
    Ok(())
}

/// The physical robot as snn's escape body.
pub struct PhysicalEscapeBody<'a> {
    /// The robot.
    pub walker: &'a mut Walker,
    /// How it turns and walks.
    pub follower: FollowerConfig,
}

impl EscapeBody for PhysicalEscapeBody<'_> {
    type Error = SimError;

    fn position_m(&self) -> [f64; 2] {
        xy_of(self.walker)
    }

    fn heading_rad(&self) -> f64 {
        yaw_of(self.walker)
    }

    fn turn_and_move(&mut self, heading_rad: f64, step_s: f64) -> Result<Pose2, SimError> {
        turn_to(self.walker, &self.follower, heading_rad)?;
        walk_heading(self.walker, &self.follower, heading_rad, step_s)?;
        let [x_m, y_m] = xy_of(self.walker);
        Ok(Pose2 {
            x_m,
            y_m,
            heading_rad: yaw_of(self.walker),
        })
    }
}

/// Experiment 1 in physics: runs snn's escape loop with the physical robot.
/// The robot starts at the origin facing +x; the toad sits at `toad_xy_m`.
pub fn run_escape_experiment<P: TurnPolicy + ?Sized>(
    walker: &mut Walker,
    policy: &mut P,
    toad_xy_m: [f64; 2],
    loop_config: &EscapeLoopConfig,
    follower: FollowerConfig,
) -> Result<EscapeTrace, SimError> {
    if let Some(log) = walker.log_mut() {
        log.set_toad(toad_xy_m);
    }
    let mut body = PhysicalEscapeBody { walker, follower };
    let trace = run_escape(&mut body, policy, toad_xy_m, loop_config).map_err(|e| match e {
        snn::escape::EscapeLoopError::Body { source, .. } => source,
        other => SimError::Escape(other.to_string()),
    })?;
    walker.recorder_mut().toad_distance_m = trace
        .iterations
        .iter()
        .map(|i| i.distance_after_m)
        .collect();
    Ok(trace)
}

/// The maze world: cell size scaled to the robot, walls as boxes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MazeWorld {
    /// Cell edge, metres (default 0.8 m: the robot's footprint is about 0.55 m across).
    pub cell_m: f64,
    /// Wall height, metres.
    pub wall_height_m: f64,
    /// Thickness of the outer boundary walls, metres.
    pub boundary_thickness_m: f64,
}

impl Default for MazeWorld {
    fn default() -> Self {
        Self {
            cell_m: 0.8,
            wall_height_m: 0.15,
            boundary_thickness_m: 0.1,
        }
    }
}

/// What the maze run produced.
#[derive(Debug, Clone, Serialize)]
pub struct MazeOutcome {
    /// The route's cell-centre waypoints, world metres.
    pub waypoints_m: Vec<[f64; 2]>,
    /// The corners the follower steered to (straight runs merged), world metres.
    pub corners_m: Vec<[f64; 2]>,
    /// Number of moves of the route.
    pub moves: usize,
    /// Whether the goal was reached.
    pub reached_goal: bool,
    /// Simulated time at the goal, seconds.
    pub time_to_goal_s: Option<f64>,
    /// Control ticks with a robot-wall contact.
    pub wall_contact_ticks: u64,
    /// The robot's path, sampled every control tick, world metres.
    pub path_m: Vec<[f64; 2]>,
}

/// Converts qmaze's wall rectangles into wall boxes standing on the ground.
pub fn wall_boxes(rects: &[qmaze::WallRect], height_m: f64) -> Vec<WallBox> {
    rects
        .iter()
        .map(|r| WallBox {
            center_m: [
                r.center_m[0] as f32,
                r.center_m[1] as f32,
                (height_m / 2.0) as f32,
            ],
            half_extents_m: [
                r.half_extents_m[0] as f32,
                r.half_extents_m[1] as f32,
                (height_m / 2.0) as f32,
            ],
        })
        .collect()
}

/// Checks that every waypoint is finite and not inside (or too close to) a wall.
pub fn check_waypoints(
    waypoints_m: &[[f64; 2]],
    walls: &[WallBox],
    clearance_m: f64,
) -> Result<(), SimError> {
    for (index, p) in waypoints_m.iter().enumerate() {
        let bad = |why: String| SimError::UnreachableWaypoint {
            index,
            x_m: p[0],
            y_m: p[1],
            why,
        };
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(bad("not finite".into()));
        }
        for w in walls {
            let dx = ((p[0] - w.center_m[0] as f64).abs() - w.half_extents_m[0] as f64).max(0.0);
            let dy = ((p[1] - w.center_m[1] as f64).abs() - w.half_extents_m[1] as f64).max(0.0);
            let d = (dx * dx + dy * dy).sqrt();
            if d < clearance_m {
                return Err(bad(format!(
                    "{d:.3} m from the wall at ({:.2}, {:.2}), the robot needs {clearance_m:.2} m",
                    w.center_m[0], w.center_m[1]
                )));
            }
        }
    }
    Ok(())
}

/// Walks through `waypoints_m` in order: turn on the spot toward the next one when the
/// heading error is large, else walk toward it steering by heading. A waypoint not reached
/// within a generous time budget is an [`SimError::UnreachableWaypoint`].
pub fn follow_waypoints(
    w: &mut Walker,
    f: &FollowerConfig,
    waypoints_m: &[[f64; 2]],
) -> Result<(), SimError> {
    for (index, target) in waypoints_m.iter().enumerate() {
        let start = xy_of(w);
        let dist0 = ((target[0] - start[0]).powi(2) + (target[1] - start[1]).powi(2)).sqrt();
        let budget_s = 3.0 * dist0 / f.speed_m_s as f64 + 2.0 * f.max_turn_s;
        let ticks = (budget_s / w.control_dt_s() as f64).ceil() as u64;
        let mut reached = false;
        for _ in 0..ticks {
            let p = xy_of(w);
            let (dx, dy) = (target[0] - p[0], target[1] - p[1]);
            let dist = (dx * dx + dy * dy).sqrt();
            if dist < f.reach_tolerance_m as f64 {
                reached = true;
                break;
            }
            let err = wrap_rad(dy.atan2(dx) - yaw_of(w)) as f32;
            let rate = (f.heading_gain * err).clamp(-f.max_yaw_rate_rad_s, f.max_yaw_rate_rad_s);
            // Slow down near the waypoint so it is not overshot; turn on the spot when far off heading.
            let vx = if err.abs() > f.turn_in_place_rad {
                0.0
            } else {
                f.speed_m_s.min(0.03 + 1.5 * dist as f32)
            };
            w.tick(BodyCommand {
                vx_m_s: vx,
                vy_m_s: 0.0,
                yaw_rate_rad_s: rate,
            })?;
        }
        if !reached {
            return Err(SimError::UnreachableWaypoint {
                index,
                x_m: target[0],
                y_m: target[1],
                why: format!("not reached within {budget_s:.0} s"),
            });
        }
    }
    Ok(())
}

/// Experiment 2 in physics: adds the maze's walls, converts the route to waypoints
/// and walks it. The robot must start at the start cell's centre (the world origin).
pub fn run_maze_experiment(
    w: &mut Walker,
    maze: &qmaze::Maze,
    route: &qmaze::Route,
    world: &MazeWorld,
    follower: &FollowerConfig,
) -> Result<MazeOutcome, SimError> {
    let geom = qmaze::Geometry::new(40, world.cell_m).map_err(|e| SimError::Maze(e.to_string()))?;
    let mut rects = geom.wall_rects(maze);
    rects.extend(geom.boundary_rects(maze, world.boundary_thickness_m));
    let walls = wall_boxes(&rects, world.wall_height_m);
    for wall in &walls {
        w.sim_mut().add_wall(*wall)?;
    }
    let waypoints_m = route.waypoints_m(maze, &geom);
    // Clearance: the robot's footprint radius must fit beside every waypoint.
    check_waypoints(&waypoints_m, &walls, 0.3)?;
    let mut corners_m: Vec<[f64; 2]> = route
        .segments(maze, &geom)
        .iter()
        .map(|s| s.end_m)
        .collect();
    if corners_m.is_empty() {
        corners_m = waypoints_m.clone();
    }
    if let Some(log) = w.log_mut() {
        log.set_walls(&walls);
        log.set_route(&waypoints_m);
    }
    let first = w.recorder().samples().len();
    let result = follow_waypoints(w, follower, &corners_m);
    let reached_goal = result.is_ok();
    if reached_goal {
        let t = w.sim().time_s();
        w.recorder_mut().time_to_goal_s = Some(t);
    }
    let path_m = w.recorder().samples()[first..]
        .iter()
        .map(|s| [s.body.position_m[0] as f64, s.body.position_m[1] as f64])
        .collect();
    result?;
    Ok(MazeOutcome {
        waypoints_m,
        corners_m,
        moves: route.moves(),
        reached_goal,
        time_to_goal_s: w.recorder().time_to_goal_s,
        wall_contact_ticks: w.recorder().wall_contact_ticks,
        path_m,
    })
}
