"""Throughput of the gait search's evaluations: in this process (no Ray),
and on a local Ray with 1 and 2 workers, in one run, rounds in turn, best of
each. Every side walks the same candidates (a CMA-ES generation drawn once
with the seed) for the same seconds; prints walks/s and the ratios.

    make bench-ray          # or: python benches/py/bench_ray.py --walks 24 --seconds 4
"""

from __future__ import annotations

import argparse
import statistics
import time

import cma

from pyhexapod import search as S
from pyhexapod.distributed import RayRunner


def candidates(n: int, seed: int) -> list:
    es = S.new_cma(cma, S.GaitParams(), 0.2, n, seed)
    _, cands, ok = S.ask_feasible(es, n, S.GaitParams())
    return [c for c, f in zip(cands, ok) if f]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--walks", type=int, default=24)
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--preset", default="accurate")
    args = ap.parse_args()
    cands = candidates(args.walks, 0)
    calls = [dict(params=c, seconds=args.seconds, seed=0, preset=args.preset) for c in cands]

    # One evaluation, in this process.
    one = []
    for _ in range(5):
        t = time.perf_counter()
        S.evaluate(cands[0], seconds=args.seconds, preset=args.preset)
        one.append(time.perf_counter() - t)
    print(f"one {args.seconds:g} s walk ({args.preset}): {statistics.median(one) * 1e3:.0f} ms "
          f"(median of 5), {args.seconds / statistics.median(one):.0f}x real time")

    results = {}
    best = {"serial": float("inf"), "ray 1": float("inf"), "ray 2": float("inf")}
    for r in range(args.rounds):
        t = time.perf_counter()
        results["serial"] = S.SerialRunner().map(S.evaluate, calls)
        best["serial"] = min(best["serial"], time.perf_counter() - t)
        for n in (1, 2):
            with RayRunner(n) as runner:
                runner.map(S.evaluate, calls[:n])  # workers started and warm
                t = time.perf_counter()
                results[f"ray {n}"] = runner.map(S.evaluate, calls)
                best[f"ray {n}"] = min(best[f"ray {n}"], time.perf_counter() - t)
    assert results["ray 1"] == results["serial"] == results["ray 2"], "the runners disagree"
    print(f"{len(calls)} walks of {args.seconds:g} s, best of {args.rounds} rounds:")
    for k, v in best.items():
        print(f"  {k:7s} {len(calls) / v:6.2f} walks/s  ({v:.2f} s)")
    print(f"ray 2 / ray 1: {best['ray 1'] / best['ray 2']:.2f}x; "
          f"ray 1 / serial: {best['serial'] / best['ray 1']:.2f}x; "
          f"ray 2 / serial: {best['serial'] / best['ray 2']:.2f}x")


if __name__ == "__main__":
    main()
