"""How long each leg's swing lasts and how far its servos fall behind (the
trace of docs/performance/sim-rapier.md, "The late touch-down: swings
shorter than planned").

Walks a gait commanded 0.15 m/s for 10 s and, from 2 s on, prints per leg
(medians over its whole swings, gait-core's stance flag):

- the swing's length in control ticks against the planned `min_swing_s`
  (the wave walks at its top speed, whose swing is that long);
- the commanded stance fraction over the run (nominal: the gait's duty);
- the fastest phase rate during a swing against the stepping frequency;
- the largest gap between the femur and its servo setpoint during a swing
  and the ticks after it (the setpoint follows gait-core's IK, rate-limited
  to the URDF's 5.9 rad/s);
- how many control ticks after gait-core's touch-down the foot is first
  sensed down;
- the foot's highest point above its lift-off height (gait-core plans
  `lift_height_m`, 38 mm, at half the swing) and when, as a fraction of the
  swing (past 1: after gait-core's touch-down);
- as shares of the ticks from 2 s on, the commanded stance before its
  first sensed load (the late touch-down) and the ticks sensed up between
  its first and last sensed load (dropouts: a stance foot reading under the
  threshold, 0 N in practice), with the heaviest landing (the first sensed
  load of a stance).

The physics is deterministic: the same figures on any machine.

    .venv/bin/python benches/py/swing_trace.py --gait wave
    .venv/bin/python benches/py/swing_trace.py --gait wave --preset fast [--solver-iterations 2]
"""

import argparse

import numpy as np

import pyhexapod as hx

LEGS = ["LH", "RH", "LM", "RM", "LF", "RF"]
MIN_SWING_S = 0.15  # gait-core's EngineConfig::min_swing_s default


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gait", default="wave")
    ap.add_argument("--load-sharing", type=float, default=None,
                    help="m/s per N (default: the walker's preset)")
    ap.add_argument("--preset", default="accurate", choices=["accurate", "balanced", "fast"])
    ap.add_argument("--solver-iterations", type=int, default=None,
                    help="retime the preset to this many substeps per step")
    args = ap.parse_args()
    engine = {} if args.load_sharing is None else {"load_sharing_m_s_n": args.load_sharing}
    w = hx.Walker(args.gait, preset=args.preset, engine=engine, solver_iterations=args.solver_iterations)
    dt = w.control_dt_s
    rows = []
    for _ in range(int(round(10.0 / dt))):
        w.tick([0.15, 0.0, 0.0])
        rows.append((np.asarray(w.stance, dtype=bool), np.asarray(w.sensed_contacts, dtype=bool),
                     np.asarray(w.phase), np.asarray(w.joint_angles_rad).reshape(6, 3),
                     np.asarray(w.joint_targets_rad).reshape(6, 3), np.asarray(w.foot_loads_n),
                     np.asarray(w.foot_positions_m)[:, 2]))
    stance, sensed, phase, q, target, loads, foot_z = (np.array(x) for x in zip(*rows))
    start = int(round(2.0 / dt))
    rate = (np.diff(phase, axis=0) % 1.0) / dt
    print(f"{args.gait}: frequency {w.frequency_hz:.3f} Hz, planned swing {MIN_SWING_S / dt:.1f} ticks")
    for i, leg in enumerate(LEGS):
        s = stance[:, i]
        lifts = [t for t in range(start, len(s)) if s[t - 1] and not s[t]]
        swings, late, peak, lag, lift, at = [], [], [], [], [], []
        for t0 in lifts:
            t1 = next((t for t in range(t0, len(s)) if s[t]), None)
            if t1 is None:
                continue
            swings.append(t1 - t0)
            # The foot's highest point over the swing and the ticks after it, against
            # where it stood at lift-off.
            top = t0 - 1 + int(np.argmax(foot_z[t0 - 1:t1 + 8, i]))
            lift.append(foot_z[top, i] - foot_z[t0 - 1, i])
            at.append((top - (t0 - 1)) / (t1 - t0))
            peak.append(rate[t0:t1 - 1, i].max())
            lag.append(np.abs(q[t0:t1 + 8, i, 1] - target[t0:t1 + 8, i, 1]).max())
            down = next((t for t in range(t1, len(s)) if sensed[t, i]), None)
            if down is not None:
                late.append(down - t1)
        # Each whole stance from 2 s on: ticks before its first sensed load, ticks
        # sensed up after it, and that first load.
        unsensed_late, dropouts, landing = 0, 0, []
        for t1 in [t for t in range(start, len(s)) if s[t] and not s[t - 1]]:
            t2 = next((t for t in range(t1, len(s)) if not s[t]), None)
            if t2 is None:
                continue
            first = next((t for t in range(t1, t2) if sensed[t, i]), None)
            if first is None:
                unsensed_late += t2 - t1
                continue
            last = max(t for t in range(t1, t2) if sensed[t, i])
            unsensed_late += first - t1
            dropouts += int((~sensed[first:last + 1, i]).sum())
            landing.append(loads[first, i])
        n = len(s) - start
        print(f"  {leg}: swing {np.median(swings):.0f} ticks, commanded stance {s[start:].mean():.3f}, "
              f"peak swing rate {np.median(peak):.2f} Hz, femur lag {np.median(lag):.3f} rad, "
              f"sensed down {np.median(late):.0f} ticks after touch-down; late touch-down "
              f"{unsensed_late / n:.3f}, dropouts {dropouts / n:.3f} of the ticks, landing up to "
              f"{max(landing, default=float('nan')):.1f} N; foot peak {1000 * np.median(lift):.0f} mm up at {np.median(at):.2f} "
              f"of the swing")


if __name__ == "__main__":
    main()
