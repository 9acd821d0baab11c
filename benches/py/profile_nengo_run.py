"""Profile the run phase of the escape network on pyhexapod.nengo.Simulator.

Builds the network of ``examples/python/escape_nengo.py`` (Nengo's builder,
as both simulators use it), runs one short warm-up, then writes ``enable``
to a perf control fifo so that only the timed runs are sampled:

    mkfifo /tmp/ctl /tmp/ack
    perf record -D -1 --control fifo:/tmp/ctl,/tmp/ack -o perf.data \\
        .venv-nengo/bin/python benches/py/profile_nengo_run.py \\
        --neurons 5000 --threads 2 --control /tmp/ctl
    perf report -i perf.data --no-children --sort symbol

Without ``--control`` it only prints the time of each run (µs a step).
"""

import argparse
import importlib.util
import time
from pathlib import Path

import nengo

import pyhexapod.nengo as hxn

HERE = Path(__file__).resolve().parent
spec = importlib.util.spec_from_file_location("escape_nengo", HERE.parents[1] / "examples/python/escape_nengo.py")
escape = importlib.util.module_from_spec(spec)
spec.loader.exec_module(escape)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--neurons", type=int, default=5000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--control", type=Path, default=None, help="perf's control fifo")
    args = ap.parse_args()
    hold = 0.4
    net, _ = escape.build(args.neurons, hold, 0)
    ref = nengo.Simulator(net, seed=1, progress_bar=False)  # Nengo's build, shared
    sim = hxn.Simulator(None, model=ref.model, optimize=False, seed=1, progress_bar=False, threads=args.threads)
    duration = hold * len(escape.strikes_deg())
    steps = round(duration / sim.dt)
    sim.run(0.01, progress_bar=False)
    if args.control is not None:
        with open(args.control, "w") as f:
            f.write("enable\n")
    for r in range(args.runs):
        wall, cpu = escape.timed_run(sim, duration)
        print(f"run {r}: wall {wall:.3f} s, cpu {cpu:.3f} s, {wall / steps * 1e6:.1f} us a step", flush=True)


if __name__ == "__main__":
    main()
