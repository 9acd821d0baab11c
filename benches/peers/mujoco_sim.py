"""Peer benchmark: our rapier3d hexapod beside MuJoCo, the same robot and the same closed loop.

Run by `make bench-sim` (its own venv with pinned mujoco and numpy, and the pyhexapod
wheel built from this repository). Both engines load assets/hexapod.urdf (free base, a
floor with friction 1) with the same servo model: position servos with kp 150 N m/rad,
the same effective damping (below), the URDF effort as torque cap, setpoints slewed at
the URDF velocity limit, and the same joint armature (sim_rapier::SERVO_ARMATURE_KG_M2).
Both walk the same way: gait-core's engine (through pyhexapod for MuJoCo) ticks at 120 Hz
(60 Hz at dt 1/60) with the contacts sensed as the walker senses them (a foot is down
when its normal force averaged over the control period exceeds a tenth of its share of
the body weight) fed back every tick, and the same heading hold (gain 1.5/s, at most
0.25 rad of error kept) turns the heading error into a yaw-rate correction. The walk:
tripod, 0.15 m/s forward, 10 s.

Each dt runs the configuration its preset would use, with one solver iteration: rapier's
default retimed by SimConfig::with_dt (servo damping compensated for the substep, 8
velocity passes above a 1/480 s substep), at dt 1/60 the fast preset (the default's
effective damping cannot be had there). The contact models are the same at every dt:
MuJoCo's reference time CONTACT_TIMECONST_S, rapier's contact springs (given in Hz and a
damping ratio).

Prints, per dt, each engine's CPU time per physics step (MuJoCo: physics alone, i.e. the
mj_step calls, and in total with the Python controller), speed, measured duty factor,
mean body height over nominal and whether it fell; then (1) the per-step ratio at dt
1/240 and (2) the real-time factor of each engine at the largest dt whose walk is stable
(no fall, finite state) with a speed within 5 % of the same engine's dt 1/1000 run, and
their ratio. CPU time, not wall time, so that other load on the machine matters less.

Then the walker's three presets as they ship (accurate, balanced, fast: `walk`,
`walk --balanced`, `walk --fast`) walk each gait, interleaved with MuJoCo walking the same
gait at two dts found for that gait (a sweep over the same dts): the largest at which its
walk is stable, and the largest at which every leg's duty factor is also within 0.05 of
nominal, as the presets are held to: each one's real-time factor, its worst leg's distance
from the gait's nominal duty factor (MuJoCo's counted over every tick after the first
second, ours over whole stride cycles) and its speed.
"""

import argparse
import json
import math
import os
import pathlib
import subprocess
import tempfile
import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pyhexapod as hx

REPO = pathlib.Path(__file__).resolve().parents[2]
URDF = REPO / "assets" / "hexapod.urdf"
LEGS = ["lh", "rh", "lm", "rm", "lf", "rf"]
ROLES = ["coxa", "femur", "tibia"]
JOINTS = [f"{leg}_{role}_joint" for leg in LEGS for role in ROLES]
# sim_rapier's servo: kp 150 N m/rad; damping sim_rapier::SERVO_DAMPING_NMS_PER_RAD at the
# reference substep 1/480 s (sim_rapier::REFERENCE_SUBSTEP_S), where rapier's implicit
# motor damps by damping + substep * kp = 2.0925 (critical on the armature; SimConfig::
# with_dt keeps that sum at every dt). The fast preset (dt 1/60) keeps 2.5625. MuJoCo's
# implicitfast integrates kv implicitly and kp explicitly, which adds no damping: the same
# effective damping is kv itself.
KP = 150.0
KV = 1.78 + KP / 480.0
KV_FAST = 2.25 + KP / 480.0
FAST_DT = 1 / 60


def kv_at(dt):
    """MuJoCo's kv at `dt`: the effective damping rapier's configuration for that dt has."""
    return KV_FAST if dt == FAST_DT else KV


# sim_rapier::SERVO_ARMATURE_KG_M2: the servo gearbox's reflected rotor inertia on each of
# the 18 joints (MuJoCo's joint armature; rapier's Multibody::armature_mut).
ARMATURE_KG_M2 = 0.0073
# MuJoCo's contact reference time (solref[0]), the same at every dt: MuJoCo raises a time
# constant below 2 dt to 2 dt (its refsafe rule), so a stiffer one would change the model
# at dt 1/60; 2 x 1/60 s is the stiffest that holds at every dt of DTS. (rapier's contacts
# are springs given in Hz and a damping ratio, the same at every dt too.)
CONTACT_TIMECONST_S = 2.0 / 60.0
SECONDS = 10.0
CONTROL_HZ = 120.0
COMMAND = (0.15, 0.0, 0.0)
# The walker's defaults (sim_rapier::WalkerConfig): speed limit, heading hold, contact threshold.
MAX_SPEED_M_S = 0.25
HEADING_GAIN_PER_S, HEADING_MAX_ERROR_RAD, MAX_YAW_RATE_RAD_S = 1.5, 0.25, 0.6
# Contact sensing as the walker's (WalkerConfig::contact_load_fraction): a foot is sensed
# down when its normal force, averaged over the control period, exceeds a tenth of its
# share of the body weight, m g / 6.
CONTACT_LOAD_FRACTION = 0.1
# Load sharing from the same averaged forces, as the walker's presets (gait-core's
# load_sharing_m_s_n and load_sharing_max_m in WalkerConfig::default).
LOAD_SHARING_M_S_N, LOAD_SHARING_MAX_M = 0.0005, 0.003
STAND_HEIGHT_M = 0.09
SETTLE_S = 1.0
DTS = [1 / 1000, 1 / 480, 1 / 240, 1 / 120, 1 / 60]


def steps_per_control(dt):
    return max(1, round(1.0 / (CONTROL_HZ * dt)))


# ---------------------------------------------------------------- rapier (our walk example)


def ours(walk_bin, dt, armature=ARMATURE_KG_M2):
    # --dt with --solver-iterations retimes the default by SimConfig::with_dt: servo damping
    # compensated for the substep, 8 velocity passes for a substep above 1/480 s. At 1/60
    # the default's damping cannot be compensated: the fast preset (dt 1/60, one iteration,
    # 8 passes, control every step).
    step = (["--fast"] if dt == FAST_DT else
            ["--dt", repr(dt), "--steps-per-control", str(steps_per_control(dt)), "--solver-iterations", "1"])
    out = subprocess.run(
        [walk_bin, "--gait", "tripod", "--seconds", str(SECONDS), "--json", "--vx", str(COMMAND[0]),
         "--armature-kg-m2", repr(armature)] + step,
        check=True, capture_output=True, text=True,
    ).stdout
    s = json.loads(out)
    cpu = s["cpu_seconds"]
    return {
        "dt": dt, "speed_m_s": s["mean_speed_m_s"], "fell": s["falls"] > 0,
        "us_per_step": 1e6 * cpu / s["physics_steps"], "us_per_step_total": 1e6 * cpu / s["physics_steps"],
        "rtf": s["duration_s"] / cpu, "duty": s["duty_factor_measured"],
        "height": s["mean_height_m"] / s["nominal_height_m"],
    }


# ---------------------------------------------------------------- MuJoCo with gait-core in the loop


def urdf_legs():
    """Leg geometry, effort and velocity limits read from the URDF, as sim-rapier reads them."""
    root = ET.parse(URDF).getroot()
    joints = {j.get("name"): j for j in root.findall("joint")}
    links = {link.get("name"): link for link in root.findall("link")}

    def xyz(el, tag="origin"):
        return [float(v) for v in el.find(tag).get("xyz").split()]

    legs, effort, velocity = [], [], []
    for leg in LEGS:
        coxa, femur, tibia = (joints[f"{leg}_{r}_joint"] for r in ROLES)
        yaw = float(coxa.find("origin").get("rpy").split()[2])
        foot = next(c for c in links[tibia.find("child").get("link")].findall("collision")
                    if c.find("geometry/sphere") is not None)
        segments = [xyz(femur)[0], xyz(tibia)[0], xyz(foot)[0]]
        limits = [[float(j.find("limit").get("lower")), float(j.find("limit").get("upper"))]
                  for j in (coxa, femur, tibia)]
        legs.append(hx.LegGeometry(xyz(coxa), yaw, segments, limits))
        effort += [float(j.find("limit").get("effort")) for j in (coxa, femur, tibia)]
        velocity += [float(j.find("limit").get("velocity")) for j in (coxa, femur, tibia)]
    return hx.RobotGeometry(legs), np.array(effort), np.array(velocity)


def build_model(dt, effort, timeconst_s, armature, kv):
    spec = mujoco.MjSpec.from_file(str(URDF))
    spec.option.timestep = dt
    # The servo's kv is a stiff damper on light links: explicit (MuJoCo's default Euler
    # integrator) it is unstable above dt ~ 2 I / kv = 0.3 ms; implicitfast integrates
    # actuator damping implicitly, as rapier integrates its motors.
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Non-slipping contacts like rapier's: elliptic cones, high impratio, and one
    # reference time at every dt (CONTACT_TIMECONST_S; --timeconst-s).
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    solref = [timeconst_s, 1.0]
    solimp = [0.95, 0.99, 0.001, 0.5, 2.0]
    base = spec.body("base_link")
    base.add_freejoint()
    for body in spec.bodies:
        for g in body.geoms:
            # Robot geoms touch the floor only (rapier disables self-contacts too).
            g.contype, g.conaffinity, g.friction = 2, 1, [1.0, 0.005, 0.0001]
            g.solref, g.solimp = solref, solimp
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[20, 20, 0.1],
                            contype=1, conaffinity=2, friction=[1.0, 0.005, 0.0001],
                            solref=solref, solimp=solimp)
    for name, cap in zip(JOINTS, effort):
        # rapier ignores the URDF's <dynamics damping> (0.01); MuJoCo's loader reads it.
        joint = spec.joint(name)
        joint.armature, joint.damping = armature, [0.0, 0.0, 0.0]
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=KP, kv=kv)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-cap, cap]
    return spec.compile()


def yaw_of(qw, qx, qy, qz):
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def mujoco_walk(dt, timeconst_s=CONTACT_TIMECONST_S, armature=ARMATURE_KG_M2, kv=KV, gait="tripod"):
    geometry, effort, velocity = urdf_legs()
    model = build_model(dt, effort, timeconst_s, armature, kv)
    data = mujoco.MjData(model)
    engine = hx.GaitEngine(gait, geometry=geometry, stand_height_m=STAND_HEIGHT_M,
                           max_speed_m_s=MAX_SPEED_M_S,
                           engine={"load_sharing_m_s_n": LOAD_SHARING_M_S_N,
                                   "load_sharing_max_m": LOAD_SHARING_MAX_M})
    qadr = np.array([model.jnt_qposadr[model.joint(n).id] for n in JOINTS])
    setpoint = engine.joint_angles_rad.ravel().copy()
    data.qpos[2] = 0.2
    data.qpos[qadr] = setpoint
    mujoco.mj_forward(model, data)
    floor = model.geom("floor").id
    foot_of_geom = {}
    for g in range(model.ngeom):
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
            body = model.body(model.geom_bodyid[g]).name
            foot_of_geom[g] = LEGS.index(body.split("_")[0])
    assert sorted(foot_of_geom.values()) == list(range(6)), foot_of_geom
    # Lower the body until the lowest foot sphere is 1 mm above the floor (as ours starts).
    low = min(data.geom_xpos[g][2] - model.geom_size[g][0] for g in foot_of_geom)
    data.qpos[2] -= low - 0.001
    mujoco.mj_forward(model, data)
    nominal_height = STAND_HEIGHT_M + model.geom_size[next(iter(foot_of_geom))][0]
    contact_load_n = CONTACT_LOAD_FRACTION * mujoco.mj_getTotalmass(model) * 9.81 / 6.0

    spc = steps_per_control(dt)
    control_dt = spc * dt
    ticks = round(SECONDS / control_dt)
    max_step = velocity * dt
    start_xy = data.qpos[:2].copy()
    heading_ref = yaw_of(*data.qpos[3:7])
    force = np.zeros(6)
    f6 = np.zeros(6)
    contacts = np.zeros(6, dtype=bool)
    in_contact_ticks = np.zeros(6)
    counted_ticks = 0
    height_sum = 0.0
    fell = False
    physics_ns = 0
    cpu0 = time.process_time_ns()
    for tick in range(ticks):
        # Heading hold, as sim_rapier::Walker::heading_hold.
        yaw = yaw_of(*data.qpos[3:7])
        heading_ref += COMMAND[2] * control_dt
        err = max(-HEADING_MAX_ERROR_RAD, min(HEADING_MAX_ERROR_RAD, wrap(heading_ref - yaw)))
        heading_ref = yaw + err
        yaw_rate = max(-MAX_YAW_RATE_RAD_S, min(MAX_YAW_RATE_RAD_S, COMMAND[2] + HEADING_GAIN_PER_S * err))
        engine.tick(control_dt, [COMMAND[0], COMMAND[1], yaw_rate], contacts, force)
        target = engine.joint_angles_rad.ravel()
        force[:] = 0.0
        for _ in range(spc):
            # The servo setpoint slews at the URDF velocity limit, as sim-rapier's.
            setpoint += np.clip(target - setpoint, -max_step, max_step)
            data.ctrl[:] = setpoint
            t0 = time.process_time_ns()
            mujoco.mj_step(model, data)
            physics_ns += time.process_time_ns() - t0
            # Normal force on each foot sphere, averaged over the control period: with
            # these stiff contacts a loaded MuJoCo foot chatters (0 N and 4 N on
            # alternate steps), which a last-step reading would report as lift-offs.
            for i in range(data.ncon):
                c = data.contact[i]
                g = c.geom1 if c.geom2 == floor else c.geom2 if c.geom1 == floor else -1
                if g in foot_of_geom:
                    mujoco.mj_contactForce(model, data, i, f6)
                    force[foot_of_geom[g]] += f6[0] / spc
        contacts = force > contact_load_n
        if (tick + 1) * control_dt >= SETTLE_S:
            in_contact_ticks += contacts
            counted_ticks += 1
            height_sum += data.qpos[2]
        qw, qx, qy, qz = data.qpos[3:7]
        tilt = math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy))))
        if data.qpos[2] < 0.5 * nominal_height or tilt > 0.7:
            fell = True
    total_ns = time.process_time_ns() - cpu0
    # MuJoCo resets a diverged simulation and only warns: count that as a failure.
    if not np.all(np.isfinite(data.qpos)) or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
        fell = True
    n = ticks * spc
    dist = float(np.linalg.norm(data.qpos[:2] - start_xy))
    return {"dt": dt, "speed_m_s": dist / (ticks * control_dt), "fell": fell,
            "us_per_step": 1e-3 * physics_ns / n, "us_per_step_total": 1e-3 * total_ns / n,
            "rtf": ticks * control_dt / (1e-9 * physics_ns),
            "rtf_total": ticks * control_dt / (1e-9 * total_ns),
            "duty": list(in_contact_ticks / max(counted_ticks, 1)),
            "height": height_sum / max(counted_ticks, 1) / nominal_height}


# ---------------------------------------------------------------- report


def stable(runs):
    """The runs of a dt sweep (finest dt first) that are stable: no fall, a finite speed
    within 5 % of the finest dt's."""
    ref = runs[0]["speed_m_s"]
    return [r for r in runs if not r["fell"] and math.isfinite(r["speed_m_s"])
            and abs(r["speed_m_s"] - ref) <= 0.05 * abs(ref)]


def best(runs):
    ok = stable(runs)
    return max(ok, key=lambda r: r["dt"]) if ok else None


def duty(r):
    return f"{min(r['duty']):.2f}-{max(r['duty']):.2f}"


def report(rapier, mj):
    print(f"{'dt':>7} | {'rapier us/step':>14} {'speed':>6} {'RTF':>5} {'duty':>9} {'height':>6} {'fell':>5} | "
          f"{'MuJoCo us/step':>14} {'+ctrl':>6} {'speed':>6} {'RTF':>5} {'duty':>9} {'height':>6} {'fell':>5}")
    for a, b in zip(rapier, mj):
        print(f"1/{round(1 / a['dt']):<5} | {a['us_per_step']:14.1f} {a['speed_m_s']:6.3f} {a['rtf']:5.0f} "
              f"{duty(a):>9} {a['height']:6.3f} {str(a['fell']):>5} | {b['us_per_step']:14.1f} "
              f"{b['us_per_step_total']:6.1f} {b['speed_m_s']:6.3f} {b['rtf']:5.0f} {duty(b):>9} "
              f"{b['height']:6.3f} {str(b['fell']):>5}")
    a240 = rapier[DTS.index(1 / 240)]["us_per_step"]
    b240 = mj[DTS.index(1 / 240)]
    print(f"\nper step at dt 1/240 (one solver iteration): rapier {a240:.1f} us, MuJoCo {b240['us_per_step']:.1f} us "
          f"physics ({b240['us_per_step_total']:.1f} us with the Python controller): "
          f"MuJoCo {a240 / b240['us_per_step']:.1f}x faster per step")
    ra, rb = best(rapier), best(mj)
    if ra and rb:
        print(f"largest stable dt (speed within 5 % of dt 1/1000): rapier 1/{round(1 / ra['dt'])} "
              f"({ra['rtf']:.0f}x real time), MuJoCo 1/{round(1 / rb['dt'])} ({rb['rtf']:.0f}x physics only, "
              f"{rb['rtf_total']:.0f}x with the controller); real-time factor rapier/MuJoCo "
              f"{ra['rtf'] / rb['rtf']:.2f} (physics only), {ra['rtf'] / rb['rtf_total']:.2f} (total)")
    else:
        print(f"no stable dt found: rapier {ra}, MuJoCo {rb}")


# ---------------------------------------------------------------- the walker's presets

# The gaits with their nominal duty factors, 1 - k/6 (Wilson 1966).
NOMINAL_DUTY = {"tripod": 0.5, "tetrapod": 2.0 / 3.0, "wave": 5.0 / 6.0}
# The walker's presets as the walk example selects them (WalkerConfig::default, ::balanced
# and ::fast), each as it ships: armature, damping, passes and control rate its own.
PRESETS = [("accurate", []), ("balanced", ["--balanced"]), ("fast", ["--fast"])]


def preset_walk(walk_bin, flags, gait, armature):
    s = json.loads(subprocess.run(
        [walk_bin, "--gait", gait, "--seconds", str(SECONDS), "--json", "--vx", str(COMMAND[0]),
         "--armature-kg-m2", repr(armature)] + flags,
        check=True, capture_output=True, text=True,
    ).stdout)
    return {"rtf": s["duration_s"] / s["cpu_seconds"], "speed_m_s": s["mean_speed_m_s"],
            "off": worst_off(s["duty_factor_measured"], gait),
            "fell": s["falls"] > 0}


def worst_off(duty, gait):
    """The worst leg's distance from `gait`'s nominal duty factor."""
    return max(abs(d - NOMINAL_DUTY[gait]) for d in duty)


def mujoco_dts(gait, timeconst_s, armature):
    """MuJoCo's two dts for `gait` from a sweep over DTS: the largest at which its walk is
    stable (no fall, speed within 5 % of its dt 1/1000 walk: `best`'s rule) and the
    largest that is also in the duty band (every leg within 0.05 of nominal, the target
    the walker's presets are held to), or None."""
    runs = [mujoco_walk(dt, timeconst_s, armature, kv_at(dt), gait) for dt in DTS]
    ok = stable(runs)
    in_band = [r for r in ok if worst_off(r["duty"], gait) <= 0.05]
    largest = lambda rs: max(rs, key=lambda r: r["dt"])["dt"] if rs else None
    return largest(ok), largest(in_band)


def presets_report(walk_bin, rounds, timeconst_s, armature):
    """Each preset walks each gait, beside MuJoCo walking the same gait at its own dts
    (`mujoco_dts`), interleaved `rounds` times; the fastest round's real-time factor is
    kept (the walks are deterministic: every round's metrics are the same)."""
    dts = {g: mujoco_dts(g, timeconst_s, armature) for g in NOMINAL_DUTY}
    ours = {(p, g): [] for p, _ in PRESETS for g in NOMINAL_DUTY}
    mj = {(g, dt): [] for g in NOMINAL_DUTY for dt in set(dts[g]) if dt is not None}
    for _ in range(rounds):
        for g in NOMINAL_DUTY:
            for name, flags in PRESETS:
                ours[(name, g)].append(preset_walk(walk_bin, flags, g, armature))
            for (gg, dt), runs in mj.items():
                if gg == g:
                    runs.append(mujoco_walk(dt, timeconst_s, armature, kv_at(dt), g))
    print(f"\nthe walker's presets and MuJoCo (physics only, at its own dt per gait), each gait {SECONDS:g} s "
          f"at {COMMAND[0]:g} m/s, best of {rounds} interleaved rounds: real time on one core / worst "
          f"leg's |duty - nominal| / speed m/s")
    print(f"{'':>30} | " + " | ".join(f"{g:^34}" for g in NOMINAL_DUTY))
    for name, _ in PRESETS:
        cells = []
        for g in NOMINAL_DUTY:
            r = max(ours[(name, g)], key=lambda x: x["rtf"])
            cells.append(f"{r['rtf']:5.0f}x {r['off']:.3f} {r['speed_m_s']:.3f}{' FELL' if r['fell'] else ''}")
        print(f"{'rapier ' + name:>30} | " + " | ".join(f"{c:^34}" for c in cells))
    for which, label in [(0, "largest stable dt"), (1, "largest dt in the duty band")]:
        cells = []
        for g in NOMINAL_DUTY:
            dt = dts[g][which]
            if dt is None:
                cells.append("none")
                continue
            r = max(mj[(g, dt)], key=lambda x: x["rtf"])
            cells.append(f"1/{round(1 / dt)}: {r['rtf']:5.0f}x {worst_off(r['duty'], g):.3f} {r['speed_m_s']:.3f}"
                         f" ({r['rtf_total']:.0f}x with ctrl)")
        print(f"{'MuJoCo, ' + label:>30} | " + " | ".join(f"{c:^34}" for c in cells))
    return {"ours": {f"{p}/{g}": v for (p, g), v in ours.items()},
            "mujoco": {f"{g}/1/{round(1 / dt)}": v for (g, dt), v in mj.items()}}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--walk-bin", required=True)
    ap.add_argument("--json", help="also write the runs here")
    ap.add_argument("--timeconst-s", type=float, default=CONTACT_TIMECONST_S,
                    help="MuJoCo contact reference time, s, at every dt (at least 2 x the largest "
                         "dt, or MuJoCo raises it there)")
    ap.add_argument("--armature-kg-m2", type=float, default=ARMATURE_KG_M2,
                    help="joint armature of the 18 servos on both sides (0 turns it off)")
    ap.add_argument("--presets-rounds", type=int, default=3,
                    help="rounds of the presets table (0 leaves it out)")
    args = ap.parse_args()
    if args.presets_rounds < 0:
        ap.error(f"--presets-rounds must be 0 or more, got {args.presets_rounds}")
    walk_bin = str(pathlib.Path(args.walk_bin).resolve())
    json_path = pathlib.Path(args.json).resolve() if args.json else None
    if json_path and not json_path.parent.is_dir():
        ap.error(f"--json: no directory {json_path.parent}")
    print(f"load average {os.getloadavg()[0]:.2f} (machine with {os.cpu_count()} cores), "
          f"MuJoCo {mujoco.__version__}, contact reference time {args.timeconst_s:g} s, "
          f"armature {args.armature_kg_m2:g} kg m2, servo kv {KV:g} ({KV_FAST:g} at dt 1/60)")
    rapier, mj = [], []
    with tempfile.TemporaryDirectory() as tmp:
        # MuJoCo writes MUJOCO_LOG.TXT into the working directory on a divergence.
        os.chdir(tmp)
        # Interleaved, so that a change in the machine's load hits both engines alike.
        for dt in DTS:
            rapier.append(ours(walk_bin, dt, args.armature_kg_m2))
            mj.append(mujoco_walk(dt, args.timeconst_s, args.armature_kg_m2, kv_at(dt)))
        report(rapier, mj)
        presets = None
        if args.presets_rounds > 0:
            presets = presets_report(walk_bin, args.presets_rounds, args.timeconst_s, args.armature_kg_m2)
    if json_path:
        json_path.write_text(json.dumps({"rapier": rapier, "mujoco": mj, "presets": presets}, indent=1))


if __name__ == "__main__":
    main()
