"""Gait engine and physics from Python: Table 2, a gait diagram, a walk with joint angles.

    python examples/python/walk_and_gaits.py --out out/python
"""

import argparse
from pathlib import Path

import numpy as np

import pyhexapod as hx
from pyhexapod import plot


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("out/python"))
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    print("Table 2 (rows LH, LM, LF, RH, RM, RF):")
    for leg, row in zip(hx.table2_row_order(), hx.table2()):
        print(f"  {leg}: {' '.join(row)}")

    dt = 0.01
    engine = hx.GaitEngine("tetrapod")
    ticks = engine.run(dt, np.tile([0.08, 0.0, 0.0], (400, 1)))
    plot.gait_diagram(ticks["stance"][100:], dt, args.out / "gait_diagram.png", title="Tetrapod gait")

    walker = hx.Walker("tripod")
    n = int(round(args.seconds / walker.control_dt_s))
    rec = walker.run(np.tile([0.1, 0.0, 0.0], (n, 1)))
    plot.joint_angles(rec["time_s"], rec["joint_angles_rad"], args.out / "joint_angles.png")
    s = walker.summary()
    print(f"walked {s['distance_m']:.3f} m in {s['duration_s']:.1f} s, falls {s['falls']}")


if __name__ == "__main__":
    main()
