"""The wave gait and the five-leg tripod at several `min_swing_s` (the table
of docs/performance/sim-rapier.md, "Why the wave gait's measured duty factor
is short").

Each row: the wave commanded 0.15 m/s for 10 s (its speed and measured duty
factor per leg, LH RH LM RM LF RF), and the tripod with RM disabled (its speed
in body lengths per second). The physics is deterministic: the same figures
on any machine.

    .venv/bin/python benches/py/min_swing_sweep.py 0.12 0.15 0.2
"""

import argparse

import numpy as np

import pyhexapod as hx


def walk(w, seconds=10.0):
    w.run(np.tile([0.15, 0.0, 0.0], (int(round(seconds / w.control_dt_s)), 1)))
    return w.summary()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("min_swing_s", type=float, nargs="+")
    args = ap.parse_args()
    print("| `min_swing_s` | wave speed | wave duty (LH RH LM RM LF RF) | five-leg tripod (RM disabled) |")
    print("|---|---|---|---|")
    for ms in args.min_swing_s:
        wave = walk(hx.Walker("wave", engine={"min_swing_s": ms}))
        five = hx.Walker("tripod", engine={"min_swing_s": ms})
        five.disable_leg("RM")
        five = walk(five)
        duty = " ".join(f"{d:.2f}" for d in wave["duty_factor_measured"])
        print(f"| {ms} s | {wave['mean_speed_m_s']:.3f} m/s | {duty} | {five['mean_speed_body_lengths_s']:.2f} BL/s |")


if __name__ == "__main__":
    main()
