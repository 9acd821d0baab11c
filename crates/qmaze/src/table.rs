//! The Q-table printed like the paper's Table 1.

use std::fmt;

use crate::{Action, Geometry, QTable, Route};

/// Table 1 of the paper: one row per state on a route (pixel coordinates,
/// then the values of Up, Down, Right, Left), the action the route takes
/// marked with `*`. Build with [`Table1::new`], print with `Display`.
#[derive(Debug, Clone, Copy)]
pub struct Table1<'a> {
    q: &'a QTable,
    route: &'a Route,
    geometry: &'a Geometry,
}

impl<'a> Table1<'a> {
    /// The table of `q` for the states on `route` (each state once, in route
    /// order, the goal left out as in the paper).
    pub fn new(q: &'a QTable, route: &'a Route, geometry: &'a Geometry) -> Self {
        Self { q, route, geometry }
    }

    /// Rows as (pixel coordinates, four values, the route's action there).
    pub fn rows(&self) -> Vec<([u64; 2], [f64; 4], Action)> {
        let mut seen = std::collections::HashSet::new();
        let cells = self.route.cells();
        let actions = self.route.actions();
        cells
            .iter()
            .zip(actions)
            .filter(|(c, _)| seen.insert(**c))
            .map(|(&c, a)| (self.geometry.pixel(c), self.q.row(c), a))
            .collect()
    }
}

impl fmt::Display for Table1<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:<16}", "Coordinates")?;
        for a in Action::ALL {
            write!(f, " {:>15}", a.name())?;
        }
        writeln!(f)?;
        for (px, values, chosen) in self.rows() {
            write!(
                f,
                "{:<16}",
                format!("({:.1}, {:.1})", px[0] as f64, px[1] as f64)
            )?;
            for (a, v) in Action::ALL.into_iter().zip(values) {
                let mark = if a == chosen { "*" } else { " " };
                write!(f, " {:>14}{mark}", sci(v))?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

/// `v` like C's `%e` (and the paper's table): six decimals, a signed
/// two-digit exponent, e.g. `1.677161e-11`, `-7.894016e-01`.
fn sci(v: f64) -> String {
    let s = format!("{v:.6e}");
    match s.split_once('e') {
        Some((mantissa, exp)) => {
            let (sign, digits) = match exp.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', exp),
            };
            format!("{mantissa}e{sign}{digits:0>2}")
        }
        None => s, // NaN or infinity
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Cell, Maze, bfs};

    #[test]
    fn numbers_are_printed_like_the_paper() {
        assert_eq!(sci(1.677161e-11), "1.677161e-11");
        assert_eq!(sci(-0.7894016), "-7.894016e-01");
        assert_eq!(sci(0.0), "0.000000e+00");
        assert_eq!(sci(12.5), "1.250000e+01");
    }

    #[test]
    fn one_row_per_route_state_with_the_move_marked() {
        let maze = Maze::paper();
        let route = bfs::shortest_routes(&maze, 1).remove(0);
        let q = QTable::zeros(&maze);
        let g = Geometry::default();
        let table = Table1::new(&q, &route, &g);
        let rows = table.rows();
        assert_eq!(rows.len(), 16);
        assert_eq!(rows[0].0, [0, 0]);
        assert_eq!(rows[0].2, route.action_from(Cell::new(0, 0)).unwrap());
        let text = table.to_string();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 17);
        assert!(lines[0].starts_with("Coordinates"));
        assert!(lines[1].starts_with("(0.0, 0.0)"));
        assert_eq!(lines[1].matches('*').count(), 1);
    }
}
