"""The paper's escape network in plain Nengo, run on nengo.Simulator and on
pyhexapod.nengo.Simulator with the same seed.

The network is the one of benches/peers/nengo_escape.py (and
`snn::escape::EscapeNetwork`): a cerci node presenting the 39 benchmark
strikes (-171..171 deg, each held `--hold` seconds, as angle / 180), four
LIF ensembles of `--neurons` neurons in a chain (Nengo defaults, LstsqL2
decoders), the turn function -x into a pivot node, probed through a 10 ms
lowpass. The script asserts that both simulators give the same probe data
(decoded values within 1e-6, spikes identical), prints the run phase of
each (build excluded, best of `--repeats` rounds, wall and CPU time; a
round runs the three simulators in turn, so a change of the machine's
speed during the script falls on all three) and their ratio, ours on
`--threads` threads (default: the usable cores) and on one
(the same bits, asserted), and draws both pivots (`--out DIR`).

    python examples/python/escape_nengo.py --neurons 100 --out out/python

With SciPy installed Nengo's optimizer merges the encoder and decoder
products into block-sparse `BsrDotInc` operators; `--without-scipy` runs
both simulators as on an installation without SciPy (Nengo's imports of it
fail, so its optimizer merges less and makes `DotInc`s).
"""

import argparse
import contextlib
import json
import sys
import time
from pathlib import Path

if "--without-scipy" in sys.argv:
    # Before Nengo is imported: its optional `import scipy...` then fail.
    sys.modules["scipy"] = None

import nengo
import numpy as np

import pyhexapod.nengo as hxn

# Both builds solve their decoders (no cache hit for the second).
nengo.rc["decoder_cache"]["enabled"] = "False"


def strikes_deg():
    return np.array([-171.0 + 9.0 * k for k in range(39)])


def build(n, hold, seed=0, reg=0.1):
    strikes = strikes_deg()
    with nengo.Network(seed=seed) as net:
        cerci = nengo.Node(lambda t: strikes[min(int(t / hold - 1e-9), len(strikes) - 1)] / 180.0)
        stages = [nengo.Ensemble(n, 1) for _ in range(4)]
        pivot = nengo.Node(size_in=1)
        solver = nengo.solvers.LstsqL2(reg=reg)
        nengo.Connection(cerci, stages[0])
        for a, b in zip(stages[:-1], stages[1:]):
            nengo.Connection(a, b, solver=solver)
        nengo.Connection(stages[-1], pivot, function=lambda x: -x, solver=solver)
        probes = {
            "pivot": nengo.Probe(pivot, synapse=0.01),
            "stage0": nengo.Probe(stages[0], synapse=0.01),
            "spikes3": nengo.Probe(stages[3].neurons),
        }
    return net, probes


def timed_run(sim, duration):
    """Wall and CPU time (every thread of the process) of one run from reset."""
    sim.reset()
    t0, c0 = time.perf_counter(), time.process_time()
    sim.run(duration, progress_bar=False)
    return time.perf_counter() - t0, time.process_time() - c0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--neurons", type=int, default=100)
    ap.add_argument("--hold", type=float, default=0.4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None, help="directory for the figure")
    ap.add_argument("--without-scipy", action="store_true",
                    help="run as if SciPy were not installed (no BsrDotInc operators)")
    ap.add_argument("--threads", type=int, default=None,
                    help="pyhexapod.nengo.Simulator's threads (default: the usable cores); "
                    "it also runs on 1 thread for comparison")
    args = ap.parse_args()
    if args.neurons < 1 or args.hold <= 0 or args.repeats < 1:
        ap.error("--neurons and --repeats must be >= 1, --hold > 0")
    if args.threads is not None and args.threads < 1:
        ap.error("--threads must be >= 1")

    net, probes = build(args.neurons, args.hold, args.seed)
    duration = args.hold * len(strikes_deg())
    seed = args.seed + 1
    # Nengo builds and optimizes the model once; every simulator runs it.
    with contextlib.ExitStack() as stack:
        ref_sim = stack.enter_context(nengo.Simulator(net, seed=seed, progress_bar=False))
        ours_sims = [
            stack.enter_context(hxn.Simulator(
                None, model=ref_sim.model, optimize=False, seed=seed,
                progress_bar=False, threads=threads))
            for threads in (args.threads, 1)
        ]
        sims = [ref_sim, *ours_sims]
        best = [(float("inf"), float("inf"))] * len(sims)
        data = [None] * len(sims)
        for r in range(args.repeats):
            for i, sim in enumerate(sims):
                best[i] = min(best[i], timed_run(sim, duration))
                if r == args.repeats - 1:
                    # Copied at once: simulators of one model share its
                    # probe lists (Nengo keeps them in `model.params`).
                    data[i] = {k: sim.data[p].copy() for k, p in probes.items()}
        ref, ours, one = data
        t = ref_sim.trange()
        threads = ours_sims[0].threads
    (ref_s, ref_cpu), (our_s, our_cpu), (one_s, one_cpu) = best

    for k in ("pivot", "stage0"):
        diff = float(np.max(np.abs(ours[k] - ref[k])))
        assert diff <= 1e-6, f"{k}: max abs difference {diff:.3g} > 1e-6"
    same_spikes = bool(np.array_equal(ours["spikes3"], ref["spikes3"]))
    assert same_spikes, "spikes of the last stage differ"
    for k in probes:
        assert np.array_equal(one[k], ours[k]), f"{k}: 1 thread and {args.threads} differ"
    result = {
        "neurons_per_stage": args.neurons,
        "simulated_s": duration,
        "steps": len(t),
        "scipy": not args.without_scipy,
        "max_abs_diff_pivot": float(np.max(np.abs(ours["pivot"] - ref["pivot"]))),
        "same_spikes": same_spikes,
        "threads": threads,
        "nengo_run_s": ref_s,
        "nengo_run_cpu_s": ref_cpu,
        "pyhexapod_run_s": our_s,
        "pyhexapod_run_cpu_s": our_cpu,
        "speedup": ref_s / our_s,
        "pyhexapod_1_thread_run_s": one_s,
        "speedup_1_thread": ref_s / one_s,
    }
    print(json.dumps(result))

    if args.out is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        args.out.mkdir(parents=True, exist_ok=True)
        fig, ax = plt.subplots(figsize=(8, 3.5))
        ax.plot(t, ref["pivot"][:, 0] * 180.0, label="nengo.Simulator", lw=2.5, alpha=0.6)
        ax.plot(t, ours["pivot"][:, 0] * 180.0, "--", label="pyhexapod.nengo.Simulator", lw=1)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("pivot (deg)")
        ax.set_title(f"Escape network, 4 x {args.neurons} LIF neurons, seed {args.seed}")
        ax.legend(loc="upper right")
        fig.tight_layout()
        path = args.out / "escape_nengo.png"
        fig.savefig(path, dpi=120)
        print(f"figure: {path}")


if __name__ == "__main__":
    main()
