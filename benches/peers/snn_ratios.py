"""Runs the escape network in Nengo and in snn side by side and prints ratios.

Called by `make bench-snn`. For each size, Nengo (benches/peers/nengo_escape.py
in the bench venv) and snn (crates/snn/examples/escape_bench.rs) build the same
network (cerci -> 4 LIF ensembles -> pivot, Nengo's defaults, seed 0) and
present the same 39 strikes for the same simulated time; this script prints
build and run times, as wall time and as CPU time, the MAEs, and the speed
ratios (Nengo time / snn time). Both sides exclude the build from the run and
report the best of the same number of repetitions. Standard library only.
"""

import argparse
import json
import os
import shlex
import subprocess
import sys


def run_json(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--python", required=True, help="python of the Nengo venv")
    ap.add_argument("--ours", required=True, help="command running escape_bench")
    ap.add_argument("--sizes", default="100:0.4,5000:0.1", help="neurons:hold_s,...")
    args = ap.parse_args()
    rows = []
    load_before = os.getloadavg()[0]
    for item in args.sizes.split(","):
        n, hold = item.split(":")
        nengo = run_json([args.python, "benches/peers/nengo_escape.py", "--neurons", n, "--hold", hold])
        ours = run_json(shlex.split(args.ours) + [n, hold])
        rows.append((int(n), float(hold), nengo, ours))
    load_after = os.getloadavg()[0]
    print(f"nengo {rows[0][2]['nengo']} vs snn ({rows[0][3]['threads']} threads), same machine, one run; "
          f"1-min load {load_before:.2f} before, {load_after:.2f} after")
    for kind, key in (("wall", "wall_s"), ("CPU", "cpu_s")):
        print(f"\n{kind} time (s):")
        print(f"{'neurons':>8} {'sim s':>6} | {'nengo build':>11} {'snn build':>9} {'ratio':>6} | "
              f"{'nengo run':>9} {'snn run':>8} {'ratio':>6} | {'snn batch':>9} {'ratio':>6}")
        for n, hold, ng, us in rows:
            b, r, bt = f"build_{key}", f"run_{key}", f"batch_{key}"
            print(f"{4 * n:>8} {ng['simulated_s']:>6.1f} | {ng[b]:>11.4f} {us[b]:>9.4f} "
                  f"{ng[b] / us[b]:>5.1f}x | {ng[r]:>9.3f} {us[r]:>8.4f} "
                  f"{ng[r] / us[r]:>5.1f}x | {us[bt]:>9.4f} {ng[r] / us[bt]:>5.1f}x")
    print(f"\n{'neurons':>8} | {'MAE nengo':>9} {'snn run':>7} {'snn batch':>9} (deg)")
    for n, hold, ng, us in rows:
        print(f"{4 * n:>8} | {ng['mae_deg']:>9.2f} {us['mae_deg']:>7.2f} {us['batch_mae_deg']:>9.2f}")
    print("\nbuild = parameters drawn and decoders solved (nengo.Simulator(net) / EscapeNetwork::build), "
          "excluded from run.\nrun = the 39 strikes one after another in one simulation on one thread, "
          "as Nengo runs them (snn CPU = that thread's time).\nbatch = snn only: the same 39 strikes as "
          "independent trials (each from rest) in one parallel pass over all threads; its ratio divides "
          "Nengo's sequential run by it (batch CPU = all threads, so its CPU ratio is the fair one).\n"
          "ratio = Nengo time / snn time; best of 20 builds and 3 runs up to 4 x 1000 neurons, one above.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
