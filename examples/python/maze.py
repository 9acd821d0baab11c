"""The paper's experiment 2 from Python: Q-learning on the 9 x 9 maze.

    python examples/python/maze.py --seed 3 --out out/python
"""

import argparse
from pathlib import Path

import pyhexapod as hx
from pyhexapod import plot


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--out", type=Path, default=Path("out/python"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    maze = hx.Maze.paper()
    training = hx.train(maze, seed=args.seed)
    route = training.best_route
    assert route is not None, "no episode reached the goal"
    print(f"best route: {route.moves} moves (shortest possible {maze.shortest_moves()}), episode {training.best_episode}")
    print(training.table1(route))
    plot.maze_route(maze, route, args.out / "maze_route.png")
    plot.learning_curves(training, args.out / "learning_curves.png")


if __name__ == "__main__":
    main()
