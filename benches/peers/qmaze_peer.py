"""Peer for `make bench-qmaze`: the reference Q-learning maze algorithm in Python.

Two implementations of the same algorithm as crates/qmaze (and as the
reference code the paper cites), without any drawing:

- ``pandas``: the Q-table is a pandas DataFrame indexed by the state's string,
  rows appended on first visit, epsilon-greedy with random tie breaking by a
  random permutation then ``idxmax``, exactly as the reference code does.
- ``numpy``: the same loop with a dense ``(cells, 4)`` numpy array.

Run ``python qmaze_peer.py --ours 'cargo run --release --example qmaze --'``
to time both and ours on the same maze and episode count in one run and print
steps per second and the ratios.
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import time

import numpy as np
import pandas as pd

PAPER_MAZE = """\
S#..#...#
......#..
#..#.....
..#..#.##
#..#.....
.....###.
.#...#G#.
...#.#.#.
#........
"""

CELL_PX = 40
# Actions in the reference order: up, down, right, left (pixel x right, y down).
MOVES = [(0, -CELL_PX), (0, CELL_PX), (CELL_PX, 0), (-CELL_PX, 0)]


class Maze:
    """The maze text (S start, G goal, # wall, . free) as the reference env."""

    def __init__(self, text: str) -> None:
        rows = [r for r in text.splitlines() if r.strip()]
        self.height = len(rows)
        self.width = len(rows[0])
        self.walls = set()
        for r, line in enumerate(rows):
            for c, ch in enumerate(line):
                xy = (c * CELL_PX, r * CELL_PX)
                if ch == "#":
                    self.walls.add(xy)
                elif ch == "S":
                    self.start = xy
                elif ch == "G":
                    self.goal = xy

    def step(self, xy: tuple[int, int], action: int):
        """The reference env's step: (next state or 'goal'/'obstacle', reward, done)."""
        dx, dy = MOVES[action]
        x, y = xy[0] + dx, xy[1] + dy
        if not (0 <= x < self.width * CELL_PX and 0 <= y < self.height * CELL_PX):
            x, y = xy  # the border: stay put
        if (x, y) == self.goal:
            return "goal", (x, y), 1.0, True
        if (x, y) in self.walls:
            return "obstacle", (x, y), -1.0, True
        return str([float(x), float(y)]), (x, y), 0.0, False


class PandasQTable:
    """The reference code's QLearningTable."""

    def __init__(self, lr=0.01, gamma=0.9, greedy=0.9) -> None:
        self.actions = [0, 1, 2, 3]
        self.lr, self.gamma, self.epsilon = lr, gamma, greedy
        self.q_table = pd.DataFrame(columns=self.actions, dtype=np.float64)

    def check_state_exist(self, state: str) -> None:
        if state not in self.q_table.index:
            row = pd.DataFrame([[0.0] * 4], columns=self.actions, index=[state])
            self.q_table = pd.concat([self.q_table, row])

    def choose_action(self, observation: str) -> int:
        self.check_state_exist(observation)
        if np.random.uniform() < self.epsilon:
            state_action = self.q_table.loc[observation, :]
            state_action = state_action.reindex(np.random.permutation(state_action.index))
            return int(state_action.idxmax())
        return int(np.random.choice(self.actions))

    def learn(self, state: str, action: int, reward: float, next_state: str) -> float:
        self.check_state_exist(next_state)
        q_predict = self.q_table.loc[state, action]
        if next_state not in ("goal", "obstacle"):
            q_target = reward + self.gamma * self.q_table.loc[next_state, :].max()
        else:
            q_target = reward
        self.q_table.loc[state, action] += self.lr * (q_target - q_predict)
        return float(self.q_table.loc[state, action])


def run_pandas(maze: Maze, episodes: int, seed: int) -> dict:
    """The reference training loop with the pandas table."""
    np.random.seed(seed)
    rl = PandasQTable()
    steps_all, costs, best = [], [], None
    for _ in range(episodes):
        xy = maze.start
        obs = str([float(xy[0]), float(xy[1])])
        route, steps, cost = [xy], 0, 0.0
        while True:
            action = rl.choose_action(obs)
            obs_, xy_, reward, done = maze.step(xy, action)
            cost += rl.learn(obs, action, reward, obs_)
            steps += 1
            if xy_ != xy:
                route.append(xy_)
            obs, xy = obs_, xy_
            if done:
                break
        if obs == "goal" and (best is None or len(route) < len(best)):
            best = route
        steps_all.append(steps)
        costs.append(cost)
    return {"steps": steps_all, "costs": costs, "route": best}


def run_numpy(maze: Maze, episodes: int, seed: int) -> dict:
    """The same loop with a dense numpy table indexed by cell."""
    rng = np.random.default_rng(seed)
    w = maze.width
    q = np.zeros((w * maze.height, 4))
    lr, gamma, greedy = 0.01, 0.9, 0.9
    start = (maze.start[0] // CELL_PX, maze.start[1] // CELL_PX)
    steps_all, costs, best = [], [], None
    for _ in range(episodes):
        c, r = start
        route, steps, cost = [(c * CELL_PX, r * CELL_PX)], 0, 0.0
        while True:
            s = r * w + c
            row = q[s]
            if rng.random() < greedy:
                ties = np.flatnonzero(row == row.max())
                a = int(ties[rng.integers(len(ties))]) if len(ties) > 1 else int(ties[0])
            else:
                a = int(rng.integers(4))
            kind, xy_, reward, done = maze.step((c * CELL_PX, r * CELL_PX), a)
            c2, r2 = xy_[0] // CELL_PX, xy_[1] // CELL_PX
            target = reward if done else reward + gamma * q[r2 * w + c2].max()
            q[s, a] += lr * (target - q[s, a])
            cost += q[s, a]
            steps += 1
            if (c2, r2) != (c, r):
                route.append(xy_)
            c, r = c2, r2
            if done:
                break
        if kind == "goal" and (best is None or len(route) < len(best)):
            best = route
        steps_all.append(steps)
        costs.append(float(cost))
    return {"steps": steps_all, "costs": costs, "route": best}


def timed(fn, maze: Maze, episodes: int, seeds: list[int]) -> dict:
    """Runs `fn` once per seed; total steps, seconds and route lengths."""
    total_steps, total_s, moves = 0, 0.0, []
    for seed in seeds:
        t0 = time.perf_counter()
        out = fn(maze, episodes, seed)
        total_s += time.perf_counter() - t0
        total_steps += sum(out["steps"])
        moves.append(None if out["route"] is None else len(out["route"]) - 1)
    return {
        "runs": len(seeds),
        "steps": total_steps,
        "seconds": total_s,
        "steps_per_second": total_steps / total_s,
        "route_moves": moves,
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--maze", help="maze file (S, G, #, .); default: the paper's")
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--pandas-runs", type=int, default=1)
    p.add_argument("--numpy-runs", type=int, default=5)
    p.add_argument("--ours-runs", type=int, default=200)
    p.add_argument("--ours", help="command for our example (gets --repeat N --json appended)")
    p.add_argument("--only", choices=["pandas", "numpy"], help="run one peer, print JSON")
    args = p.parse_args()

    text = open(args.maze).read() if args.maze else PAPER_MAZE
    maze = Maze(text)
    if args.only:
        fn = run_pandas if args.only == "pandas" else run_numpy
        runs = args.pandas_runs if args.only == "pandas" else args.numpy_runs
        print(json.dumps(timed(fn, maze, args.episodes, list(range(runs)))))
        return 0

    results = {}
    print(f"maze {maze.width}x{maze.height}, {args.episodes} episodes per run", flush=True)
    results["python+pandas"] = timed(run_pandas, maze, args.episodes, list(range(args.pandas_runs)))
    print("pandas done", flush=True)
    results["python+numpy"] = timed(run_numpy, maze, args.episodes, list(range(args.numpy_runs)))
    print("numpy done", flush=True)
    if args.ours:
        cmd = shlex.split(args.ours) + ["--episodes", str(args.episodes), "--repeat", str(args.ours_runs), "--json"]
        if args.maze:
            cmd += ["--maze", args.maze]
        out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        results["qmaze (Rust)"] = {
            "runs": out["runs"],
            "steps": out["steps"],
            "seconds": out["seconds"],
            "steps_per_second": out["steps_per_second"],
        }

    print(f"{'implementation':<16} {'runs':>5} {'steps':>10} {'s/run':>10} {'steps/s':>14}")
    for name, r in results.items():
        print(f"{name:<16} {r['runs']:>5} {r['steps']:>10} {r['seconds'] / r['runs']:>10.4g} {r['steps_per_second']:>14.4g}")
    if "qmaze (Rust)" in results:
        ours = results["qmaze (Rust)"]["steps_per_second"]
        for name in ("python+pandas", "python+numpy"):
            ratio = ours / results[name]["steps_per_second"]
            print(f"ratio qmaze / {name}: {ratio:,.0f}x")
        ms = 1e3 * results["qmaze (Rust)"]["seconds"] / results["qmaze (Rust)"]["runs"]
        print(f"qmaze: {ms:.3f} ms per {args.episodes} episodes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
