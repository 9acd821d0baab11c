"""Walking on five legs from Python: a leg disabled at run time (issue 14)."""

import numpy as np
import pytest

import pyhexapod as hx
from conftest import cargo_json


@pytest.mark.parametrize("leg", ["LM", "RF"])
def test_walker_on_five_legs(leg):
    # The bar: no fall, 0.3 body lengths/s or more, heading within 5 degrees.
    w = hx.Walker("tripod")
    w.disable_leg(leg)
    assert w.disabled_leg == leg
    n = int(round(10.0 / w.control_dt_s))
    rec = w.run(np.tile([0.15, 0.0, 0.0], (n, 1)))
    s = w.summary()
    assert s["falls"] == 0
    assert s["mean_speed_body_lengths_s"] >= 0.3
    assert abs(s["heading_change_deg"]) < 5.0
    i = hx.LEG_NAMES.index(leg)
    # Stowed for the second half: never in stance, never touching the ground.
    assert not rec["stance"][n // 2 :, i].any()
    assert not rec["contacts"][n // 2 :, i].any()
    w.enable_leg(leg)
    assert w.disabled_leg is None


def test_five_legs_equal_the_rust_example():
    rust = cargo_json("walk", "--gait", "tripod", "--disable-leg", "RM", "--seconds", "3", "--json")
    w = hx.Walker("tripod")
    w.disable_leg("RM")
    n = int(round(3.0 / w.control_dt_s))
    w.run(np.tile([0.15, 0.0, 0.0], (n, 1)))
    py = w.summary()
    for key in ("distance_m", "heading_change_deg", "duty_factor_measured", "falls"):
        assert py[key] == rust[key], key


def test_engine_five_leg_gait_and_back():
    e = hx.GaitEngine("tripod")
    e.run(0.01, np.tile([0.08, 0.0, 0.0], (200, 1)))
    e.disable_leg(3)
    assert e.disabled_leg == "RM"
    out = e.run(0.01, np.tile([0.08, 0.0, 0.0], (800, 1)))
    late = out["stance"][400:]
    # RM stowed; of the other five, at least four always down (duty factor 4/5).
    assert not late[:, 3].any()
    assert late.sum(axis=1).min() >= 4
    duty = late.mean(axis=0)
    assert duty[[0, 1, 2, 4, 5]] == pytest.approx(0.8, abs=0.05)
    e.enable_leg("RM")
    out = e.run(0.01, np.tile([0.08, 0.0, 0.0], (800, 1)))
    assert out["stance"][400:, 3].mean() == pytest.approx(0.5, abs=0.05)


def test_five_leg_errors_name_the_legs():
    e = hx.GaitEngine("tripod")
    e.disable_leg("RM")
    with pytest.raises(hx.GaitError, match="LF.*RM"):
        e.disable_leg("LF")
    with pytest.raises(ValueError, match="unknown leg"):
        e.disable_leg("XX")
    with pytest.raises(IndexError):
        e.disable_leg(6)
    assert e.disabled_leg == "RM"
    w = hx.Walker("tripod")
    w.disable_leg("LH")
    with pytest.raises(hx.GaitError):
        w.disable_leg("RH")


def test_sensed_contacts_are_what_the_duty_factor_counts():
    # Sensed contacts (load averaged over the control period) are what the
    # summary's measured duty factor counts: the same fraction of ticks.
    w = hx.Walker("tripod")
    n = int(round(4.0 / w.control_dt_s))
    down = np.zeros(6)
    for _ in range(n):
        w.tick([0.15, 0.0, 0.0])
        down += w.sensed_contacts
    assert w.sensed_contacts.shape == (6,) and w.sensed_contacts.dtype == bool
    frac = down / n
    # Tripod: each foot down about half the time (measured 0.51-0.55).
    assert np.all((frac > 0.4) & (frac < 0.65)), frac


def test_foot_loads_carry_the_body_and_decide_the_sensed_contacts():
    # The load cells' reading: the six mean normal forces over a control period carry
    # the body's weight (mean over a walk, within 5 %: the feet also push it along), and a
    # foot is sensed down above a tenth of its share of the weight (m g / 6).
    w = hx.Walker("tripod")
    weight_n = w.total_mass_kg * 9.81
    threshold_n = 0.1 * weight_n / 6.0
    totals = []
    for _ in range(int(round(3.0 / w.control_dt_s))):
        w.tick([0.15, 0.0, 0.0])
        loads = w.foot_loads_n
        assert loads.shape == (6,)
        assert np.array_equal(w.sensed_contacts, loads > threshold_n)
        totals.append(loads.sum())
    assert abs(np.mean(totals[60:]) / weight_n - 1.0) < 0.05, np.mean(totals[60:])
