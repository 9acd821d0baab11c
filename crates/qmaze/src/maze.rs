//! Grid mazes: the paper's built-in 9 x 9 maze and mazes read from text.

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Action, Error};

/// One grid cell, by column (x, to the right) and row (y, downwards).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    /// Column, 0 at the left edge.
    pub col: usize,
    /// Row, 0 at the top edge.
    pub row: usize,
}

impl Cell {
    /// The cell at column `col`, row `row`.
    pub const fn new(col: usize, row: usize) -> Self {
        Self { col, row }
    }

    /// Manhattan distance to `other`, in cells.
    pub fn manhattan(self, other: Cell) -> usize {
        self.col.abs_diff(other.col) + self.row.abs_diff(other.row)
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "(col {}, row {})", self.col, self.row)
    }
}

/// What a cell holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Tile {
    /// Open floor (the start and the goal are free cells too).
    Free,
    /// An obstacle.
    Wall,
}

/// A rectangular grid of free cells and walls with one start and one goal.
///
/// Invariant: the goal is reachable from the start through 4-connected free
/// cells (checked on construction, so never during training).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Maze {
    width: usize,
    height: usize,
    tiles: Vec<Tile>,
    start: Cell,
    goal: Cell,
}

/// The paper's maze (Sichkar's reference environment), as text.
pub const PAPER_MAZE: &str = "\
S#..#...#
......#..
#..#.....
..#..#.##
#..#.....
.....###.
.#...#G#.
...#.#.#.
#........
";

impl Maze {
    /// The most cells a maze may have (2^24, e.g. 4096 x 4096): the Q-table
    /// holds four f64 per cell, 512 MiB at this size.
    pub const MAX_CELLS: usize = 1 << 24;

    /// The number of cells of a `width` x `height` grid, if within [`Self::MAX_CELLS`].
    fn checked_cells(width: usize, height: usize) -> Result<usize, Error> {
        width
            .checked_mul(height)
            .filter(|&n| n <= Self::MAX_CELLS)
            .ok_or(Error::TooLarge {
                width,
                height,
                max_cells: Self::MAX_CELLS,
            })
    }

    /// The paper's 9 x 9 maze: start at cell (0, 0), goal at (6, 6), 22 walls.
    pub fn paper() -> Self {
        Self::parse(PAPER_MAZE).expect("the built-in maze is valid")
    }

    /// Builds a maze from its size, walls, start and goal; at most
    /// [`Self::MAX_CELLS`] cells.
    pub fn new(
        width: usize,
        height: usize,
        walls: &[Cell],
        start: Cell,
        goal: Cell,
    ) -> Result<Self, Error> {
        if width == 0 || height == 0 {
            return Err(Error::EmptyMaze);
        }
        let cells = Self::checked_cells(width, height)?;
        let check = |c: Cell| {
            if c.col >= width || c.row >= height {
                Err(Error::OutOfBounds {
                    line: c.row.saturating_add(1),
                    column: c.col.saturating_add(1),
                    width,
                    height,
                })
            } else {
                Ok(())
            }
        };
        check(start)?;
        check(goal)?;
        let mut tiles = vec![Tile::Free; cells];
        for &w in walls {
            check(w)?;
            tiles[w.row * width + w.col] = Tile::Wall;
        }
        for (c, what) in [(start, "start"), (goal, "goal")] {
            if tiles[c.row * width + c.col] == Tile::Wall {
                return Err(Error::OnWall {
                    line: c.row + 1,
                    column: c.col + 1,
                    what,
                });
            }
        }
        if start == goal {
            return Err(Error::StartIsGoal {
                line: start.row + 1,
                column: start.col + 1,
            });
        }
        let maze = Self {
            width,
            height,
            tiles,
            start,
            goal,
        };
        maze.check_reachable()?;
        Ok(maze)
    }

    /// Parses a maze: one text line per row, `S` start, `G` goal, `#` wall,
    /// `.` free. Trailing blank lines and `\r` line ends are ignored. At most
    /// [`Self::MAX_CELLS`] cells.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let mut lines: Vec<&str> = text.lines().map(|l| l.trim_end_matches('\r')).collect();
        while lines.last().is_some_and(|l| l.trim().is_empty()) {
            lines.pop();
        }
        if lines.is_empty() {
            return Err(Error::EmptyMaze);
        }
        let width = lines[0].chars().count();
        if width == 0 {
            return Err(Error::EmptyMaze);
        }
        let mut tiles = Vec::with_capacity(Self::checked_cells(width, lines.len())?);
        let mut start: Option<Cell> = None;
        let mut goal: Option<Cell> = None;
        for (row, line) in lines.iter().enumerate() {
            let found = line.chars().count();
            if found != width {
                return Err(Error::RaggedRow {
                    line: row + 1,
                    expected: width,
                    found,
                });
            }
            for (col, ch) in line.chars().enumerate() {
                let here = Cell::new(col, row);
                let tile = match ch {
                    '.' => Tile::Free,
                    '#' => Tile::Wall,
                    'S' => {
                        if let Some(first) = start {
                            return Err(Error::TwoStarts {
                                line: row + 1,
                                column: col + 1,
                                first_line: first.row + 1,
                                first_column: first.col + 1,
                            });
                        }
                        start = Some(here);
                        Tile::Free
                    }
                    'G' => {
                        if let Some(first) = goal {
                            return Err(Error::TwoGoals {
                                line: row + 1,
                                column: col + 1,
                                first_line: first.row + 1,
                                first_column: first.col + 1,
                            });
                        }
                        goal = Some(here);
                        Tile::Free
                    }
                    other => {
                        return Err(Error::UnknownChar {
                            line: row + 1,
                            column: col + 1,
                            found: other,
                        });
                    }
                };
                tiles.push(tile);
            }
        }
        let start = start.ok_or(Error::NoStart)?;
        let goal = goal.ok_or(Error::NoGoal)?;
        let maze = Self {
            width,
            height: lines.len(),
            tiles,
            start,
            goal,
        };
        maze.check_reachable()?;
        Ok(maze)
    }

    /// Reads and parses a maze file (see [`Maze::parse`]).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text)
    }

    fn check_reachable(&self) -> Result<(), Error> {
        if crate::bfs::distances_from(self, self.start)[self.index(self.goal)].is_none() {
            return Err(Error::Unreachable {
                line: self.goal.row + 1,
                column: self.goal.col + 1,
                start_line: self.start.row + 1,
                start_column: self.start.col + 1,
            });
        }
        Ok(())
    }

    /// Width in cells (number of columns).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells (number of rows).
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of cells, free or not.
    pub fn cell_count(&self) -> usize {
        self.tiles.len()
    }

    /// The start cell.
    pub fn start(&self) -> Cell {
        self.start
    }

    /// The goal cell.
    pub fn goal(&self) -> Cell {
        self.goal
    }

    /// The tile at `cell`, or `None` outside the grid.
    pub fn tile(&self, cell: Cell) -> Option<Tile> {
        (cell.col < self.width && cell.row < self.height).then(|| self.tiles[self.index(cell)])
    }

    /// Whether `cell` is inside the grid and free.
    pub fn is_free(&self, cell: Cell) -> bool {
        self.tile(cell) == Some(Tile::Free)
    }

    /// All wall cells, row by row.
    pub fn walls(&self) -> impl Iterator<Item = Cell> + '_ {
        self.tiles
            .iter()
            .enumerate()
            .filter(|(_, t)| **t == Tile::Wall)
            .map(|(i, _)| self.cell(i))
    }

    /// The state index of `cell` (row-major), as used by the Q-table.
    pub fn index(&self, cell: Cell) -> usize {
        cell.row * self.width + cell.col
    }

    /// The cell of state index `index` (row-major).
    pub fn cell(&self, index: usize) -> Cell {
        Cell::new(index % self.width, index / self.width)
    }

    /// The cell reached from `cell` by `action`, or `None` when the move
    /// would leave the grid (the reference environment then stays put).
    pub fn neighbour(&self, cell: Cell, action: Action) -> Option<Cell> {
        let (dc, dr) = action.delta();
        let col = cell.col.checked_add_signed(dc)?;
        let row = cell.row.checked_add_signed(dr)?;
        (col < self.width && row < self.height).then_some(Cell::new(col, row))
    }
}

impl fmt::Display for Maze {
    /// The maze in the text format that [`Maze::parse`] reads.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for row in 0..self.height {
            for col in 0..self.width {
                let c = Cell::new(col, row);
                let ch = if c == self.start {
                    'S'
                } else if c == self.goal {
                    'G'
                } else if self.tiles[self.index(c)] == Tile::Wall {
                    '#'
                } else {
                    '.'
                };
                write!(f, "{ch}")?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_maze_matches_the_reference_obstacle_list() {
        // (column, row) pairs as listed for the reference environment.
        let listed = [
            (3, 4),
            (0, 2),
            (1, 0),
            (3, 2),
            (4, 0),
            (5, 3),
            (7, 3),
            (6, 1),
            (5, 5),
            (6, 5),
            (5, 6),
            (5, 7),
            (0, 8),
            (3, 7),
            (0, 4),
            (8, 0),
            (7, 7),
            (1, 6),
            (8, 3),
            (7, 6),
            (7, 5),
            (2, 3),
        ];
        let maze = Maze::paper();
        let mut walls: Vec<Cell> = maze.walls().collect();
        let mut expected: Vec<Cell> = listed.iter().map(|&(c, r)| Cell::new(c, r)).collect();
        walls.sort();
        expected.sort();
        assert_eq!(walls, expected);
        assert_eq!(maze.start(), Cell::new(0, 0));
        assert_eq!(maze.goal(), Cell::new(6, 6));
        assert_eq!((maze.width(), maze.height()), (9, 9));
    }

    #[test]
    fn display_round_trips() {
        let maze = Maze::paper();
        assert_eq!(maze.to_string(), PAPER_MAZE);
        assert_eq!(Maze::parse(&maze.to_string()).unwrap(), maze);
    }

    /// Parse errors name the place in the text, 1-based as an editor
    /// shows it (line 1 is the first line).
    #[test]
    fn parse_errors_name_lines_and_columns_from_one() {
        assert_eq!(
            Maze::parse("S..\n.G\n").unwrap_err().to_string(),
            "line 2: row has 2 cells, expected 3 like line 1"
        );
        assert!(matches!(
            Maze::parse("S..\n.GS\n"),
            Err(Error::TwoStarts {
                line: 2,
                column: 3,
                first_line: 1,
                first_column: 1
            })
        ));
        assert!(matches!(
            Maze::parse(".G.\nS.G\n"),
            Err(Error::TwoGoals {
                line: 2,
                column: 3,
                first_line: 1,
                first_column: 2
            })
        ));
        assert!(matches!(
            Maze::parse("S.\n.x\nG.\n"),
            Err(Error::UnknownChar {
                line: 2,
                column: 2,
                found: 'x'
            })
        ));
        assert!(matches!(
            Maze::parse("#..\n.S#\n.#G\n"),
            Err(Error::Unreachable {
                line: 3,
                column: 3,
                start_line: 2,
                start_column: 2
            })
        ));
    }

    /// Outside the grid in either direction there is no tile, even where
    /// the row-major index would land on another cell.
    #[test]
    fn no_tile_outside_the_grid() {
        let maze = Maze::parse("S..\n..G\n").unwrap();
        assert_eq!(maze.tile(Cell::new(2, 1)), Some(Tile::Free));
        assert_eq!(maze.tile(Cell::new(3, 0)), None);
        assert_eq!(maze.tile(Cell::new(0, 2)), None);
        assert!(!maze.is_free(Cell::new(3, 0)));
    }

    #[test]
    fn cells_print_as_column_and_row() {
        assert_eq!(Cell::new(3, 7).to_string(), "(col 3, row 7)");
    }

    #[test]
    fn crlf_and_trailing_blank_lines_are_accepted() {
        let maze = Maze::parse("S.#\r\n..G\r\n\r\n\n").unwrap();
        assert_eq!(maze.height(), 2);
        assert_eq!(maze.goal(), Cell::new(2, 1));
    }

    #[test]
    fn new_rejects_bad_cells() {
        let s = Cell::new(0, 0);
        assert!(matches!(
            Maze::new(3, 3, &[], s, Cell::new(3, 0)),
            Err(Error::OutOfBounds { column: 4, .. })
        ));
        assert!(matches!(
            Maze::new(3, 3, &[s], s, Cell::new(2, 2)),
            Err(Error::OnWall { what: "start", .. })
        ));
        assert!(matches!(
            Maze::new(3, 3, &[], s, s),
            Err(Error::StartIsGoal { .. })
        ));
        assert!(matches!(
            Maze::new(
                3,
                3,
                &[Cell::new(1, 0), Cell::new(0, 1)],
                s,
                Cell::new(2, 2)
            ),
            Err(Error::Unreachable {
                line: 3,
                column: 3,
                ..
            })
        ));
        assert!(Maze::new(3, 3, &[Cell::new(1, 0)], s, Cell::new(2, 2)).is_ok());
    }

    #[test]
    fn huge_sizes_are_too_large_not_a_panic() {
        // width * height wrapped (a panic in debug, a short Vec and an index panic in release).
        let s = Cell::new(0, 0);
        let g = Cell::new(1, 0);
        for (w, h) in [
            (usize::MAX, 2),
            (1 << 40, 1 << 40),
            (Maze::MAX_CELLS + 1, 1),
        ] {
            assert!(
                matches!(Maze::new(w, h, &[], s, g), Err(Error::TooLarge { width, height, .. }) if (width, height) == (w, h)),
                "{w} x {h}"
            );
        }
        let edge = Cell::new(usize::MAX, usize::MAX);
        assert!(matches!(
            Maze::new(3, 3, &[edge], s, g),
            Err(Error::OutOfBounds {
                line: usize::MAX,
                ..
            })
        ));
        assert!(Maze::new(Maze::MAX_CELLS, 1, &[], s, g).is_ok());
    }

    #[test]
    fn parse_checks_the_size_before_allocating() {
        // A long first row and many rows would have reserved width * rows cells.
        let text = format!("S{}G\n{}", ".".repeat(1 << 16), "x\n".repeat(1 << 10));
        assert!(matches!(Maze::parse(&text), Err(Error::TooLarge { .. })));
    }
}
