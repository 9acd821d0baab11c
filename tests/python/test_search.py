"""The gait search (issue 15): a pure, seeded evaluation of gait parameters,
CMA-ES over them, the same history serially and on Ray workers, retries of
dead workers, rollouts in Ray actors, and bad input stopped on the driver."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import pyhexapod as hx
from conftest import ROOT
from pyhexapod import search as S

ray = pytest.importorskip("ray")
pytest.importorskip("cma")

from pyhexapod.distributed import RayRunner, RolloutPool, linear_policy, rollouts, serial_rollouts  # noqa: E402

WALK_S = 2.0


def _walk(walker: hx.Walker, speed: float, seconds: float) -> dict:
    n = int(round(seconds / walker.control_dt_s))
    walker.run(np.tile([speed, 0.0, 0.0], (n, 1)), record=False)
    return walker.summary()


def test_default_params_walk_as_the_default_walker():
    # GaitParams() is Walker("tripod") at 0.1 m/s: with the noise off the
    # metrics are the walker's own, bit for bit.
    m = S.evaluate(S.GaitParams(), seconds=WALK_S, noise=0.0)
    s = _walk(hx.Walker("tripod"), 0.10, WALK_S)
    assert m["cost_of_transport"] == s["cost_of_transport"]
    assert m["speed_m_s"] == s["mean_forward_speed_m_s"]
    assert m["stability_margin_m"] == s["stability_margin_m"][0]
    assert m["falls"] == 0 and m["stopped"] is None
    assert 0.085 < m["speed_m_s"] < 0.105


@pytest.mark.parametrize(
    "field, value, option",
    [
        ("frequency_hz", 1.3, "min_frequency_hz"),
        ("lift_height_m", 0.02, "lift_height_m"),
        ("stance_width_m", 0.165, "foot_radius_m"),
        ("stance_height_m", 0.10, "stand_height_m"),
    ],
)
def test_each_parameter_reaches_the_engine(field, value, option):
    # The parameter sets the engine option of its name: the walk equals a
    # walker built with that option, and differs from the default walk.
    p = dataclasses.replace(S.GaitParams(), **{field: value})
    m = S.evaluate(p, seconds=WALK_S, noise=0.0)
    s = _walk(hx.Walker("tripod", engine={option: value}), 0.10, WALK_S)
    assert m["cost_of_transport"] == s["cost_of_transport"]
    default = S.evaluate(S.GaitParams(), seconds=WALK_S, noise=0.0)
    assert m["cost_of_transport"] != default["cost_of_transport"]


def test_duty_factor_and_family_make_the_gait():
    # A given duty factor keeps the family's contralateral lag (Gait.metachronal);
    # the named gaits are the family at their own duty.
    assert S.GaitParams(duty_factor=0.6).gait_object() == hx.Gait.metachronal(0.6, 0.5)
    assert S.GaitParams(gait="tetrapod", duty_factor=0.7).gait_object() == hx.Gait.metachronal(0.7, 1.0 / 3.0)
    assert S.GaitParams(gait="tetrapod").gait_object() == hx.Gait.tetrapod()
    assert S.GaitParams(gait="wave").gait_object() == hx.Gait.wave()
    slow = S.evaluate(S.GaitParams(duty_factor=0.75), seconds=WALK_S, noise=0.0)
    s = _walk(hx.Walker(hx.Gait.metachronal(0.75, 0.5)), 0.10, WALK_S)
    assert slow["cost_of_transport"] == s["cost_of_transport"]


def test_evaluation_is_pure_and_seeded():
    p = S.GaitParams(speed_m_s=0.12)
    a = S.evaluate(p, seconds=WALK_S, seed=3)
    assert S.evaluate(p, seconds=WALK_S, seed=3) == a
    assert S.evaluate(p.to_dict(), seconds=WALK_S, seed=3) == a
    # The seed draws the command noise: another seed, another walk.
    assert S.evaluate(p, seconds=WALK_S, seed=4) != a
    assert set(a) >= {"speed_m_s", "cost_of_transport", "stability_margin_m", "falls", "heading_drift_deg"}


def test_obstacles_are_seeded_slats_that_a_low_swing_trips_on():
    w = hx.Walker("tripod")
    a = S.place_obstacles(w, 0.02, 3, 1.0)
    assert S.place_obstacles(hx.Walker("tripod"), 0.02, 3, 1.0) == a
    assert S.place_obstacles(hx.Walker("tripod"), 0.02, 4, 1.0) != a
    feet_x = w.foot_positions_m[:, 0] - w.position_m[0]
    xs = [x for x, _ in a]
    # Under every leg: from just ahead of the hind feet to 1 m beyond the
    # front ones, never on a standing foot.
    assert feet_x.min() < xs[0] < feet_x.min() + 0.15 and feet_x.max() + 0.9 < xs[-1] < feet_x.max() + 1.0
    assert all(abs(x - f) >= 0.04 for x in xs for f in feet_x)
    assert all(0.05 <= b - c <= 0.27 for c, b in zip(xs, xs[1:]))  # slats left out by a foot widen a gap
    assert all(0.01 <= h <= 0.02 for _, h in a)
    # Over 15 mm slats a 12 mm swing trips and walks at about half the speed
    # of the default 38 mm one (0.049 against 0.089 m/s), which loses a tenth
    # of its flat-ground speed (0.097); on flat ground both walk.
    low, high = S.GaitParams(lift_height_m=0.012), S.GaitParams(lift_height_m=0.038)
    rough = {lift: S.evaluate(q, seconds=4.0, seed=0, obstacles_m=0.015) for lift, q in ((12, low), (38, high))}
    smooth = {lift: S.evaluate(q, seconds=4.0, seed=0) for lift, q in ((12, low), (38, high))}
    assert rough[12]["speed_m_s"] < 0.65 * rough[38]["speed_m_s"]
    assert rough[38]["speed_m_s"] > 0.85 * smooth[38]["speed_m_s"]
    assert smooth[12]["speed_m_s"] > 0.9 * smooth[38]["speed_m_s"]
    for bad, needle in [(dict(height_m=0.05), "obstacles_m"), (dict(length_m=float("inf")), "length_m"),
                        (dict(length_m=float("nan")), "length_m"), (dict(seed=-1), "seed")]:
        kw = {"height_m": 0.02, "seed": 3, "length_m": 1.0, **bad}
        with pytest.raises(hx.HexapodError, match=needle):
            S.place_obstacles(hx.Walker("tripod"), **kw)
    with pytest.raises(hx.HexapodError, match="obstacles_m"):
        S.evaluate(S.GaitParams(), seconds=WALK_S, obstacles_m=0.05)


def test_command_noise_has_its_size():
    p = S.GaitParams(speed_m_s=0.1)
    c = S.commands(p, 200.0, 0, 0.01, noise=0.1, tau_s=0.5)
    assert c.shape == (20000, 3)
    assert np.all(c[:, 1] == 0.0)
    assert abs(np.mean(c[:, 0]) - 0.1) < 0.003
    assert 0.008 < np.std(c[:, 0]) < 0.012  # 10 % of 0.1 m/s
    assert 0.08 < np.std(c[:, 2]) < 0.12  # 0.1 rad/s
    # Correlated over tau: the lag-tau autocorrelation of an OU process is 1/e.
    x = c[:, 2] - c[:, 2].mean()
    r = np.dot(x[:-50], x[50:]) / np.dot(x, x)
    assert abs(r - math.exp(-1.0)) < 0.1
    assert np.all(S.commands(p, 1.0, 0, 0.01, noise=0.0) == [0.1, 0.0, 0.0])


def test_objective_ranks_constraints_before_cost():
    ok = {"cost_of_transport": 1.2, "speed_m_s": 0.095, "falls": 0}
    assert S.objective(ok, 0.10) == 1.2
    slow = dict(ok, speed_m_s=0.08)  # under 85 % of 0.1 m/s
    assert S.objective(slow, 0.10) == pytest.approx(10.0 + 100.0 * 0.005)
    fell = dict(ok, falls=1)
    assert S.objective(fell, 0.10) == 20.0
    assert S.objective(None, 0.10) == S.INFEASIBLE
    assert S.objective(dict(ok, cost_of_transport=9.9), 0.10) < S.objective(slow, 0.10)
    assert S.objective(dict(ok, stability_margin_m=0.004), 0.10, min_margin_m=0.005) == pytest.approx(11.0)
    assert S.objective(dict(ok, stability_margin_m=0.006), 0.10, min_margin_m=0.005) == 1.2
    assert S.objective(dict(ok, stability_margin_m=-0.5), 0.10) == 1.2  # no constraint by default


def test_a_margin_constraint_keeps_the_search_statically_stable():
    h = S.search(generations=2, population=4, seconds=WALK_S, seed=0, min_margin_m=0.0)
    best = h["best"]
    assert h["config"]["min_margin_m"] == 0.0
    assert best["metrics"]["stability_margin_m"] >= 0.0
    assert best["objective"] < h["default"]["objective"]
    unstable = [c for g in h["generations"] for c in g["candidates"]
                if c["metrics"] is not None and c["metrics"]["stability_margin_m"] < 0.0]
    assert unstable  # some candidates tip over the margin (3 of 8 here) ...
    assert all(c["objective"] >= 10.0 for c in unstable)  # ... and rank after every stable one
    with pytest.raises(hx.HexapodError, match="min_margin_m"):
        S.search(generations=1, population=2, seconds=WALK_S, min_margin_m=float("nan"))


@pytest.mark.parametrize(
    "change, needle",
    [
        ({"frequency_hz": float("nan")}, "frequency_hz must be finite"),
        ({"lift_height_m": 0.2}, "lift_height_m = 0.2 is outside"),
        ({"speed_m_s": -0.1}, "speed_m_s"),
        ({"duty_factor": 0.95}, "duty_factor"),
        ({"gait": "gallop"}, "unknown gait 'gallop'"),
        # In range, but the legs cannot reach it (gait-core's workspace check).
        ({"stance_width_m": 0.18, "stance_height_m": 0.11}, "out of reach"),
    ],
)
def test_bad_parameters_are_stopped_on_the_driver(change, needle):
    p = dataclasses.replace(S.GaitParams(), **change)
    calls = []

    class Recording(S.SerialRunner):
        def map(self, fn, c):
            calls.append(c)
            return super().map(fn, c)

    with pytest.raises(hx.HexapodError, match=needle):
        S.search(generations=1, population=2, seconds=WALK_S, start=p, runner=Recording())
    assert calls == []  # not one walk started
    with pytest.raises(hx.HexapodError, match=needle):
        S.evaluate(p, seconds=WALK_S)


def test_a_parameter_of_the_wrong_type_is_a_type_error():
    with pytest.raises(TypeError, match="stance_width_m must be a float"):
        S.GaitParams(stance_width_m="wide").validate()  # type: ignore[arg-type]
    with pytest.raises(hx.HexapodError, match="unknown gait"):
        S.GaitParams(gait=["tripod"]).validate()  # type: ignore[arg-type]


def test_the_frequency_walked_is_the_floor_or_the_strides():
    # frequency_hz is gait-core's floor: above the stride-driven frequency
    # (v duty / max stride = 0.1 * 0.5 / 0.06 = 0.833 Hz) it is walked,
    # below it the stride sets the frequency.
    fast = S.evaluate(S.GaitParams(frequency_hz=1.3), seconds=WALK_S, noise=0.0)
    assert fast["frequency_hz"] == pytest.approx(1.3, abs=1e-6)
    slow = S.evaluate(S.GaitParams(frequency_hz=0.5), seconds=WALK_S, noise=0.0)
    assert slow["frequency_hz"] == pytest.approx(0.1 * 0.5 / 0.06, abs=0.01)


def test_bad_search_arguments():
    with pytest.raises(hx.HexapodError, match="unknown gait parameter"):
        S.GaitParams.from_dict({"lift": 0.02})
    for kw, needle in [
        ({"generations": 0}, "generations"),
        ({"population": 1}, "population"),
        ({"seconds": float("nan")}, "seconds"),
        ({"seed": -1}, "seed"),
        ({"seed": 2**32}, "seed"),
        ({"preset": "quick"}, "preset"),
        ({"noise": 2.0}, "noise"),
        ({"sigma": 0.0}, "sigma"),
    ]:
        with pytest.raises(hx.HexapodError, match=needle):
            S.search(**{"generations": 1, "population": 2, "seconds": WALK_S, **kw})
    with pytest.raises(hx.HexapodError, match="unknown engine option"):
        hx.Walker("tripod", engine={"lift": 0.02})
    with pytest.raises(hx.HexapodError, match="lift height"):
        hx.Walker("tripod", engine={"lift_height_m": 11.0})
    with pytest.raises(hx.HexapodError, match="finite"):
        hx.GaitEngine("tripod", engine={"stand_height_m": float("nan")})
    with pytest.raises(TypeError, match="must be a float"):
        hx.VecWalker(2, "tripod", engine={"stand_height_m": "high"})
    with pytest.raises(hx.HexapodError, match="stand_height_m given twice"):
        hx.GaitEngine("tripod", stand_height_m=0.09, engine={"stand_height_m": 0.1})
    with pytest.raises(hx.HexapodError, match="control_dt_s"):
        S.commands(S.GaitParams(), 1.0, 0, 0.0)
    with pytest.raises(hx.HexapodError, match="speed_m_s"):
        S.commands(S.GaitParams(speed_m_s=float("nan")), 1.0, 0, 0.01)


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray with 2 CPUs, shut down even when a test fails."""
    runner = RayRunner(2)
    try:
        yield runner
    finally:
        runner.shutdown()
    assert not ray.is_initialized()


def test_search_draws_again_what_the_legs_cannot_reach():
    # Near the edge of reach about half of CMA-ES's draws are rejected by
    # gait-core; they are drawn again, so every candidate is walked.
    edge = S.GaitParams(stance_width_m=0.169, stance_height_m=0.085)
    h = S.search(generations=1, population=8, seconds=0.5, start=edge, seed=1)
    rows = h["generations"][0]["candidates"]
    assert all(r["metrics"] is not None for r in rows)
    es = S.new_cma(__import__("cma"), edge, 0.2, 8, 1)
    first = [S._from_unit(x, edge) for x in es.ask()]
    rejected = sum(not S._feasible(c) for c in first)
    assert rejected >= 4, rejected  # the test's start is at the edge (6 of 8 here)
    # The same draws, each rejected one drawn again: all 8 feasible.
    xs, cands, ok = S.ask_feasible(S.new_cma(__import__("cma"), edge, 0.2, 8, 1), 8, edge)
    assert len(xs) == len(cands) == 8 and all(ok)
    for c in cands:
        c.validate()
    assert sum(c != f for c, f in zip(cands, first)) == rejected
    # A mapping is a start too.
    assert S.search(generations=1, population=2, seconds=0.5, start=edge.to_dict(), seed=1)["default"] == h["default"]


def test_validate_checks_the_walkers_engine_with_its_load_sharing_depth():
    # A wide stance at the edge of reach that gait-core's own default engine
    # accepts: the walker shares load up to 3 mm below the ground plane, which
    # this stance's feet cannot reach, so validate() refuses it as evaluate()
    # would (before, the search walked it and the Walker raised mid-search).
    wide = S.GaitParams(stance_width_m=0.17, stance_height_m=0.085, lift_height_m=0.03)
    hx.GaitEngine(wide.gait_object(), engine=wide.engine_options())
    with pytest.raises(hx.KinematicsError, match="out of reach"):
        wide.validate()
    assert not S._feasible(wide)
    with pytest.raises(hx.KinematicsError, match="out of reach"):
        hx.Walker(wide.gait_object(), engine=wide.engine_options())
    # Without the depth the walker takes it.
    hx.Walker(wide.gait_object(), engine={**wide.engine_options(), "load_sharing_m_s_n": 0.0}).close()


def test_search_leaves_numpy_global_random_state_alone():
    np.random.seed(7)
    a = np.random.rand()
    np.random.seed(7)
    S.search(generations=1, population=2, seconds=0.5, seed=3)
    assert np.random.rand() == a


def test_ray_search_equals_serial_and_beats_the_default(local_ray):
    kw = dict(generations=2, population=4, seconds=WALK_S, seed=0)
    serial = S.search(**kw)
    on_ray = S.search(runner=local_ray, **kw)
    assert local_ray.workers == 2
    assert json.dumps(on_ray, sort_keys=True) == json.dumps(serial, sort_keys=True)
    assert len(serial["generations"]) == 2
    assert all(len(g["candidates"]) == 4 for g in serial["generations"])
    best, default = serial["best"], serial["default"]
    assert best["metrics"]["falls"] == 0
    assert best["metrics"]["speed_m_s"] >= 0.85 * 0.10
    assert best["metrics"]["cost_of_transport"] < default["metrics"]["cost_of_transport"]
    # The best is a candidate of its generation, with the metrics a fresh walk gives.
    g = serial["generations"][best["generation"]]
    assert {k: best[k] for k in ("params", "metrics", "objective")} in g["candidates"]
    again = S.evaluate(S.GaitParams.from_dict(best["params"]), seconds=WALK_S, seed=0)
    assert again == best["metrics"]


def test_runners_keep_call_order_and_report_each_call(local_ray):
    # Results in call order even when later calls finish first; done() once a
    # call (what drives the progress bar).
    import time

    def slow_first(i):
        time.sleep(0.3 if i == 0 else 0.0)
        return i * i

    calls = [{"i": i} for i in range(5)]
    for runner in (local_ray, S.SerialRunner()):
        ticks = []
        assert runner.map(slow_first, calls, lambda: ticks.append(1)) == [0, 1, 4, 9, 16]
        assert len(ticks) == 5


def test_a_dead_worker_is_retried(local_ray, tmp_path):
    marker = str(tmp_path / "died-once")

    def dies_once(x):
        if not os.path.exists(marker):
            open(marker, "w").close()
            os._exit(1)  # the worker process dies mid-task
        return 2 * x

    assert local_ray.map(dies_once, [{"x": 1}, {"x": 2}]) == [2, 4]
    assert os.path.exists(marker)

    def always_dies(x):
        os._exit(1)

    no_retry = RayRunner(max_retries=0)  # joins the running Ray
    os.remove(marker)
    with pytest.raises(ray.exceptions.RayError):
        no_retry.map(dies_once, [{"x": 1}])  # would succeed on a retry
    with pytest.raises(ray.exceptions.RayError):
        no_retry.map(always_dies, [{"x": 1}])
    no_retry.shutdown()
    assert ray.is_initialized()  # a joined runner does not shut Ray down
    with pytest.raises(hx.HexapodError, match="workers=3 cannot size"):
        RayRunner(3)


def test_rollouts_in_ray_actors_equal_serial(local_ray):
    env = hx.envs.HexapodWalkEnv()
    a_n, o_n = env.action_space.shape[0], env.observation_space.shape[0]
    rng = np.random.default_rng(0)
    policy = linear_policy(0.01 * rng.standard_normal((a_n, o_n)), np.array([0.1, 0.0, 0.05]),
                           env.action_space.low, env.action_space.high)
    seeds = [0, 1, 2]
    par = rollouts(policy, seeds, workers=2, max_steps=60)
    ser = serial_rollouts(policy, seeds, max_steps=60)
    assert [e["seed"] for e in par] == seeds
    for p, s in zip(par, ser):
        assert np.array_equal(p["observations"], s["observations"])
        assert np.array_equal(p["rewards"], s["rewards"])
        assert p["observations"].shape == (61, o_n)
    # Seeds matter: the episodes differ.
    assert not np.array_equal(ser[0]["observations"], ser[1]["observations"])
    with pytest.raises(hx.HexapodError, match="seeds"):
        rollouts(policy, [], workers=2)
    with pytest.raises(hx.HexapodError, match="weights"):
        linear_policy(np.zeros(3))
    with pytest.raises(hx.HexapodError, match="one callable per seed"):
        rollouts([policy], seeds, workers=2)


def test_a_rollout_pool_plays_one_policy_per_seed_and_keeps_its_actors(local_ray):
    env = hx.envs.HexapodWalkEnv()
    low, high = env.action_space.low, env.action_space.high
    a_n, o_n = env.action_space.shape[0], env.observation_space.shape[0]
    still = linear_policy(np.zeros((a_n, o_n)), None, low, high)
    walk = linear_policy(np.zeros((a_n, o_n)), np.array([0.1, 0.0, 0.0]), low, high)
    seeds = [5, 5, 6]
    with RolloutPool(2, max_steps=40) as pool:
        first = pool.run([still, walk, walk], seeds)
        again = pool.run([still, walk, walk], seeds)  # the same actors, envs reset by seed
        actors = list(pool._pool)
    assert pool._pool == [] and len(actors) == 2
    ser = serial_rollouts([still, walk, walk], seeds, max_steps=40)
    for p, q, s in zip(first, again, ser):
        assert np.array_equal(p["observations"], s["observations"]) and np.array_equal(q["rewards"], s["rewards"])
    # Seed 5 standing and walking: the same start, different walks.
    assert np.array_equal(first[0]["observations"][0], first[1]["observations"][0])
    assert first[1]["observations"][-1][0] > first[0]["observations"][-1][0] + 0.02
    with pytest.raises(hx.HexapodError, match="closed"):
        pool.run(still, [1])
    with pytest.raises(ray.exceptions.RayActorError):  # closing ended the actors
        ray.get(actors[0].episodes.remote([(still, 1)], 5))
    with pytest.raises(hx.HexapodError, match="more than the 2 CPUs"):
        RolloutPool(3)
    with pytest.raises(hx.HexapodError, match="unknown env_id"):
        RolloutPool(1, env_id="pyhexapod/NoSuchEnv-v0")
    with pytest.raises(hx.HexapodError, match="sequence"):
        serial_rollouts(None, [1])  # type: ignore[arg-type]
    with pytest.raises(hx.HexapodError, match="policy 1 is not callable"):
        serial_rollouts([still, 3], [1, 2])  # type: ignore[list-item]


def _ars_module():
    import importlib.util

    spec = importlib.util.spec_from_file_location("ray_ars", ROOT / "examples/python/ray_ars.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_ars_climbs_a_known_objective():
    # ARS on a stub pool whose return is -|W - W*|^2 for the policy's weights
    # on (already normalised) observations: the search must close most of
    # the distance. A flipped update or a step not divided by the returns'
    # spread would not (keeping the worst directions instead of the best
    # still climbs a quadratic: this test does not see the selection).
    ars = _ars_module()
    obs_n, act_n = 6, 2
    target = np.random.default_rng(1).standard_normal((act_n, obs_n))

    class Stub:
        def run(self, policies, seeds):
            if callable(policies):
                policies = [policies] * len(seeds)
            out = []
            for p, s in zip(policies, seeds):
                obs = np.random.default_rng(s).standard_normal((20, obs_n))
                out.append({"return": -float(np.sum((p.w - target) ** 2)), "observations": obs})
            return out

    inf = np.full(act_n, np.inf)
    h = ars.ars(Stub(), iterations=60, directions=8, top=4, step=0.05, noise=0.05, evals=2, seed=0,
                obs_n=obs_n, act_n=act_n, low=-inf, high=inf)
    start = np.mean(h["history"][0]["eval_returns"])
    end = np.mean(h["history"][-1]["eval_returns"])
    assert start == pytest.approx(-np.sum(target**2))
    assert end > 0.1 * start  # within a tenth of the distance squared (returns are negative)
    n = ars.Normaliser(3)
    xs = np.random.default_rng(2).standard_normal((50, 3)) * [1.0, 0.1, 0.001]
    n.add(xs)
    assert np.allclose(n.mean, xs.mean(axis=0))
    assert np.allclose(n.std(), np.maximum(xs.std(axis=0, ddof=1), ars.MIN_STD))


def test_ars_example_learns_the_same_with_1_and_2_workers(tmp_path):
    out = {}
    for n in (1, 2):
        path = tmp_path / f"ars{n}.json"
        cmd = [sys.executable, str(ROOT / "examples/python/ray_ars.py"), "--workers", str(n), "--iterations", "2",
               "--directions", "2", "--steps", "30", "--eval", "2", "--seed", "3", "--json", str(path)]
        env = dict(os.environ)
        env.pop("RAY_ADDRESS", None)
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
        assert proc.returncode == 0, proc.stderr
        out[n] = path.read_text()
    assert out[1] == out[2]
    h = json.loads(out[1])
    assert [r["iteration"] for r in h["history"]] == [0, 1, 2]
    assert np.any(np.array(h["weights"]) != 0.0)  # the policy moved
    bad = subprocess.run([sys.executable, str(ROOT / "examples/python/ray_ars.py"), "--top", "9", "--directions", "2"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "--top (9) must be at most --directions (2)" in bad.stderr


def test_example_gives_the_same_json_with_1_and_2_workers(tmp_path):
    out = {}
    for n in (1, 2):
        path = tmp_path / f"w{n}.json"
        cmd = [sys.executable, str(ROOT / "examples/python/ray_search.py"), "--workers", str(n),
               "--generations", "2", "--population", "3", "--seconds", "1", "--seed", "5",
               "--json", str(path)]
        env = dict(os.environ)
        env.pop("RAY_ADDRESS", None)
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
        assert proc.returncode == 0, proc.stderr
        out[n] = path.read_text()
        assert path.with_suffix(".svg").exists()
    assert out[1] == out[2]
    h = json.loads(out[1])
    assert set(h) == {"config", "default", "generations", "best"}
    assert h["config"]["seed"] == 5 and "workers" not in h["config"]
    # Bad input: a clear message, exit 2, before Ray starts.
    bad = subprocess.run([sys.executable, str(ROOT / "examples/python/ray_search.py"), "--gait", "gallop",
                          "--json", str(tmp_path / "x.json")], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "unknown gait 'gallop'" in bad.stderr
    assert "Ray" not in bad.stdout


def test_the_package_imports_without_ray_cma_or_tqdm():
    # ARCHITECTURE.md: only search and distributed use them, when used.
    code = (
        "import sys\n"
        "for m in ('ray', 'cma', 'tqdm'): sys.modules[m] = None\n"
        "import pyhexapod, pyhexapod.search as S, pyhexapod.distributed as D\n"
        "m = S.evaluate(S.GaitParams(), seconds=0.5)\n"
        "assert m['falls'] == 0\n"
        "try:\n"
        "    D.RayRunner(1)\n"
        "except pyhexapod.HexapodError as e:\n"
        "    assert 'pip install pyhexapod[ray]' in str(e)\n"
        "else:\n"
        "    raise SystemExit('RayRunner without Ray')\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
