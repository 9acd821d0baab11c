//! Breadth-first search: reachability, shortest distances and every shortest
//! route, independent of any learning.

use std::collections::VecDeque;

use crate::{Action, Cell, Maze, Route};

/// Shortest number of moves from `from` to every cell, through 4-connected
/// free cells; `None` for walls and cells that cannot be reached. Indexed by
/// [`Maze::index`].
pub fn distances_from(maze: &Maze, from: Cell) -> Vec<Option<usize>> {
    let mut dist = vec![None; maze.cell_count()];
    if !maze.is_free(from) {
        return dist;
    }
    dist[maze.index(from)] = Some(0);
    let mut queue = VecDeque::from([from]);
    while let Some(cell) = queue.pop_front() {
        let d = dist[maze.index(cell)].expect("queued cells have a distance");
        for action in Action::ALL {
            if let Some(next) = maze.neighbour(cell, action).filter(|&n| maze.is_free(n)) {
                let slot = &mut dist[maze.index(next)];
                if slot.is_none() {
                    *slot = Some(d + 1);
                    queue.push_back(next);
                }
            }
        }
    }
    dist
}

/// Number of moves of the shortest route from start to goal.
pub fn shortest_moves(maze: &Maze) -> usize {
    distances_from(maze, maze.start())[maze.index(maze.goal())]
        .expect("a Maze's goal is reachable by construction")
}

/// Number of distinct shortest routes from start to goal (saturating).
pub fn count_shortest_routes(maze: &Maze) -> u128 {
    let dist = distances_from(maze, maze.start());
    // Cells in BFS order, so every predecessor is counted before its successors.
    let mut order: Vec<usize> = (0..maze.cell_count())
        .filter(|&i| dist[i].is_some())
        .collect();
    order.sort_by_key(|&i| dist[i]);
    let mut ways = vec![0u128; maze.cell_count()];
    ways[maze.index(maze.start())] = 1;
    for i in order {
        let cell = maze.cell(i);
        let d = dist[i].expect("filtered");
        for action in Action::ALL {
            if let Some(next) = maze.neighbour(cell, action) {
                let j = maze.index(next);
                if dist[j] == Some(d + 1) {
                    ways[j] = ways[j].saturating_add(ways[i]);
                }
            }
        }
    }
    ways[maze.index(maze.goal())]
}

/// Every shortest route from start to goal, at most `limit` of them, in a
/// deterministic order (depth first, actions in the reference order).
pub fn shortest_routes(maze: &Maze, limit: usize) -> Vec<Route> {
    // Walk backwards from the goal along cells one move closer to the start;
    // each such walk reversed is a shortest route, and every one is found.
    let dist = distances_from(maze, maze.start());
    let goal = maze.goal();
    let mut routes = Vec::new();
    let mut stack = vec![goal];
    fn walk(
        maze: &Maze,
        dist: &[Option<usize>],
        stack: &mut Vec<Cell>,
        routes: &mut Vec<Route>,
        limit: usize,
    ) {
        if routes.len() >= limit {
            return;
        }
        let cell = *stack.last().expect("non-empty");
        let d = dist[maze.index(cell)].expect("on a shortest route");
        if d == 0 {
            let cells: Vec<Cell> = stack.iter().rev().copied().collect();
            routes.push(Route::from_cells_unchecked(cells));
            return;
        }
        for action in Action::ALL {
            if let Some(prev) = maze.neighbour(cell, action)
                && dist[maze.index(prev)] == Some(d - 1)
            {
                stack.push(prev);
                walk(maze, dist, stack, routes, limit);
                stack.pop();
            }
        }
    }
    walk(maze, &dist, &mut stack, &mut routes, limit);
    routes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_grid_counts_binomial_routes() {
        // 3 x 3 without walls: C(4, 2) = 6 monotone routes of 4 moves.
        let maze = Maze::parse("S..\n...\n..G\n").unwrap();
        assert_eq!(shortest_moves(&maze), 4);
        assert_eq!(count_shortest_routes(&maze), 6);
        let routes = shortest_routes(&maze, 100);
        assert_eq!(routes.len(), 6);
        assert_eq!(shortest_routes(&maze, 2).len(), 2);
    }

    #[test]
    fn walls_are_not_crossed() {
        let maze = Maze::parse("S#G\n...\n").unwrap();
        assert_eq!(shortest_moves(&maze), 4);
        assert_eq!(count_shortest_routes(&maze), 1);
    }
}
