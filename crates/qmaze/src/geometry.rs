//! Pixel and metric coordinates of a maze, and its walls as rectangles.
//!
//! Two frames:
//!
//! - **pixels** (the reference environment's canvas): origin at the maze's
//!   top-left corner, x to the right, y down; a cell's state coordinate is
//!   its top-left corner, `(col * cell_px, row * cell_px)`.
//! - **world** (metres, for the locomotion model and the simulator): z up,
//!   x east (= pixel x, to the right), y north (= up on the screen, against
//!   pixel y), origin at the centre of the start cell. A pixel point `p` maps
//!   to `x = (p.x - c.x) * s`, `y = -(p.y - c.y) * s`, with `c` the start
//!   cell's centre in pixels and `s = cell_m / cell_px`. Headings are yaw
//!   angles about +z from +x, counter-clockwise positive: right 0, up
//!   +pi/2, left pi, down -pi/2.

use serde::{Deserialize, Serialize};

use crate::{Cell, Error, Maze};

/// Cell size on the reference canvas and on the floor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Cell edge on the canvas, in pixels (40 in the reference environment).
    pub cell_px: u32,
    /// Cell edge on the floor, in metres.
    pub cell_m: f64,
}

impl Default for Geometry {
    /// 40 px (the reference canvas) and 0.5 m (two body lengths of a
    /// PhantomX-class hexapod, room to turn inside a cell).
    fn default() -> Self {
        Self {
            cell_px: 40,
            cell_m: 0.5,
        }
    }
}

/// An axis-aligned rectangle on the floor in the world frame (metres), for
/// a collider: a cuboid with these half extents centred here.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallRect {
    /// The wall cell, or `None` for a boundary wall.
    pub cell: Option<Cell>,
    /// Centre (x east, y north), metres.
    pub center_m: [f64; 2],
    /// Half the extent along x and along y, metres.
    pub half_extents_m: [f64; 2],
}

impl WallRect {
    /// Corner with the smallest x and y, metres.
    pub fn min_m(&self) -> [f64; 2] {
        [
            self.center_m[0] - self.half_extents_m[0],
            self.center_m[1] - self.half_extents_m[1],
        ]
    }

    /// Corner with the largest x and y, metres.
    pub fn max_m(&self) -> [f64; 2] {
        [
            self.center_m[0] + self.half_extents_m[0],
            self.center_m[1] + self.half_extents_m[1],
        ]
    }

    /// Whether the world point `p_m` lies inside (or on the edge).
    pub fn contains_m(&self, p_m: [f64; 2]) -> bool {
        let (lo, hi) = (self.min_m(), self.max_m());
        (lo[0]..=hi[0]).contains(&p_m[0]) && (lo[1]..=hi[1]).contains(&p_m[1])
    }
}

impl Geometry {
    /// A geometry with the given cell sizes, checked.
    pub fn new(cell_px: u32, cell_m: f64) -> Result<Self, Error> {
        if cell_px == 0 {
            return Err(Error::ZeroCellPixels);
        }
        if !(cell_m.is_finite() && cell_m > 0.0) {
            return Err(Error::BadCellMetres(cell_m));
        }
        Ok(Self { cell_px, cell_m })
    }

    /// Metres per pixel.
    pub fn m_per_px(&self) -> f64 {
        self.cell_m / f64::from(self.cell_px)
    }

    /// The reference state coordinate of `cell`: its top-left corner in
    /// pixels, `[x, y]`.
    pub fn pixel(&self, cell: Cell) -> [u64; 2] {
        let px = u64::from(self.cell_px);
        [cell.col as u64 * px, cell.row as u64 * px]
    }

    /// The cell whose top-left corner is the state coordinate `[x, y]` px,
    /// or `None` if it is not on a cell corner.
    pub fn cell_at_pixel(&self, xy_px: [u64; 2]) -> Option<Cell> {
        let px = u64::from(self.cell_px);
        (xy_px[0].is_multiple_of(px) && xy_px[1].is_multiple_of(px))
            .then(|| Cell::new((xy_px[0] / px) as usize, (xy_px[1] / px) as usize))
    }

    /// World point (metres) of the pixel point `p_px` (x right, y down).
    pub fn world_from_pixel(&self, maze: &Maze, p_px: [f64; 2]) -> [f64; 2] {
        let half = f64::from(self.cell_px) / 2.0;
        let start = self.pixel(maze.start());
        let c = [start[0] as f64 + half, start[1] as f64 + half];
        let s = self.m_per_px();
        [(p_px[0] - c[0]) * s, -(p_px[1] - c[1]) * s]
    }

    /// Pixel point (x right, y down) of the world point `p_m`.
    pub fn pixel_from_world(&self, maze: &Maze, p_m: [f64; 2]) -> [f64; 2] {
        let half = f64::from(self.cell_px) / 2.0;
        let start = self.pixel(maze.start());
        let s = self.m_per_px();
        [
            p_m[0] / s + start[0] as f64 + half,
            -p_m[1] / s + start[1] as f64 + half,
        ]
    }

    /// Centre of `cell` in the world frame, metres.
    pub fn world_from_cell(&self, maze: &Maze, cell: Cell) -> [f64; 2] {
        [
            (cell.col as f64 - maze.start().col as f64) * self.cell_m,
            -(cell.row as f64 - maze.start().row as f64) * self.cell_m,
        ]
    }

    /// The cell containing the world point `p_m`, if inside the grid.
    pub fn cell_from_world(&self, maze: &Maze, p_m: [f64; 2]) -> Option<Cell> {
        let col = (p_m[0] / self.cell_m + 0.5).floor() + maze.start().col as f64;
        let row = (-p_m[1] / self.cell_m + 0.5).floor() + maze.start().row as f64;
        let inside =
            col >= 0.0 && row >= 0.0 && col < maze.width() as f64 && row < maze.height() as f64;
        inside.then(|| Cell::new(col as usize, row as usize))
    }

    /// The rectangle covered by `cell` on the floor.
    pub fn cell_rect(&self, maze: &Maze, cell: Cell) -> WallRect {
        let h = self.cell_m / 2.0;
        WallRect {
            cell: Some(cell),
            center_m: self.world_from_cell(maze, cell),
            half_extents_m: [h, h],
        }
    }

    /// One rectangle per wall cell, row by row.
    pub fn wall_rects(&self, maze: &Maze) -> Vec<WallRect> {
        maze.walls().map(|c| self.cell_rect(maze, c)).collect()
    }

    /// Four rectangles of thickness `thickness_m` just outside the grid
    /// (north, south, west, east), so that a simulated robot cannot leave it
    /// (the reference environment's border). The corners are covered.
    pub fn boundary_rects(&self, maze: &Maze, thickness_m: f64) -> Vec<WallRect> {
        let (lo, hi) = self.bounds_m(maze);
        let t = thickness_m;
        let cx = (lo[0] + hi[0]) / 2.0;
        let cy = (lo[1] + hi[1]) / 2.0;
        let hx = (hi[0] - lo[0]) / 2.0 + t;
        let hy = (hi[1] - lo[1]) / 2.0 + t;
        let rect = |center_m, half_extents_m| WallRect {
            cell: None,
            center_m,
            half_extents_m,
        };
        vec![
            rect([cx, hi[1] + t / 2.0], [hx, t / 2.0]),
            rect([cx, lo[1] - t / 2.0], [hx, t / 2.0]),
            rect([lo[0] - t / 2.0, cy], [t / 2.0, hy]),
            rect([hi[0] + t / 2.0, cy], [t / 2.0, hy]),
        ]
    }

    /// The grid's floor area: (min corner, max corner) in metres.
    pub fn bounds_m(&self, maze: &Maze) -> ([f64; 2], [f64; 2]) {
        let h = self.cell_m / 2.0;
        let top_left = self.world_from_cell(maze, Cell::new(0, 0));
        let bottom_right =
            self.world_from_cell(maze, Cell::new(maze.width() - 1, maze.height() - 1));
        (
            [top_left[0] - h, bottom_right[1] - h],
            [bottom_right[0] + h, top_left[1] + h],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_centre_is_the_world_origin_and_axes_point_east_north() {
        let maze = Maze::paper();
        let g = Geometry::default();
        assert_eq!(g.world_from_cell(&maze, maze.start()), [0.0, 0.0]);
        // One cell right is +x, one cell down is -y.
        assert_eq!(g.world_from_cell(&maze, Cell::new(1, 0)), [0.5, 0.0]);
        assert_eq!(g.world_from_cell(&maze, Cell::new(0, 1)), [0.0, -0.5]);
        // Pixel centre of the start cell (20, 20) is the origin.
        assert_eq!(g.world_from_pixel(&maze, [20.0, 20.0]), [0.0, 0.0]);
        assert_eq!(g.pixel_from_world(&maze, [0.5, -1.0]), [60.0, 100.0]);
        assert_eq!(
            g.cell_from_world(&maze, [0.74, -0.26]),
            Some(Cell::new(1, 1))
        );
        assert_eq!(g.cell_from_world(&maze, [-0.3, 0.0]), None);
    }

    /// With the start away from the grid's corner (column 2, row 1), the
    /// world origin is still the start's centre: every conversion is
    /// checked against values worked out by hand (40 px and 0.5 m a cell,
    /// 0.0125 m a pixel; the start's centre is pixel (100, 60)).
    #[test]
    fn conversions_are_relative_to_an_inner_start() {
        let maze = Maze::parse("....\n..S.\n...G\n").unwrap();
        assert_eq!(maze.start(), Cell::new(2, 1));
        let g = Geometry::default();
        assert_eq!(g.world_from_cell(&maze, Cell::new(2, 1)), [0.0, 0.0]);
        assert_eq!(g.world_from_cell(&maze, Cell::new(0, 0)), [-1.0, 0.5]);
        assert_eq!(g.world_from_cell(&maze, Cell::new(3, 2)), [0.5, -0.5]);
        assert_eq!(g.world_from_pixel(&maze, [100.0, 60.0]), [0.0, 0.0]);
        assert_eq!(g.world_from_pixel(&maze, [20.0, 20.0]), [-1.0, 0.5]);
        assert_eq!(g.world_from_pixel(&maze, [140.0, 100.0]), [0.5, -0.5]);
        assert_eq!(g.pixel_from_world(&maze, [0.0, 0.0]), [100.0, 60.0]);
        assert_eq!(g.pixel_from_world(&maze, [-1.0, 0.5]), [20.0, 20.0]);
        assert_eq!(g.pixel_from_world(&maze, [0.5, -0.5]), [140.0, 100.0]);
        assert_eq!(g.cell_from_world(&maze, [0.0, 0.0]), Some(Cell::new(2, 1)));
        assert_eq!(g.cell_from_world(&maze, [-0.9, 0.6]), Some(Cell::new(0, 0)));
        assert_eq!(g.cell_from_world(&maze, [0.7, -0.3]), Some(Cell::new(3, 2)));
        assert_eq!(g.cell_from_world(&maze, [-1.3, 0.0]), None);
        assert_eq!(g.cell_from_world(&maze, [1.3, 0.0]), None);
        // Just past the last column (4) and the last row (3).
        assert_eq!(g.cell_from_world(&maze, [0.74, 0.0]), Some(Cell::new(3, 1)));
        assert_eq!(g.cell_from_world(&maze, [1.0, 0.0]), None);
        assert_eq!(
            g.cell_from_world(&maze, [0.0, -0.74]),
            Some(Cell::new(2, 2))
        );
        assert_eq!(g.cell_from_world(&maze, [0.0, -1.0]), None);
        assert_eq!(g.cell_from_world(&maze, [0.0, 0.8]), None);
        assert_eq!(g.cell_from_world(&maze, [0.0, -0.8]), None);
        assert_eq!(g.cell_at_pixel([80, 40]), Some(Cell::new(2, 1)));
        assert_eq!(g.cell_at_pixel([120, 80]), Some(Cell::new(3, 2)));
    }

    /// The border around the 4 x 3 grid of the inner-start maze (0.5 m
    /// cells): the floor spans x -1.25..0.75, y -0.75..0.75 m; 0.1 m thick
    /// walls just outside it, the north and south ones covering the corners.
    #[test]
    fn boundary_walls_sit_just_outside_the_grid() {
        let maze = Maze::parse("....\n..S.\n...G\n").unwrap();
        let g = Geometry::default();
        assert_eq!(g.bounds_m(&maze), ([-1.25, -0.75], [0.75, 0.75]));
        let r = g.boundary_rects(&maze, 0.1);
        let want = [
            ([-0.25, 0.8], [1.1, 0.05]),
            ([-0.25, -0.8], [1.1, 0.05]),
            ([-1.3, 0.0], [0.05, 0.85]),
            ([0.8, 0.0], [0.05, 0.85]),
        ];
        assert_eq!(r.len(), 4);
        for (rect, (c, h)) in r.iter().zip(want) {
            assert_eq!(rect.cell, None);
            for k in 0..2 {
                assert!((rect.center_m[k] - c[k]).abs() < 1e-12, "{rect:?} vs {c:?}");
                assert!(
                    (rect.half_extents_m[k] - h[k]).abs() < 1e-12,
                    "{rect:?} vs {h:?}"
                );
            }
        }
    }

    /// On a tall maze whose floor is far off the origin the side walls stay
    /// centred on the floor (its middle is -2.5 m here).
    #[test]
    fn side_walls_are_centred_on_a_floor_off_the_origin() {
        let maze = Maze::parse("S\n.\n.\n.\n.\nG\n").unwrap();
        let g = Geometry::new(40, 1.0).unwrap();
        let (lo, hi) = g.bounds_m(&maze);
        let middle = (lo[1] + hi[1]) / 2.0;
        assert!(middle.abs() > 2.0, "{lo:?} {hi:?}");
        let r = g.boundary_rects(&maze, 0.2);
        for side in &r[2..] {
            assert!((side.center_m[1] - middle).abs() < 1e-12, "{side:?}");
            assert!((side.half_extents_m[1] - 3.2).abs() < 1e-12, "{side:?}");
        }
    }

    /// The reference environment's state is a cell's top-left corner in
    /// pixels, 40 px a cell (its canvas): corners map back to their cell,
    /// points off a corner (in either coordinate) to none.
    #[test]
    fn state_pixels_map_back_to_their_cell() {
        let g = Geometry::default();
        for cell in [Cell::new(0, 0), Cell::new(3, 1), Cell::new(5, 4)] {
            assert_eq!(g.cell_at_pixel(g.pixel(cell)), Some(cell));
        }
        assert_eq!(g.pixel(Cell::new(3, 1)), [120, 40]);
        assert_eq!(g.cell_at_pixel([120, 40]), Some(Cell::new(3, 1)));
        assert_eq!(g.cell_at_pixel([121, 40]), None);
        assert_eq!(g.cell_at_pixel([120, 41]), None);
        assert_eq!(g.cell_at_pixel([121, 41]), None);
    }

    #[test]
    fn walls_and_boundary_cover_what_they_should() {
        let maze = Maze::paper();
        let g = Geometry::new(40, 0.3).unwrap();
        let rects = g.wall_rects(&maze);
        assert_eq!(rects.len(), 22);
        for r in &rects {
            let cell = r.cell.unwrap();
            assert!(!maze.is_free(cell));
            assert_eq!(g.cell_from_world(&maze, r.center_m), Some(cell));
        }
        let (lo, hi) = g.bounds_m(&maze);
        assert!((hi[0] - lo[0] - 2.7).abs() < 1e-12);
        assert!((hi[1] - lo[1] - 2.7).abs() < 1e-12);
        let boundary = g.boundary_rects(&maze, 0.1);
        // Points just outside each side, and the corners, are covered.
        for p in [
            [0.0, hi[1] + 0.05],
            [0.0, lo[1] - 0.05],
            [lo[0] - 0.05, -1.0],
            [hi[0] + 0.05, -1.0],
            [lo[0] - 0.05, hi[1] + 0.05],
            [hi[0] + 0.05, lo[1] - 0.05],
        ] {
            assert!(boundary.iter().any(|r| r.contains_m(p)), "{p:?}");
        }
        // Nothing inside the grid is covered by the boundary.
        assert!(!boundary.iter().any(|r| r.contains_m([0.0, -0.1])));
    }

    #[test]
    fn bad_sizes_are_rejected() {
        assert!(matches!(Geometry::new(0, 1.0), Err(Error::ZeroCellPixels)));
        assert!(matches!(
            Geometry::new(40, f64::NAN),
            Err(Error::BadCellMetres(_))
        ));
        assert!(Geometry::new(40, -1.0).is_err());
    }
}
