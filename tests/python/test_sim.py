"""sim-rapier from Python: the walker, MCAP logs, equality with the Rust example."""

import numpy as np
import pytest
from mcap.reader import make_reader

import pyhexapod as hx
from conftest import cargo_json


def test_walker_stands_and_walks():
    w = hx.Walker("tripod")
    assert w.total_mass_kg > 1.0
    z0 = w.position_m[2]
    assert 0.05 < z0 < 0.2
    n = int(round(2.0 / w.control_dt_s))
    rec = w.run(np.tile([0.1, 0.0, 0.0], (n, 1)))
    assert rec["position_m"].shape == (n, 3) and rec["joint_angles_rad"].shape == (n, 6, 3)
    assert rec["position_m"][-1, 0] > 0.1
    assert not w.fallen and w.contacts.sum() >= 3
    s = w.summary()
    assert s["falls"] == 0 and s["distance_m"] > 0.1
    assert w.observation().shape == (hx.OBS_LEN,)
    w.reset()
    assert w.time_s == 0.0 and w.position_m[2] == pytest.approx(z0)


def test_short_walk_equals_rust():
    seconds = 2.0
    rust = cargo_json("walk", "--gait", "tetrapod", "--seconds", str(seconds), "--vx", "0.1", "--json")
    w = hx.Walker("tetrapod")
    n = int(round(seconds / w.control_dt_s))
    w.run(np.tile([0.1, 0.0, 0.0], (n, 1)))
    py = w.summary()
    for key in ("distance_m", "mean_height_m", "heading_change_deg", "physics_steps", "duty_factor_measured", "falls"):
        assert py[key] == rust[key], key


def test_mcap_from_python_reads_with_official_reader(tmp_path):
    path = tmp_path / "walk.mcap"
    w = hx.Walker()
    w.log_mcap(path, rate_hz=20.0)
    w.run(np.tile([0.1, 0.0, 0.0], (120, 1)))
    w.finish_log()
    with open(path, "rb") as f:
        reader = make_reader(f)
        topics = {}
        last_ns = -1
        for schema, channel, message in reader.iter_messages():
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            assert schema.encoding == "jsonschema"
            assert message.log_time >= 0
            last_ns = max(last_ns, message.log_time)
    assert "/tf" in topics and topics["/tf"] >= 10
    # Logged with simulation time: 120 ticks of 2/240 s = 1 s.
    assert last_ns <= 1_100_000_000


def test_walls_and_gait_switch():
    w = hx.Walker()
    w.add_wall([0.6, 0.0, 0.1], [0.05, 0.5, 0.1])
    w.run(np.tile([0.1, 0.0, 0.0], (50, 1)))
    w.set_gait(hx.Gait.wave())
    w.run(np.tile([0.05, 0.0, 0.0], (50, 1)))
    assert not w.fallen


def test_escape_experiment_in_physics():
    w = hx.Walker()
    r = w.run_escape_experiment([0.0, -0.3], "away", iterations=3, step_s=0.5)
    assert r["path_m"].shape == (4, 2)
    assert r["distance_m"][-1] > 0.3  # walked away from the toad
    assert not w.fallen


def test_maze_experiment_rejects_a_route_through_walls():
    maze = hx.Maze("S.\n.G\n")
    route = maze.shortest_routes(1)[0]
    w = hx.Walker()
    with pytest.raises(hx.SimError):
        w.run_maze_experiment(maze, route, cell_m=0.2)  # cells too small for the robot


def test_fast_preset_controls_at_60_hz_and_walks_forward():
    w = hx.Walker("tripod", preset="fast")
    assert w.control_dt_s == pytest.approx(1.0 / 60.0)
    x0 = w.position_m[0]
    n = int(round(3.0 / w.control_dt_s))
    assert n == 180
    rec = w.run(np.tile([0.1, 0.0, 0.0], (n, 1)))
    assert rec["time_s"][-1] == pytest.approx(3.0)
    # 0.3 m commanded over 3 s; the start-up takes some of it.
    assert rec["position_m"][-1, 0] - x0 > 0.2
    assert not w.fallen and w.summary()["falls"] == 0


def test_accurate_preset_is_the_default_and_the_old_timing():
    default, accurate = hx.Walker("tripod"), hx.Walker("tripod", preset="accurate")
    explicit = hx.Walker("tripod", dt_s=1.0 / 240.0, physics_steps_per_control=2, solver_iterations=2)
    for w in (default, accurate, explicit):
        assert w.control_dt_s == pytest.approx(1.0 / 120.0)
        w.run(np.tile([0.1, 0.0, 0.0], (60, 1)), record=False)
    assert np.array_equal(default.observation(), accurate.observation())
    assert np.array_equal(default.observation(), explicit.observation())
    fast = hx.Walker("tripod", preset="fast")
    fast.run(np.tile([0.1, 0.0, 0.0], (30, 1)), record=False)
    assert fast.time_s == pytest.approx(default.time_s)
    assert not np.array_equal(fast.observation(), default.observation())


def test_balanced_preset_is_the_fast_one_in_two_substeps():
    # The fast preset retimed to two solver iterations is the balanced one, bit for bit;
    # its wave keeps every leg's measured duty factor within 0.05 of 5/6 (issue 13;
    # the fast preset's worst leg is 0.084 off; sim-rapier's walk tests check the rest).
    balanced = hx.Walker("wave", preset="balanced")
    retimed = hx.Walker("wave", preset="fast", solver_iterations=2)
    assert balanced.control_dt_s == pytest.approx(1.0 / 60.0)
    n = int(round(10.0 / balanced.control_dt_s))
    for w in (balanced, retimed):
        w.run(np.tile([0.15, 0.0, 0.0], (n, 1)), record=False)
    assert np.array_equal(balanced.observation(), retimed.observation())
    duty = np.asarray(balanced.summary()["duty_factor_measured"])
    assert np.abs(duty - 5.0 / 6.0).max() <= 0.05, duty


def test_timing_arguments_retime_the_preset():
    # physics_steps_per_control replaces the preset's; dt_s keeps its solver iterations.
    assert hx.Walker(preset="fast", physics_steps_per_control=2).control_dt_s == pytest.approx(2.0 / 60.0)
    assert hx.Walker(preset="fast", dt_s=1.0 / 120.0).control_dt_s == pytest.approx(1.0 / 120.0)
    assert hx.Walker(preset="accurate", physics_steps_per_control=1).control_dt_s == pytest.approx(1.0 / 240.0)
    # The accurate preset cannot be retimed to the fast one's step (damping compensation).
    with pytest.raises(hx.SimError, match="dt_s"):
        hx.Walker(preset="accurate", dt_s=1.0 / 60.0, solver_iterations=1)
    with pytest.raises(hx.SimError, match="dt_s"):
        hx.Walker(preset="fast", dt_s=1.0 / 30.0)


@pytest.mark.parametrize("make", [lambda p: hx.Walker(preset=p), lambda p: hx.VecWalker(2, preset=p)])
def test_unknown_preset_is_named_with_the_choices(make):
    with pytest.raises(hx.SimError, match=r'unknown preset "Fast" \(accurate, balanced, fast\)'):
        make("Fast")


def test_vec_walker_preset_matches_the_single_walker():
    v = hx.VecWalker(2, "tripod", preset="fast")
    assert v.control_dt_s == pytest.approx(1.0 / 60.0)
    w = hx.Walker("tripod", preset="fast")
    for _ in range(20):
        obs, fallen = v.step(np.tile([0.1, 0.0, 0.0], (2, 1)))
        w.tick([0.1, 0.0, 0.0])
    assert not fallen.any()
    assert np.array_equal(obs[0], w.observation()) and np.array_equal(obs[1], w.observation())
    assert hx.VecWalker(1).control_dt_s == pytest.approx(1.0 / 120.0)
