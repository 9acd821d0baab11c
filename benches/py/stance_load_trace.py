"""Where in its stance each foot stands on the ground unloaded (the trace of
docs/performance/sim-rapier.md, "Load sharing").

Walks a gait commanded 0.15 m/s for 10 s and, from 2 s on, over every whole
stance of each leg (gait-core's stance flag), prints:

- the share of control ticks in each tenth of the stance whose sensed
  contact is off (the walker's load cell: the control period's mean normal
  force under a tenth of the foot's share of the weight);
- how many control ticks after gait-core's touch-down the foot is first
  sensed down;
- how high the foot is at gait-core's touch-down above where it rests in
  stance (the median height of its sensed-down ticks).

The physics is deterministic: the same figures on any machine.

    .venv/bin/python benches/py/stance_load_trace.py --gait wave
    .venv/bin/python benches/py/stance_load_trace.py --gait wave --load-sharing 0.001
"""

import argparse

import numpy as np

import pyhexapod as hx

LEGS = ["LH", "RH", "LM", "RM", "LF", "RF"]


def record(gait, load_sharing, seconds=10.0):
    w = hx.Walker(gait, engine={"load_sharing_m_s_n": load_sharing})
    stance, sensed, foot_z = [], [], []
    for _ in range(int(round(seconds / w.control_dt_s))):
        w.tick([0.15, 0.0, 0.0])
        stance.append(np.asarray(w.stance, dtype=bool))
        sensed.append(np.asarray(w.sensed_contacts, dtype=bool))
        foot_z.append(np.asarray(w.foot_positions_m)[:, 2])
    return np.array(stance), np.array(sensed), np.array(foot_z), w.control_dt_s


def stances(flags, start):
    """(first, end) tick of every whole stance in `flags` that begins at or after `start`."""
    edges = np.flatnonzero(np.diff(flags.astype(int))) + 1
    out = []
    for a, b in zip(edges, edges[1:]):
        if flags[a] and a >= start:
            out.append((a, b))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gait", default="wave")
    ap.add_argument("--load-sharing", type=float, default=0.0, help="m/s per N (0: off)")
    args = ap.parse_args()
    stance, sensed, foot_z, dt = record(args.gait, args.load_sharing)
    start = int(round(2.0 / dt))
    print(f"{args.gait}, load sharing {args.load_sharing} m/s/N: % of ticks unloaded by tenth of stance")
    for i, leg in enumerate(LEGS):
        unloaded, total, delays, heights = np.zeros(10), np.zeros(10), [], []
        for a, b in stances(stance[:, i], start):
            tenth = np.minimum((np.arange(b - a) * 10) // (b - a), 9)
            np.add.at(total, tenth, 1)
            np.add.at(unloaded, tenth, ~sensed[a:b, i])
            down = np.flatnonzero(sensed[a:b, i])
            if down.size:
                delays.append(down[0])
                heights.append(foot_z[a, i] - np.median(foot_z[a:b, i][down]))
        share = " ".join(f"{100 * u / max(t, 1):3.0f}" for u, t in zip(unloaded, total))
        print(f"  {leg}: {share} | sensed down {np.median(delays):.0f} ticks "
              f"({1e3 * dt * np.median(delays):.0f} ms) after touch-down, "
              f"{1e3 * np.median(heights):.0f} mm above its rest then")


if __name__ == "__main__":
    main()
