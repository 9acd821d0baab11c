"""sim-rapier from Python: the walker, MCAP logs, equality with the Rust example."""

import numpy as np
import pytest

import pyhexapod as hx
from conftest import cargo_json


def test_walker_stands_and_walks():
    w = hx.Walker("tripod")
    assert w.total_mass_kg > 1.0
    z0 = w.position_m[2]
    assert 0.05 < z0 < 0.2 and w.contacts.all()
    n = int(round(2.0 / w.control_dt_s))
    rec = w.run(np.tile([0.1, 0.0, 0.0], (n, 1)))
    assert rec["position_m"].shape == (n, 3) and rec["joint_angles_rad"].shape == (n, 6, 3)
    assert rec["position_m"][-1, 0] > 0.1
    assert not w.fallen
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


def test_walls_and_gait_switch():
    w = hx.Walker()
    w.add_wall([0.6, 0.0, 0.1], [0.05, 0.5, 0.1])
    w.run(np.tile([0.1, 0.0, 0.0], (50, 1)))
    w.set_gait(hx.Gait.wave())
    w.run(np.tile([0.05, 0.0, 0.0], (50, 1)))
    assert not w.fallen
