"""Learning on Ray rollouts: augmented random search (ARS, Mania et al.
2018, "Simple random search provides a competitive approach to
reinforcement learning") of a linear policy for ``pyhexapod/HexapodWalk-v0``,
each iteration's episodes played by Ray actors that keep their env.

    python examples/python/ray_ars.py --workers 2 --iterations 20 \
        --directions 8 --steps 200 --seed 0 --json out/ray_ars.json

The policy maps the normalised observation (the 48 walker values and the
target velocity) to the body command, clipped to the action space. Each
iteration draws ``--directions`` perturbations of the weights, plays each
with + and - on the same env seed, steps along the best ``--top`` of them
(ARS V2-t: observations normalised by the mean and spread of every state
of the perturbed rollouts so far, added after each update), and then scores
the new policy on ``--eval`` fixed seeds. Departures from the paper: the
first statistics come from the zero policy's episodes on the evaluation
seeds (the paper starts from mean 0, spread 1), and a spread under 0.01 counts
as 0.01 (the paper adds a small epsilon): components that hardly move
while standing (the body pose and velocity among them) would otherwise
be scaled up a hundredfold and more when walking starts. The same seed gives the same
JSON with 1 or N workers: each episode depends only on its policy and seed.
Needs ``pip install 'pyhexapod[ray]'``; no torch.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any, Dict, List

import numpy as np

import pyhexapod as hx
from pyhexapod.distributed import RayRunner, RolloutPool, linear_policy


#: Smallest spread an observation component is divided by.
MIN_STD = 1e-2


class Normaliser:
    """Running mean and spread of the observations (Welford), in a fixed
    order; spreads under :data:`MIN_STD` count as it."""

    def __init__(self, n: int) -> None:
        self.count = 0
        self.mean = np.zeros(n)
        self.m2 = np.zeros(n)

    def add(self, xs: np.ndarray) -> None:
        for x in xs:
            self.count += 1
            d = x - self.mean
            self.mean += d / self.count
            self.m2 += d * (x - self.mean)

    def std(self) -> np.ndarray:
        if self.count < 2:
            return np.ones_like(self.mean)
        return np.maximum(np.sqrt(self.m2 / (self.count - 1)), MIN_STD)


def policy(m: np.ndarray, norm: Normaliser, low: np.ndarray, high: np.ndarray) -> Any:
    """``clip(M (obs - mean) / std)`` as a linear policy."""
    w = m / norm.std()
    return linear_policy(w, -w @ norm.mean, low, high)


def ars(pool: RolloutPool, *, iterations: int, directions: int, top: int, step: float, noise: float,
        evals: int, seed: int, obs_n: int, act_n: int, low: np.ndarray, high: np.ndarray,
        progress: bool = False) -> Dict[str, Any]:
    rng = np.random.default_rng(seed)
    m = np.zeros((act_n, obs_n))
    norm = Normaliser(obs_n)
    eval_seeds = [10_000_000 + seed * 1000 + k for k in range(evals)]

    def score() -> List[Dict[str, Any]]:
        return pool.run(policy(m, norm, low, high), eval_seeds)

    # The zero policy's episodes on the evaluation seeds set the first
    # observation statistics, so that the first perturbations already act
    # on normalised observations.
    first = score()
    for e in first:
        norm.add(e["observations"])
    history = [{"iteration": 0, "eval_returns": [e["return"] for e in first]}]
    for it in range(1, iterations + 1):
        deltas = rng.standard_normal((directions, act_n, obs_n))
        seeds = [int(s) for s in rng.integers(0, 2**31, size=directions)]
        pols = []
        for d in deltas:
            pols += [policy(m + noise * d, norm, low, high), policy(m - noise * d, norm, low, high)]
        eps = pool.run(pols, [s for s in seeds for _ in (0, 1)])
        r = np.array([e["return"] for e in eps]).reshape(directions, 2)
        best = np.argsort(-np.max(r, axis=1), kind="stable")[:top]
        sigma = float(np.std(r[best])) or 1.0  # all returns equal: a step of `step`
        m = m + step / (top * sigma) * np.einsum("k,kij->ij", r[best, 0] - r[best, 1], deltas[best])
        for e in eps:
            norm.add(e["observations"])
        history.append({"iteration": it, "eval_returns": [e["return"] for e in score()],
                        "rollout_returns": r.tolist(), "top": best.tolist()})
        if progress:
            print(f"iteration {it}: mean eval return {np.mean(history[-1]['eval_returns']):.2f}", flush=True)
    return {"history": history, "weights": m.tolist(), "obs_mean": norm.mean.tolist(), "obs_std": norm.std().tolist()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--iterations", type=int, default=20)
    ap.add_argument("--directions", type=int, default=8)
    ap.add_argument("--top", type=int, default=None, help="directions kept per step (default: half)")
    ap.add_argument("--steps", type=int, default=200, help="env steps per episode (60 Hz)")
    ap.add_argument("--step-size", type=float, default=0.01)
    ap.add_argument("--noise", type=float, default=0.005, help="perturbation size (of the normalised weights)")
    ap.add_argument("--eval", type=int, default=4, help="fixed seeds the policy is scored on")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, default=Path("out/ray_ars.json"))
    args = ap.parse_args()
    top = args.top if args.top is not None else max(1, args.directions // 2)
    checks = [("--workers", args.workers, 1), ("--iterations", args.iterations, 1), ("--directions", args.directions, 1),
              ("--top", top, 1), ("--steps", args.steps, 1), ("--eval", args.eval, 1), ("--seed", args.seed, 0)]
    bad = [f"{name} must be >= {lo}, got {v}" for name, v, lo in checks if v < lo]
    if top > args.directions:
        bad.append(f"--top ({top}) must be at most --directions ({args.directions})")
    for name, v in (("--step-size", args.step_size), ("--noise", args.noise)):
        if not (np.isfinite(v) and v > 0):
            bad.append(f"{name} must be finite and > 0, got {v}")
    if bad:
        print("error: " + "; ".join(bad), file=sys.stderr)
        return 2

    env = hx.envs.HexapodWalkEnv()
    obs_n, act_n = env.observation_space.shape[0], env.action_space.shape[0]
    low, high = env.action_space.low, env.action_space.high
    cluster = bool(os.environ.get("RAY_ADDRESS"))
    with RayRunner(None if cluster else args.workers) as runner:
        # On a cluster every CPU plays; locally --workers (the results do not depend on it).
        with RolloutPool(runner.workers if cluster else args.workers, max_steps=args.steps) as pool:
            out = ars(pool, iterations=args.iterations, directions=args.directions, top=top, step=args.step_size,
                      noise=args.noise, evals=args.eval, seed=args.seed, obs_n=obs_n, act_n=act_n, low=low,
                      high=high, progress=True)
    out["config"] = {k: v for k, v in vars(args).items() if k not in ("json", "workers")} | {"top": top}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out) + "\n")
    first, last = out["history"][0]["eval_returns"], out["history"][-1]["eval_returns"]
    print(f"mean eval return: {np.mean(first):.2f} (zero policy) -> {np.mean(last):.2f} after {args.iterations} "
          f"iterations; history: {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
