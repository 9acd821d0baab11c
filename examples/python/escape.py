"""The paper's experiment 1 from Python: the spiking escape network steering away from a toad.

    python examples/python/escape.py --out out/python
"""

import argparse
from pathlib import Path

import numpy as np

import pyhexapod as hx
from pyhexapod import plot


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--neurons", type=int, default=100)
    ap.add_argument("--out", type=Path, default=Path("out/python"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    net = hx.EscapeNetwork(args.neurons, seed=0)
    e = net.evaluate()
    print(f"MAE {e['mae_deg']:.2f} deg over {len(e['strike_deg'])} strikes, turns away {100 * e['share_turns_away']:.0f} %")
    toad = np.array([0.1, -0.25])
    result = hx.run_kinematic_escape(toad, [0.0, 0.0, np.pi / 2], net, iterations=5)
    print("distance to the toad (m):", np.round(result["distance_m"], 3))
    plot.escape_trajectory(result, args.out / "escape_trajectory.png")


if __name__ == "__main__":
    main()
