"""Peer benchmark: our rapier3d hexapod beside MuJoCo on the same URDF and gait.

Run by `make bench-sim` (its own venv with `pip install mujoco`). Both engines
load assets/hexapod.urdf (free base, position servos with kp 150 N m/rad, kv 2.25,
torque cap 1.5 N m from the URDF effort, a floor with friction 1). The gait is the
same: our gait engine's joint targets at the control rate, exported to CSV by the
walk example and replayed open loop in MuJoCo (rapier runs its own closed loop).

Prints (1) microseconds per physics step at dt 1/240, (2) real-time factor of each
engine at the largest dt whose 10 s walk is stable (no fall, finite state) and whose
speed is within 5 % of the same engine's dt 1/1000 run, and the ratios.
"""

import argparse
import csv
import json
import math
import os
import pathlib
import subprocess
import tempfile
import time

import mujoco
import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
URDF = REPO / "assets" / "hexapod.urdf"
KP, KV, EFFORT = 150.0, 2.25, 1.5
SECONDS = 10.0
CONTROL_HZ = 120.0
DTS = [1 / 1000, 1 / 480, 1 / 240, 1 / 120, 1 / 60]


def ours(walk_bin, dt, extra=()):
    steps_per_control = max(1, round(1.0 / (CONTROL_HZ * dt)))
    out = subprocess.run(
        [walk_bin, "--gait", "tripod", "--seconds", str(SECONDS), "--json", "--dt", repr(dt),
         "--steps-per-control", str(steps_per_control), *extra],
        check=True, capture_output=True, text=True,
    ).stdout
    s = json.loads(out)
    return {
        "dt": dt, "speed_m_s": s["mean_speed_m_s"], "fell": s["falls"] > 0,
        "us_per_step": 1e6 * s["wall_seconds"] / s["physics_steps"],
        "rtf": s["duration_s"] / s["wall_seconds"],
    }


def load_targets(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    names = rows[0][1:]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return names, data[:, 0], data[:, 1:]


def build_model(joint_names, dt):
    spec = mujoco.MjSpec.from_file(str(URDF))
    spec.option.timestep = dt
    # Stiff, non-slipping contacts like rapier's (MuJoCo's defaults are soft: the
    # body sinks about 8 mm and the feet slide): elliptic cones, high impratio,
    # the stiffest reference time MuJoCo allows at this dt.
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    solref = [max(0.004, 2.0 * dt), 1.0]
    solimp = [0.95, 0.99, 0.001, 0.5, 2.0]
    base = spec.body("base_link")
    base.add_freejoint()
    for body in spec.bodies:
        for g in body.geoms:
            # Robot geoms touch the floor only (rapier disables self-contacts too).
            g.contype, g.conaffinity, g.friction = 2, 1, [1.0, 0.005, 0.0001]
            g.solref, g.solimp = solref, solimp
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[20, 20, 0.1],
                            contype=1, conaffinity=2, friction=[1.0, 0.005, 0.0001],
                            solref=solref, solimp=solimp)
    for name in joint_names:
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=KP, kv=KV)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-EFFORT, EFFORT]
    return spec.compile()


def mujoco_walk(joint_names, t, targets, dt, height_m):
    model = build_model(joint_names, dt)
    data = mujoco.MjData(model)
    qadr = [model.jnt_qposadr[model.joint(n).id] for n in joint_names]
    data.qpos[2] = height_m
    data.qpos[qadr] = targets[0]
    mujoco.mj_forward(model, data)
    # Lower the body until the lowest foot sphere touches the floor.
    feet = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE]
    low = min(data.geom_xpos[g][2] - model.geom_size[g][0] for g in feet)
    data.qpos[2] -= low - 0.001
    n = int(round(SECONDS / dt))
    start_xy = data.qpos[:2].copy()
    fell = False
    t0 = time.perf_counter()
    for k in range(n):
        i = min(int(k * dt * CONTROL_HZ), len(targets) - 1)
        data.ctrl[:] = targets[i]
        mujoco.mj_step(model, data)
        if data.qpos[2] < 0.05:
            fell = True
    wall = time.perf_counter() - t0
    # MuJoCo resets a diverged simulation and only warns: count that as a failure.
    if not np.all(np.isfinite(data.qpos)) or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
        fell = True
    dist = float(np.linalg.norm(data.qpos[:2] - start_xy))
    return {"dt": dt, "speed_m_s": dist / SECONDS, "fell": fell,
            "us_per_step": 1e6 * wall / n, "rtf": SECONDS / wall}


def best(runs):
    ref = runs[0]["speed_m_s"]
    ok = [r for r in runs if not r["fell"] and math.isfinite(r["speed_m_s"])
          and abs(r["speed_m_s"] - ref) <= 0.05 * abs(ref)]
    return max(ok, key=lambda r: r["dt"]) if ok else None


def report(rapier, mj):
    print(f"{'dt':>8} | {'rapier us/step':>14} {'speed':>7} {'RTF':>7} {'fell':>5} | "
          f"{'mujoco us/step':>14} {'speed':>7} {'RTF':>7} {'fell':>5}")
    for a, b in zip(rapier, mj):
        print(f"1/{round(1 / a['dt']):<6} | {a['us_per_step']:14.1f} {a['speed_m_s']:7.3f} {a['rtf']:7.0f} "
              f"{str(a['fell']):>5} | {b['us_per_step']:14.1f} {b['speed_m_s']:7.3f} {b['rtf']:7.0f} {str(b['fell']):>5}")
    a240 = rapier[DTS.index(1 / 240)]["us_per_step"]
    b240 = mj[DTS.index(1 / 240)]["us_per_step"]
    print(f"\nper step at dt 1/240: rapier {a240:.1f} us, MuJoCo {b240:.1f} us, ratio {a240 / b240:.1f}x")
    ra, rb = best(rapier), best(mj)
    if ra and rb:
        print(f"largest stable dt (speed within 5 % of dt 1/1000): rapier 1/{round(1 / ra['dt'])} "
              f"({ra['rtf']:.0f}x real time), MuJoCo 1/{round(1 / rb['dt'])} ({rb['rtf']:.0f}x real time); "
              f"RTF ratio MuJoCo/rapier {rb['rtf'] / ra['rtf']:.2f}")
    else:
        print(f"no stable dt found: rapier {ra}, MuJoCo {rb}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--walk-bin", required=True)
    args = ap.parse_args()
    walk_bin = str(pathlib.Path(args.walk_bin).resolve())
    with tempfile.TemporaryDirectory() as tmp:
        # MuJoCo writes MUJOCO_LOG.TXT into the working directory on a divergence.
        os.chdir(tmp)
        path = pathlib.Path(tmp) / "targets.csv"
        subprocess.run([walk_bin, "--seconds", str(SECONDS), "--export-targets", str(path), "--json"],
                       check=True, capture_output=True)
        names, t, targets = load_targets(path)
        rapier = [ours(walk_bin, dt) for dt in DTS]
        mj = [mujoco_walk(names, t, targets, dt, 0.12) for dt in DTS]
    report(rapier, mj)


if __name__ == "__main__":
    main()
