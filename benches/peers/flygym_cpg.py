#!/usr/bin/env python3
"""Peer benchmark for gait-core: flygym's CPGNetwork.step, and the ratios.

Times `CPGNetwork.step` from flygym-gymnasium's
`examples/locomotion/cpg_controller.py` with flygym's own tripod set-up
(6 oscillators, 12 Hz, coupling 10, convergence 20, dt 1e-4), then reads
criterion's estimates of gait-core's `gait/full_tick` and
`gait/oscillator_tick` (same machine, same run of `make bench-gait`) and
prints how many times faster each is.

Usage: flygym_cpg.py --criterion TARGET_DIR/criterion [--steps N]
"""
import argparse
import json
import os
import sys
import timeit

os.environ.setdefault("MUJOCO_GL", "egl")  # no display needed; we only import


def flygym_step_ns(steps):
    import numpy as np
    from flygym_gymnasium.examples.locomotion.cpg_controller import CPGNetwork

    phase_biases = np.pi * np.array(
        [[(i + j) % 2 for j in range(6)] for i in range(6)], dtype=float
    )
    net = CPGNetwork(
        timestep=1e-4,
        intrinsic_freqs=np.ones(6) * 12,
        intrinsic_amps=np.ones(6),
        coupling_weights=(phase_biases > 0) * 10,
        phase_biases=phase_biases,
        convergence_coefs=np.ones(6) * 20,
    )
    for _ in range(1000):  # warm-up
        net.step()
    best = min(timeit.repeat(net.step, number=steps, repeat=5))
    return best / steps * 1e9


def criterion_ns(root, name):
    path = os.path.join(root, "gait", name, "new", "estimates.json")
    try:
        with open(path) as f:
            est = json.load(f)
    except FileNotFoundError:
        sys.exit(f"missing {path}: run `cargo bench -p gait-core --bench gait` first")
    # Criterion's headline figure is the slope of time against iterations
    # (robust to per-sample overhead); fall back to the mean.
    return (est.get("slope") or est["mean"])["point_estimate"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--criterion", required=True, help="criterion output directory")
    ap.add_argument("--steps", type=int, default=100_000)
    args = ap.parse_args()

    peer = flygym_step_ns(args.steps)
    full = criterion_ns(args.criterion, "full_tick")
    osc = criterion_ns(args.criterion, "oscillator_tick")
    print()
    print("gait-core vs flygym CPGNetwork.step (6 oscillators, dt 1e-4), same machine, one run")
    print(f"  flygym CPGNetwork.step        {peer:10.1f} ns/step")
    print(f"  gait-core full 6-leg tick     {full:10.1f} ns/tick   {peer / full:8.1f}x faster (target >= 10x)")
    print(f"  gait-core oscillator tick     {osc:10.1f} ns/tick   {peer / osc:8.1f}x faster (target >= 100x)")
    ok = peer / full >= 10 and peer / osc >= 100
    print("  targets met" if ok else "  TARGETS NOT MET")
    return 0


if __name__ == "__main__":
    sys.exit(main())
