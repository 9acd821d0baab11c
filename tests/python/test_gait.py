"""gait-core from Python: Table 2, gaits, kinematics, the engine."""

import numpy as np
import pytest

import pyhexapod as hx
from conftest import cargo_json

SWING, STANCE = "swing", "stance"

# The paper's Table 2, rows LH, LM, LF, RH, RM, RF.
TABLE_2 = [
    [SWING, STANCE, SWING, STANCE],
    [STANCE, SWING, STANCE, SWING],
    [SWING, STANCE, SWING, STANCE],
    [STANCE, SWING, STANCE, SWING],
    [SWING, STANCE, SWING, STANCE],
    [STANCE, SWING, STANCE, SWING],
]


def test_table2_is_the_papers():
    assert hx.table2_row_order() == ["LH", "LM", "LF", "RH", "RM", "RF"]
    assert hx.table2() == TABLE_2


def test_table2_equals_rust_example():
    rust = cargo_json("gait", "--gait", "tripod", "--iterations", "4", "--json")
    by_leg = dict(zip(rust["legs"], rust["phases"]))
    ours = dict(zip(hx.table2_row_order(), hx.table2(4)))
    assert ours == by_leg


def test_coordinator_cycles_s1_to_s4():
    c = hx.Coordinator()
    s0 = c.states()
    # Tripod A (LH=0, LF=4, RM=3) starts in s1, tripod B in s3.
    assert list(s0) == [1, 3, 3, 1, 1, 3]
    stance, states = c.iterate()
    assert states.shape == (6, 2) and stance.dtype == bool
    assert list(stance) == [False, True, True, False, False, True]
    assert list(c.states()) == [((s + 1) % 4) + 1 for s in s0]


@pytest.mark.parametrize(
    "gait, duty, feet",
    [(hx.Gait.tripod(), 0.5, 3), (hx.Gait.tetrapod(), 2 / 3, 4), (hx.Gait.wave(), 5 / 6, 5)],
)
def test_regular_gaits_duty_and_support(gait, duty, feet):
    assert gait.duty_factor == pytest.approx(duty, abs=1e-6)
    assert gait.min_feet_down == feet
    # Sample between switching instants (exactly on one, f32 rounding picks a side).
    stance = gait.stance_at((np.arange(240) + 0.5) / 240)
    assert stance.shape == (240, 6)
    assert stance.mean(axis=0) == pytest.approx(np.full(6, duty), abs=0.01)
    assert stance.sum(axis=1).min() == feet


def test_gait_by_name_and_custom():
    assert hx.Gait.from_name("ripple") == hx.Gait.tetrapod()
    g = hx.Gait.custom(0.5, [0.0, 0.5, 0.5, 0.0, 0.0, 0.5])
    assert g.offsets_cycles.shape == (6,)
    assert hx.Gait.for_speed(1.0).duty_factor == pytest.approx(0.5)
    with pytest.raises(hx.GaitError):
        hx.Gait.custom(0.5, [0.0] * 6)  # all legs swing together: fewer than 3 feet down
    with pytest.raises(hx.GaitError):
        hx.Gait.from_name("gallop")


def test_forward_inverse_round_trip():
    geo = hx.RobotGeometry()
    engine = hx.GaitEngine()
    q = engine.joint_angles_rad
    feet = geo.forward(q)
    assert feet.shape == (6, 3)
    # Standing feet are on the ground plane z = -0.09 m.
    assert feet[:, 2] == pytest.approx(np.full(6, -0.09), abs=1e-4)
    assert geo.inverse(feet) == pytest.approx(q, abs=1e-4)
    leg = geo.leg("LF")
    batch = leg.forward(np.tile(q[4], (10, 1)))
    assert batch.shape == (10, 3)
    assert leg.inverse(batch) == pytest.approx(np.tile(q[4], (10, 1)), abs=1e-4)
    assert leg.joint_positions(q[4]).shape == (4, 3)


def test_custom_geometry():
    leg = hx.LegGeometry([0.1, 0.05, 0.0], 0.5, [0.05, 0.07, 0.12])
    assert leg.segments_m == pytest.approx([0.05, 0.07, 0.12])
    assert leg.limits_rad.shape == (3, 2)
    # Straight leg: the foot lies at the sum of the segments along the mount yaw.
    foot = leg.forward([0.0, 0.0, 0.0])
    assert foot == pytest.approx([0.1 + 0.24 * np.cos(0.5), 0.05 + 0.24 * np.sin(0.5), 0.0], abs=1e-5)
    robot = hx.RobotGeometry([leg] * 6)
    assert robot.leg(0).mount_yaw_rad == pytest.approx(0.5)
    with pytest.raises(hx.KinematicsError):
        leg.inverse([1.0, 1.0, 0.0])  # out of reach


def test_engine_walks_a_tripod():
    engine = hx.GaitEngine("tripod")
    n = 400
    out = engine.run(0.01, np.tile([0.08, 0.0, 0.0], (n, 1)))
    assert out["stance"].shape == (n, 6)
    assert out["joint_angles_rad"].shape == (n, 6, 3)
    assert out["stance"].sum(axis=1).min() >= 3
    # After the acceleration ramp the tripod's duty factor is one half.
    assert out["stance"][200:].mean() == pytest.approx(0.5, abs=0.05)
    assert out["velocity"][-1] == pytest.approx([0.08, 0.0, 0.0], abs=1e-5)
    engine.tick(0.01, [0.08, 0.0, 0.1], contacts=np.ones(6, dtype=bool))
    assert engine.limb_state.min() >= 1 and engine.limb_state.max() <= 4


def test_engine_speed_limit_is_configurable():
    # gait-core's default limit (0.12 m/s) refuses the simulated walker's 0.15 m/s command;
    # the walker's own limit (0.25 m/s) is available to Python controllers too.
    with pytest.raises(hx.GaitError):
        hx.GaitEngine("tripod").tick(0.01, [0.15, 0.0, 0.0])
    engine = hx.GaitEngine("tripod", max_speed_m_s=0.25)
    engine.run(0.01, np.tile([0.15, 0.0, 0.0], (200, 1)))
    assert engine.velocity[0] == pytest.approx(0.15, abs=1e-5)
    for bad in (np.nan, 0.0, -1.0):
        with pytest.raises(ValueError):
            hx.GaitEngine(max_speed_m_s=bad)


def test_engine_walks_a_gait_at_its_top_speed():
    # The wave (duty 5/6) with swings of at least 0.2 s and 0.06 m strokes tops out at
    # 0.06 x (1/6) / (5/6 x 0.2) = 0.06 m/s; commanded 0.1 m/s it walks that, and says so.
    engine = hx.GaitEngine("wave", engine={"min_swing_s": 0.2})
    assert engine.top_speed_m_s == pytest.approx(0.06, rel=1e-5)
    engine.run(0.01, np.tile([0.1, 0.0, 0.0], (400, 1)))
    assert engine.velocity[0] == pytest.approx(0.06, abs=1e-5)
    assert engine.frequency_hz <= 1.0 / 1.2 + 1e-4
    # Out of range (0.01-10 s) is an error that names it.
    with pytest.raises(hx.GaitError, match="min swing"):
        hx.GaitEngine("wave", engine={"min_swing_s": 0.0})


def test_engine_shares_load_over_the_stance_feet():
    # Load sharing at 0.002 m/s/N: from the same state, one tick with RH sensed down but
    # unloaded and the others at 4 N lowers RH's foot by 0.002 x (mean - 0) x dt and raises
    # the others a little; the height moves add up to nothing.
    def settled():
        e = hx.GaitEngine("wave", engine={"load_sharing_m_s_n": 0.002})
        e.run(0.01, np.tile([0.05, 0.0, 0.0], (300, 1)))
        return e

    even, uneven = settled(), settled()
    down = np.asarray(even.stance, dtype=bool)
    loads = np.where(down, 4.0, 0.0)
    uneven_loads = loads.copy()
    uneven_loads[1] = 0.0  # RH
    assert down[1]
    even.tick(0.01, [0.05, 0.0, 0.0], contacts=down, loads_n=loads)
    uneven.tick(0.01, [0.05, 0.0, 0.0], contacts=down, loads_n=uneven_loads)
    dz = np.asarray(uneven.foot_body_m)[:, 2] - np.asarray(even.foot_body_m)[:, 2]
    sharing = down & np.asarray(even.stance, dtype=bool)
    mean = uneven_loads[sharing].mean()
    assert dz[1] == pytest.approx(-0.002 * mean * 0.01, abs=1e-7)
    assert abs(dz.sum()) < 1e-7
    # Bad loads are GaitErrors that name them; loads need contacts.
    for bad in (np.nan, -1.0):
        with pytest.raises((hx.GaitError, ValueError), match="load"):
            even.tick(0.01, [0.05, 0.0, 0.0], contacts=down, loads_n=np.where(down, bad, 0.0))
    with pytest.raises(hx.GaitError, match="loads_n needs contacts"):
        even.tick(0.01, [0.05, 0.0, 0.0], loads_n=loads)


def test_engine_gait_switch_keeps_support():
    engine = hx.GaitEngine()
    engine.run(0.01, np.tile([0.05, 0.0, 0.0], (100, 1)))
    engine.set_gait("wave")
    out = engine.run(0.01, np.tile([0.05, 0.0, 0.0], (300, 1)))
    assert out["stance"].sum(axis=1).min() >= 3
    assert engine.gait == hx.Gait.wave()


def test_stability_margin():
    engine = hx.GaitEngine()
    m = hx.stability_margin_m(engine.foot_body_m, np.ones(6, dtype=bool), [0.0, 0.0])
    assert m is not None and m > 0.05
    assert hx.stability_margin_m(engine.foot_body_m, [True, True, False, False, False, False], [0.0, 0.0]) is None
