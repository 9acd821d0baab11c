"""Runs the escape network in Nengo and in snn side by side and prints ratios.

Called by `make bench-snn`. For each size, Nengo (benches/peers/nengo_escape.py
in the bench venv) and snn (crates/snn/examples/escape_bench.rs) build the same
network and present the 39 strikes; this script prints wall times, MAEs and
the speed ratios (Nengo time / snn time). Standard library only.
"""

import argparse
import json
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
    for item in args.sizes.split(","):
        n, hold = item.split(":")
        nengo = run_json([args.python, "benches/peers/nengo_escape.py", "--neurons", n, "--hold", hold])
        ours = run_json(shlex.split(args.ours) + [n, hold])
        rows.append((int(n), float(hold), nengo, ours))
    print(f"nengo {rows[0][2]['nengo']} vs snn ({rows[0][3]['threads']} threads), same machine, one run")
    print(f"{'neurons':>8} {'sim s':>6} | {'nengo build':>11} {'snn build':>9} {'ratio':>6} | "
          f"{'nengo run':>9} {'snn run':>8} {'ratio':>6} | {'snn batch':>9} {'ratio':>6} | "
          f"{'MAE nengo':>9} {'snn':>5} {'batch':>5}")
    for n, hold, ng, us in rows:
        print(f"{4 * n:>8} {ng['simulated_s']:>6.1f} | {ng['build_wall_s']:>11.3f} {us['build_wall_s']:>9.3f} "
              f"{ng['build_wall_s'] / us['build_wall_s']:>5.1f}x | {ng['run_wall_s']:>9.3f} {us['run_wall_s']:>8.3f} "
              f"{ng['run_wall_s'] / us['run_wall_s']:>5.1f}x | {us['batch_wall_s']:>9.3f} "
              f"{ng['run_wall_s'] / us['batch_wall_s']:>5.1f}x | {ng['mae_deg']:>9.2f} {us['mae_deg']:>5.2f} "
              f"{us['batch_mae_deg']:>5.2f}")
    print("run = the strikes one after another on one thread (as Nengo runs them); "
          "batch = independent trials in one parallel pass; ratio = Nengo time / snn time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
