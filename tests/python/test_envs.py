"""The Gymnasium environments: registered, check_env-clean, vectorised."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pyhexapod  # noqa: F401  (registers the environments)
from pyhexapod.envs import HexapodMazeEnv, HexapodWalkEnv, HexapodWalkVecEnv, _Task


def test_registered():
    assert "pyhexapod/HexapodWalk-v0" in gym.registry
    assert "pyhexapod/HexapodMaze-v0" in gym.registry


@pytest.mark.parametrize("command", ["velocity", "heading"])
def test_walk_env_passes_check_env(command):
    env = gym.make("pyhexapod/HexapodWalk-v0", command=command)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_maze_env_passes_check_env():
    env = gym.make("pyhexapod/HexapodMaze-v0")
    assert env.action_space == gym.spaces.Discrete(4)
    check_env(env.unwrapped, skip_render_check=True)


def test_maze_env_walks_the_paper_route():
    env = HexapodMazeEnv()
    obs, _ = env.reset(seed=0)
    assert obs == 0
    route = pyhexapod.Maze.paper().shortest_routes(1)[0]
    total = 0.0
    for a in route.actions():
        obs, r, terminated, truncated, info = env.step(int(a))
        total += r
    assert terminated and not truncated and total == 1.0
    assert info["cell"] == (6, 6)


def test_walk_env_walks_forward_and_truncates():
    env = gym.make("pyhexapod/HexapodWalk-v0", max_episode_steps=120)  # 2 s
    obs, _ = env.reset(seed=1, options={"target": [0.1, 0.0, 0.0]})
    assert obs.shape == (51,)
    x0 = obs[0]
    rewards = []
    for _ in range(120):
        obs, r, terminated, truncated, _ = env.step(np.array([0.1, 0.0, 0.0]))
        rewards.append(r)
        assert not terminated
    assert truncated
    assert obs[0] - x0 > 0.1  # walked forward
    # Tracking the target earns close to the alive bonus of 1; standing still
    # against the same target loses half of it (a 0.1 m/s error costs 0.5).
    assert np.mean(rewards[40:]) > 0.8
    obs, _ = env.reset(seed=1, options={"target": [0.1, 0.0, 0.0]})
    still = [env.step(np.array([0.0, 0.0, 0.0]))[1] for _ in range(120)]
    assert np.mean(still[40:]) < 0.6


def _episode_time_s(env, action):
    env.reset(seed=0)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(action)
        steps += 1
        assert not terminated
        if truncated:
            return steps, info["time_s"]


def test_walk_env_defaults_to_the_fast_preset_and_16_7_s_episodes():
    env = gym.make("pyhexapod/HexapodWalk-v0")
    assert env.spec.max_episode_steps == 1000
    walk = env.unwrapped
    assert walk.preset == "fast" and walk.ticks_per_step == 1
    assert walk.walker.control_dt_s == pytest.approx(1.0 / 60.0)  # control at 60 Hz
    assert walk.step_dt_s == pytest.approx(1.0 / 60.0)
    steps, time_s = _episode_time_s(env, np.zeros(3))
    assert steps == 1000 and time_s == pytest.approx(500 * 4 / 120.0, abs=1e-3)


def test_walk_env_accurate_preset_reproduces_the_old_timing():
    # The environment before the presets: four 120 Hz ticks per step, 500 steps.
    env = gym.make("pyhexapod/HexapodWalk-v0", preset="accurate", ticks_per_step=4, max_episode_steps=500)
    walk = env.unwrapped
    assert walk.walker.control_dt_s == pytest.approx(1.0 / 120.0)
    assert walk.step_dt_s == pytest.approx(4.0 / 120.0)
    steps, time_s = _episode_time_s(env, np.zeros(3))
    assert steps == 500 and time_s == pytest.approx(500 * 4 / 120.0, abs=1e-3)
    # Without ticks_per_step an accurate step is also 1/60 s: two ticks.
    walk = HexapodWalkEnv(preset="accurate")
    assert walk.ticks_per_step == 2 and walk.step_dt_s == pytest.approx(1.0 / 60.0)


def test_walk_env_unknown_preset_is_an_error():
    with pytest.raises(pyhexapod.SimError, match=r'unknown preset "mujoco" \(accurate, balanced, fast\)'):
        gym.make("pyhexapod/HexapodWalk-v0", preset="mujoco")
    with pytest.raises(pyhexapod.SimError, match="unknown preset"):
        HexapodWalkVecEnv(num_envs=2, preset="mujoco")
    with pytest.raises(ValueError, match="ticks_per_step"):
        HexapodWalkEnv(ticks_per_step=0)


def test_walk_env_rejects_bad_actions():
    env = HexapodWalkEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError):
        env.step(np.zeros(2))


@pytest.mark.parametrize(
    "command, action, kwargs",
    [
        ("velocity", [0.08, 0.0, 0.0], {}),
        ("heading", [0.08, 0.6], {}),
        ("velocity", [0.08, 0.0, 0.1], {"preset": "accurate", "ticks_per_step": 3}),
    ],
)
def test_vector_env_matches_single_envs(command, action, kwargs):
    venv = gym.make_vec(
        "pyhexapod/HexapodWalk-v0", num_envs=3, vectorization_mode="vector_entry_point", command=command, **kwargs
    )
    assert venv.unwrapped.max_episode_steps == 1000
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, 51)
    actions = np.tile(action, (3, 1))
    for _ in range(10):
        obs, rew, term, trunc, _ = venv.step(actions)
    assert rew.shape == (3,) and not term.any()
    # Identical commands on identical deterministic robots give identical bodies.
    assert np.array_equal(obs[0, :48], obs[1, :48]) and np.array_equal(obs[1, :48], obs[2, :48])
    single = HexapodWalkEnv(command=command, **kwargs)
    assert single.step_dt_s == venv.unwrapped.step_dt_s
    single.reset(seed=0)
    for _ in range(10):
        s_obs, *_ = single.step(np.array(action))
    assert np.array_equal(s_obs[:48], obs[0, :48])
    if command == "heading":
        assert obs[0, 5] > 0.01  # turning towards the heading


@pytest.mark.parametrize("n", [1, 2, 8, 9, 64])  # rows one by one up to 8, numpy beyond
def test_vector_rewards_are_the_single_env_reward(n):
    rng = np.random.default_rng(n)
    obs = rng.normal(size=(n, 51))
    targets = rng.normal(size=(n, 3))
    fallen = rng.random(n) < 0.3
    batch = _Task.rewards(obs, targets, fallen)
    assert batch.shape == (n,) and batch.dtype == np.float64
    one = [_Task.reward(obs[i], targets[i], bool(fallen[i])) for i in range(n)]
    np.testing.assert_allclose(batch, one, rtol=1e-12, atol=1e-12)
    # The fall penalty and the velocity error count.
    assert _Task.rewards(obs[:1], obs[:1, [6, 7, 11]] * 0, np.array([True]))[0] < _Task.rewards(obs[:1], obs[:1, [6, 7, 11]] * 0, np.array([False]))[0] - 9.9


def test_vector_env_autoresets():
    venv = HexapodWalkVecEnv(num_envs=2, max_episode_steps=3, num_threads=2)
    assert venv.num_threads == 2
    venv.reset(seed=0)
    a = np.zeros((2, 3))
    for _ in range(2):
        _, _, _, trunc, info = venv.step(a)
        assert not trunc.any()
    obs, _, _, trunc, info = venv.step(a)
    assert trunc.all() and info["_final_obs"].all()
    assert info["final_obs"].shape == (2, 51)
