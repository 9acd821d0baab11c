"""Per-call overhead of a simulation step from Python, and vectorised env throughput.

Run by `make bench-py`. Three measurements of the same closed-loop control tick
(gait-core + 2 rapier physics steps) in one run:

- Rust: the `walk` example (release), wall time per tick;
- Python loop: `Walker.tick(command)` called once per tick;
- Python batch: `Walker.run(commands)`, one call for all ticks (the loop in Rust).

Overhead per step = Python loop - Python batch, measured interleaved in the same
process so that the (much larger) physics time cancels; the cheap gait-engine tick
shows the same overhead without physics. Then the vectorised walker's
throughput (env steps per second) for 1, 2 and 8 environments.
"""

from __future__ import annotations

import json
import os
import subprocess
import time
from pathlib import Path

import numpy as np

import pyhexapod as hx

ROOT = Path(__file__).resolve().parents[2]
TICKS = 600
REPEATS = 5


def rust_tick_us() -> float:
    cargo = os.environ.get("CARGO", "cargo")
    walker = hx.Walker("tripod")
    seconds = TICKS * walker.control_dt_s
    best = float("inf")
    for _ in range(REPEATS):
        out = subprocess.run(
            [cargo, "run", "-q", "--release", "--example", "walk", "--", "--seconds", str(seconds), "--vx", "0.1", "--json"],
            cwd=ROOT, check=True, capture_output=True, text=True,
        ).stdout
        s = json.loads(out)
        best = min(best, s["wall_seconds"] / (s["physics_steps"] / 2) * 1e6)
    return best


def walker_loop_vs_batch(blocks: int = 20, block: int = 30) -> tuple[float, float]:
    """Alternates blocks of ticks called from a Python loop and the same ticks looped in Rust
    (`Walker.run(..., record=False)`) on one walker. Times are this thread's CPU time, which
    other processes on a loaded machine do not inflate; the median block of each kind counts."""
    cmds = np.tile([0.1, 0.0, 0.0], (block, 1))
    cmd = np.array([0.1, 0.0, 0.0])
    w = hx.Walker("tripod")
    w.run(np.tile(cmd, (120, 1)), record=False)  # past the start-up transient
    loop, batch = [], []
    for _ in range(blocks):
        t0 = time.thread_time()
        for _ in range(block):
            w.tick(cmd)
        loop.append((time.thread_time() - t0) / block * 1e6)
        t0 = time.thread_time()
        w.run(cmds, record=False)
        batch.append((time.thread_time() - t0) / block * 1e6)
    return float(np.median(loop)), float(np.median(batch))


def engine_loop_vs_batch() -> tuple[float, float]:
    n = 20000
    cmds = np.tile([0.08, 0.0, 0.0], (n, 1))
    cmd = np.array([0.08, 0.0, 0.0])
    loop, batch = [], []
    for _ in range(REPEATS):
        e = hx.GaitEngine()
        t0 = time.thread_time()
        for _ in range(n):
            e.tick(0.01, cmd)
        loop.append((time.thread_time() - t0) / n * 1e6)
        e = hx.GaitEngine()
        t0 = time.thread_time()
        e.run(0.01, cmds)
        batch.append((time.thread_time() - t0) / n * 1e6)
    return float(np.median(loop)), float(np.median(batch))


def vec_throughput(num_envs: int, steps: int = 300) -> float:
    v = hx.VecWalker(num_envs, "tripod")
    cmds = np.tile([0.1, 0.0, 0.0], (num_envs, 1))
    v.step(cmds)
    t0 = time.perf_counter()
    for _ in range(steps):
        v.step(cmds)
    return num_envs * steps / (time.perf_counter() - t0)


def main() -> None:
    rust = rust_tick_us()
    loop, batch = walker_loop_vs_batch()
    e_loop, e_batch = engine_loop_vs_batch()
    print("control tick (gait-core + 2 physics steps); Rust: best of 5 runs, Python: median of 20 interleaved blocks, thread CPU time:")
    print(f"  Rust walk example       {rust:9.1f} us/tick  (wall time of a separate process: inflated on a loaded machine)")
    print(f"  Python Walker.run(record=False) {batch:9.1f} us/tick  ")
    print(f"  Python Walker.tick loop {loop:9.1f} us/tick  (ratio to the Rust loop {loop / batch:.4f})")
    print(f"  per-call overhead       {loop - batch:9.2f} us/step (target < 5 us)")
    print("gait-engine tick alone (no physics):")
    print(f"  GaitEngine.run          {e_batch:9.2f} us/tick  (includes building the (N, ...) output arrays)")
    print(f"  GaitEngine.tick loop    {e_loop:9.2f} us/tick")
    print("  (a whole gait-engine tick called from Python costs about as much as the loop in Rust that also returns its outputs)")
    base = None
    print(f"VecWalker throughput on {os.cpu_count()} cores (control ticks per second, all envs):")
    for n in (1, 2, 8):
        r = vec_throughput(n)
        base = base or r
        print(f"  {n} env(s): {r:9.0f} ticks/s  ({r / base:.2f}x of 1 env)")


if __name__ == "__main__":
    main()
