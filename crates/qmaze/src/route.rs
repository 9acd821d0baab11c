//! Routes through a maze, in cells, pixels, metres and headings.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::{Action, Cell, Error, Geometry, Maze};

/// A walk through the maze: a sequence of cells, each one move from the
/// previous. Routes built by this crate start at the start and end at the
/// goal; a route recorded in training may revisit cells.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize)]
pub struct Route {
    cells: Vec<Cell>,
}

/// A straight run of a route at one heading, for the locomotion model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeadingSegment {
    /// Direction of travel, yaw in the world frame (from +x, counter-clockwise).
    pub heading_rad: f64,
    /// Change of heading from the previous segment, in (-pi, pi]; 0 for the
    /// first segment (the robot is expected to face `heading_rad` first).
    pub turn_rad: f64,
    /// Length of the run, metres.
    pub length_m: f64,
    /// Number of cell moves in the run.
    pub moves: usize,
    /// Where the run begins (a cell centre), world metres.
    pub start_m: [f64; 2],
    /// Where the run ends (a cell centre), world metres.
    pub end_m: [f64; 2],
}

impl Route {
    /// Checks `cells` against `maze`: free, 4-connected, start to goal.
    pub fn new(maze: &Maze, cells: Vec<Cell>) -> Result<Self, Error> {
        let route = Self { cells };
        route.validate(maze)?;
        Ok(route)
    }

    pub(crate) fn from_cells_unchecked(cells: Vec<Cell>) -> Self {
        Self { cells }
    }

    /// Checks that this is a route of free, 4-connected cells from the
    /// maze's start to its goal.
    pub fn validate(&self, maze: &Maze) -> Result<(), Error> {
        let first = *self.cells.first().ok_or(Error::EmptyRoute)?;
        if first != maze.start() {
            return Err(Error::RouteNotAtStart(first));
        }
        let last = *self.cells.last().expect("non-empty");
        if last != maze.goal() {
            return Err(Error::RouteNotAtGoal(last));
        }
        for (index, &cell) in self.cells.iter().enumerate() {
            if !maze.is_free(cell) {
                return Err(Error::RouteNotFree { index, cell });
            }
        }
        for (i, pair) in self.cells.windows(2).enumerate() {
            if pair[0].manhattan(pair[1]) != 1 {
                return Err(Error::RouteNotAdjacent {
                    index: i + 1,
                    from: pair[0],
                    to: pair[1],
                });
            }
        }
        Ok(())
    }

    /// The cells, start first.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// Number of moves (cells - 1).
    pub fn moves(&self) -> usize {
        self.cells.len().saturating_sub(1)
    }

    /// The move from each cell to the next.
    pub fn actions(&self) -> Vec<Action> {
        self.cells
            .windows(2)
            .map(|p| {
                Action::ALL
                    .into_iter()
                    .find(|a| {
                        let (dc, dr) = a.delta();
                        p[0].col.checked_add_signed(dc) == Some(p[1].col)
                            && p[0].row.checked_add_signed(dr) == Some(p[1].row)
                    })
                    .expect("consecutive route cells are 4-neighbours")
            })
            .collect()
    }

    /// The action taken from `cell` the first time the route leaves it.
    pub fn action_from(&self, cell: Cell) -> Option<Action> {
        let i = self.cells.iter().position(|&c| c == cell)?;
        (i + 1 < self.cells.len()).then(|| self.actions()[i])
    }

    /// The same walk with every detour that returns to an earlier cell cut
    /// out, so no cell appears twice.
    pub fn without_loops(&self) -> Route {
        let mut cells: Vec<Cell> = Vec::with_capacity(self.cells.len());
        for &c in &self.cells {
            if let Some(i) = cells.iter().position(|&k| k == c) {
                cells.truncate(i + 1);
            } else {
                cells.push(c);
            }
        }
        Route { cells }
    }

    /// The reference state coordinates (cell top-left corners, pixels, x
    /// right, y down).
    pub fn pixels(&self, geometry: &Geometry) -> Vec<[u64; 2]> {
        self.cells.iter().map(|&c| geometry.pixel(c)).collect()
    }

    /// Cell centres in the world frame (metres, x east, y north, origin at
    /// the start cell's centre): one waypoint per cell.
    pub fn waypoints_m(&self, maze: &Maze, geometry: &Geometry) -> Vec<[f64; 2]> {
        self.cells
            .iter()
            .map(|&c| geometry.world_from_cell(maze, c))
            .collect()
    }

    /// The route as straight runs: consecutive moves in the same direction
    /// are merged, so each segment is "turn by `turn_rad`, walk `length_m`".
    pub fn segments(&self, maze: &Maze, geometry: &Geometry) -> Vec<HeadingSegment> {
        let mut out: Vec<HeadingSegment> = Vec::new();
        let mut last_action: Option<Action> = None;
        for (i, action) in self.actions().into_iter().enumerate() {
            let to_m = geometry.world_from_cell(maze, self.cells[i + 1]);
            if last_action == Some(action) {
                let seg = out.last_mut().expect("a segment is open");
                seg.moves += 1;
                seg.length_m += geometry.cell_m;
                seg.end_m = to_m;
                continue;
            }
            let heading_rad = action.heading_rad();
            let turn_rad = out
                .last()
                .map_or(0.0, |prev| wrap_pi(heading_rad - prev.heading_rad));
            out.push(HeadingSegment {
                heading_rad,
                turn_rad,
                length_m: geometry.cell_m,
                moves: 1,
                start_m: geometry.world_from_cell(maze, self.cells[i]),
                end_m: to_m,
            });
            last_action = Some(action);
        }
        out
    }

    /// Total length walked, metres.
    pub fn length_m(&self, geometry: &Geometry) -> f64 {
        self.moves() as f64 * geometry.cell_m
    }
}

/// `angle_rad` wrapped to (-pi, pi].
fn wrap_pi(angle_rad: f64) -> f64 {
    let mut a = angle_rad.rem_euclid(2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(col: usize, row: usize) -> Cell {
        Cell::new(col, row)
    }

    #[test]
    fn segments_merge_straight_runs_and_turn_correctly() {
        let maze = Maze::parse("S..\n..G\n").unwrap();
        let g = Geometry::new(40, 1.0).unwrap();
        let route = Route::new(&maze, vec![c(0, 0), c(1, 0), c(2, 0), c(2, 1)]).unwrap();
        let segs = route.segments(&maze, &g);
        assert_eq!(segs.len(), 2);
        assert_eq!(segs[0].heading_rad, 0.0);
        assert_eq!(segs[0].moves, 2);
        assert_eq!(segs[0].length_m, 2.0);
        assert_eq!(segs[0].end_m, [2.0, 0.0]);
        // Going down the screen after going right is a right turn (-pi/2).
        assert!((segs[1].turn_rad + PI / 2.0).abs() < 1e-12);
        assert_eq!(segs[1].end_m, [2.0, -1.0]);
        assert_eq!(route.waypoints_m(&maze, &g).last(), Some(&[2.0, -1.0]));
        assert_eq!(route.pixels(&g)[3], [80, 40]);
    }

    #[test]
    fn validation_names_the_fault() {
        let maze = Maze::parse("S#.\n..G\n").unwrap();
        assert!(matches!(Route::new(&maze, vec![]), Err(Error::EmptyRoute)));
        assert!(matches!(
            Route::new(&maze, vec![c(0, 1)]),
            Err(Error::RouteNotAtStart(cell)) if cell == c(0, 1)
        ));
        assert!(matches!(
            Route::new(&maze, vec![c(0, 0), c(0, 1)]),
            Err(Error::RouteNotAtGoal(cell)) if cell == c(0, 1)
        ));
        assert!(matches!(
            Route::new(&maze, vec![c(0, 0), c(1, 0), c(2, 0), c(2, 1)]),
            Err(Error::RouteNotFree { index: 1, .. })
        ));
        assert!(matches!(
            Route::new(&maze, vec![c(0, 0), c(1, 1), c(2, 1)]),
            Err(Error::RouteNotAdjacent { index: 1, .. })
        ));
    }

    #[test]
    fn loops_are_cut() {
        let maze = Maze::parse("S..\n..G\n").unwrap();
        let walk = vec![c(0, 0), c(1, 0), c(1, 1), c(1, 0), c(2, 0), c(2, 1)];
        let route = Route::new(&maze, walk).unwrap();
        let short = route.without_loops();
        assert_eq!(short.cells(), &[c(0, 0), c(1, 0), c(2, 0), c(2, 1)]);
        assert!(short.validate(&maze).is_ok());
        // A reversal is a half turn.
        let segs = route.segments(&maze, &Geometry::default());
        assert!((segs[2].turn_rad - PI).abs() < 1e-12);
    }

    /// The route's first action from each of its cells, none from the goal
    /// (the walk ends there) or from a cell off the route; its length is its
    /// moves times the cell edge.
    #[test]
    fn actions_from_cells_and_the_length_walked() {
        let maze = Maze::parse("S..\n..G\n").unwrap();
        let route = Route::new(&maze, vec![c(0, 0), c(1, 0), c(2, 0), c(2, 1)]).unwrap();
        assert_eq!(route.action_from(c(0, 0)), Some(Action::Right));
        assert_eq!(route.action_from(c(2, 0)), Some(Action::Down));
        assert_eq!(route.action_from(c(2, 1)), None);
        assert_eq!(route.action_from(c(0, 1)), None);
        assert_eq!(route.length_m(&Geometry::new(40, 0.5).unwrap()), 1.5);
    }
}
