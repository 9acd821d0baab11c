"""Gymnasium environments over the Rust simulation.

- ``pyhexapod/HexapodWalk-v0`` (:class:`HexapodWalkEnv`): the hexapod in rapier3d
  under gait-core. The action is a body command, either a velocity
  ``(vx_m_s, vy_m_s, yaw_rate_rad_s)`` (``command="velocity"``) or a speed and a
  world heading ``(speed_m_s, heading_rad)`` (``command="heading"``). The task:
  walk at a target velocity drawn at reset (part of the observation). Episodes
  end when the body falls (terminated) or after ``max_episode_steps``
  (truncated, by the registered TimeLimit: 1000 steps, 16.7 s of simulated
  time). By default the physics is the ``"fast"`` preset (dt 1/60 s, control
  at 60 Hz) and one env step is one control tick, 1/60 s; the ``"accurate"``
  preset (dt 1/240 s, control at 120 Hz) is ``gym.make(...,
  preset="accurate")`` (two ticks per 1/60 s step), and the environment of
  before the presets (four 120 Hz ticks per step, 500 steps per episode) is
  ``gym.make(..., preset="accurate", ticks_per_step=4,
  max_episode_steps=500)``. An action outside the action
  space (a yaw rate beyond ``MAX_YAW_RATE_RAD_S``, a negative speed, ...) is a
  :class:`pyhexapod.HexapodError` naming the value and its bound, not a clamp.
- ``pyhexapod/HexapodMaze-v0`` (:class:`HexapodMazeEnv`): the paper's Q-learning
  maze, ``Discrete(4)`` actions (0 up, 1 down, 2 right, 3 left) and the cell
  index as observation, with the maze's own transitions and rewards.
- :class:`HexapodWalkVecEnv`: ``num_envs`` walkers stepped together in Rust
  threads (``gymnasium.make_vec("pyhexapod/HexapodWalk-v0", num_envs=8,
  vectorization_mode="vector_entry_point")``).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._pyhexapod import OBS_LEN, HexapodError, Maze, VecWalker, Walker

#: Largest forward / lateral command of the action space (m/s) and yaw rate (rad/s).
MAX_SPEED_M_S = 0.15
MAX_YAW_RATE_RAD_S = 0.5
#: Heading controller gain (1/s) of ``command="heading"``.
HEADING_GAIN = 2.0
#: Simulated time of one env step when ``ticks_per_step`` is None (s): one control tick
#: of the fast or balanced preset, two of the accurate one.
STEP_S = 1.0 / 60.0
#: Up to this many envs the vector env computes its rewards row by row in Python floats:
#: the two dozen numpy calls of the batched reward cost more (about 10 µs) for a few rows.
_SCALAR_REWARDS_MAX_ENVS = 8
#: The registered episode length (steps): 1000 steps of 1/60 s, 16.7 s of simulated time
#: (as the 500 steps of four 120 Hz ticks before the presets).
MAX_EPISODE_STEPS = 1000


def _velocity_space() -> spaces.Box:
    high = np.array([MAX_SPEED_M_S, MAX_SPEED_M_S, MAX_YAW_RATE_RAD_S], dtype=np.float64)
    return spaces.Box(-high, high, dtype=np.float64)


def _heading_space() -> spaces.Box:
    return spaces.Box(
        np.array([0.0, -np.pi], dtype=np.float64),
        np.array([MAX_SPEED_M_S, np.pi], dtype=np.float64),
        dtype=np.float64,
    )


def _observation_space() -> spaces.Box:
    return spaces.Box(-np.inf, np.inf, shape=(OBS_LEN + 3,), dtype=np.float64)


def _ticks_per_step(ticks_per_step: int | None, control_dt_s: float) -> int:
    """Control ticks per env step: as given, or (None) those of one ``STEP_S`` step."""
    if ticks_per_step is None:
        return max(1, round(STEP_S / control_dt_s))
    return ticks_per_step


class _Task:
    """The walking task shared by the single and the vector env."""

    def __init__(self, command: str, ticks_per_step: int | None) -> None:
        if command not in ("velocity", "heading"):
            raise ValueError(f'command must be "velocity" or "heading", got {command!r}')
        if ticks_per_step is not None and ticks_per_step < 1:
            raise ValueError(f"ticks_per_step must be >= 1 (or None), got {ticks_per_step}")
        self.command = command
        self.names = ("vx_m_s", "vy_m_s", "yaw_rate_rad_s") if command == "velocity" else ("speed_m_s", "heading_rad")
        self.action_space = _velocity_space() if command == "velocity" else _heading_space()
        self._low = self.action_space.low
        self._high = self.action_space.high

    def _check(self, a: np.ndarray) -> None:
        """Raises HexapodError unless every row of ``a`` (..., k) is finite and in the action space."""
        inside = (a >= self._low) & (a <= self._high)  # False for NaN too
        if inside.all():
            return
        if not np.all(np.isfinite(a)):
            raise HexapodError(f"action must be finite, got {a}")
        idx = tuple(int(i) for i in np.argwhere(~inside)[0])
        j = idx[-1]
        env = f"environment {idx[0]}: " if a.ndim == 2 else ""
        raise HexapodError(
            f"{env}action {self.names[j]} = {a[idx]} is outside the action space [{self._low[j]}, {self._high[j]}]"
        )

    def body_command(self, action: Any, walker: Walker) -> np.ndarray:
        """The (vx, vy, yaw rate) body command for an action (checked against the action space)."""
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise HexapodError(f"action must be {self.action_space.shape} floats, got {action!r}") from e
        if a.shape != self.action_space.shape:
            raise HexapodError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        self._check(a)
        if self.command == "velocity":
            return a
        return self._steer(a[None, :], np.array([walker.roll_pitch_yaw_rad[2]]))[0]

    def body_commands(self, actions: Any, yaws_rad: np.ndarray) -> np.ndarray:
        """The (n, 3) body commands for (n, k) actions, all checked before any is used."""
        a = np.asarray(actions, dtype=np.float64)
        expected = (len(yaws_rad), *self.action_space.shape)
        if a.shape != expected:
            raise ValueError(f"actions must have shape {expected}, got {a.shape}")
        self._check(a)
        if self.command == "velocity":
            return a
        return self._steer(a, yaws_rad)

    @staticmethod
    def _steer(a: np.ndarray, yaws_rad: np.ndarray) -> np.ndarray:
        """(speed, heading) rows to (vx, 0, yaw rate) rows: a proportional turn to the heading."""
        err = (a[:, 1] - yaws_rad + np.pi) % (2.0 * np.pi) - np.pi
        yaw_rate = np.clip(HEADING_GAIN * err, -MAX_YAW_RATE_RAD_S, MAX_YAW_RATE_RAD_S)
        return np.stack([a[:, 0], np.zeros(len(a)), yaw_rate], axis=1)

    @staticmethod
    def sample_target(rng: np.random.Generator) -> np.ndarray:
        """A target (vx, vy, yaw rate): mostly forward, a little turning."""
        return np.array([rng.uniform(0.04, 0.12), 0.0, rng.uniform(-0.3, 0.3)])

    @staticmethod
    def reward(obs: np.ndarray, target: np.ndarray, fallen: bool) -> float:
        """Tracking reward: velocity in the body frame against the target, an alive bonus, a fall penalty."""
        yaw, vx_w, vy_w, _, _, _, yaw_rate = obs[5:12].tolist()
        tx, ty, tyaw = target.tolist()
        c, s = math.cos(yaw), math.sin(yaw)
        vx = c * vx_w + s * vy_w
        vy = -s * vx_w + c * vy_w
        err = ((vx - tx) / 0.1) ** 2 + ((vy - ty) / 0.1) ** 2 + ((yaw_rate - tyaw) / 0.5) ** 2
        return float(1.0 - 0.5 * err - (10.0 if fallen else 0.0))

    @staticmethod
    def rewards(obs: np.ndarray, targets: np.ndarray, fallen: np.ndarray) -> np.ndarray:
        """:meth:`reward` of every row of (n, 51) observations, (n, 3) targets and (n,) falls."""
        if len(obs) <= _SCALAR_REWARDS_MAX_ENVS:
            return np.array([_Task.reward(o, t, f) for o, t, f in zip(obs, targets, fallen.tolist())])
        yaw, vx_w, vy_w, yaw_rate = obs[:, 5], obs[:, 6], obs[:, 7], obs[:, 11]
        c, s = np.cos(yaw), np.sin(yaw)
        vx = c * vx_w + s * vy_w
        vy = -s * vx_w + c * vy_w
        err = ((vx - targets[:, 0]) / 0.1) ** 2 + ((vy - targets[:, 1]) / 0.1) ** 2 + ((yaw_rate - targets[:, 2]) / 0.5) ** 2
        return 1.0 - 0.5 * err - np.where(fallen, 10.0, 0.0)


class HexapodWalkEnv(gym.Env):
    """The simulated hexapod following a target body velocity (see the module docs).

    Observation (float64, 51): the walker's 48 values (position (3), roll/pitch/yaw
    (3), linear velocity (3), angular velocity (3), joint angles (18), foot contacts
    (6), phase cos/sin (12); see :meth:`pyhexapod.Walker.observation`) and the
    target (vx, vy, yaw rate).

    ``preset``: the walker's physics, ``"fast"`` (dt 1/60 s, control at 60 Hz),
    ``"balanced"`` (the same in two substeps: every gait's duty factor within 0.05
    of nominal, about 0.57 of the fast preset's real-time factor) or ``"accurate"`` (dt
    1/240 s, control at 120 Hz); see :class:`pyhexapod.Walker`.
    One env step is ``ticks_per_step`` control ticks; None (the default) is one
    1/60 s step (``STEP_S``: one fast or balanced tick, two accurate ones). ``step_dt_s`` is
    the simulated time of a step.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        command: str = "velocity",
        gait: str = "tripod",
        ticks_per_step: int | None = None,
        preset: str = "fast",
    ) -> None:
        self._task = _Task(command, ticks_per_step)
        self.action_space = self._task.action_space
        self.observation_space = _observation_space()
        self._walker = Walker(gait, preset=preset)
        self.preset = preset
        self.ticks_per_step = _ticks_per_step(ticks_per_step, self._walker.control_dt_s)
        self.step_dt_s = self.ticks_per_step * self._walker.control_dt_s
        self._target = np.zeros(3)

    def _obs(self) -> np.ndarray:
        return np.concatenate([self._walker.observation(), self._target])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._walker.reset()
        if options and "target" in options:
            t = np.asarray(options["target"], dtype=np.float64)
            if t.shape != (3,) or not np.all(np.isfinite(t)):
                raise ValueError(f"options['target'] must be 3 finite floats, got {options['target']!r}")
            self._target = t
        else:
            self._target = _Task.sample_target(self.np_random)
        return self._obs(), {"time_s": self._walker.time_s}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        w = self._walker
        cmd = self._task.body_command(action, w)
        for _ in range(self.ticks_per_step):
            w.tick(cmd)
        obs = self._obs()
        fallen = bool(w.fallen)
        reward = _Task.reward(obs, self._target, fallen)
        return obs, reward, fallen, False, {"time_s": w.time_s}

    @property
    def walker(self) -> Walker:
        """The underlying simulation."""
        return self._walker

    def close(self) -> None:
        self._walker.close()


class HexapodWalkVecEnv(gym.vector.VectorEnv):
    """``num_envs`` HexapodWalkEnv stepped together in Rust threads.

    ``preset`` and ``ticks_per_step`` as for :class:`HexapodWalkEnv`. The walkers
    are stepped by ``num_threads`` threads (None: one per CPU the process may run
    on, at most one per env; see :class:`pyhexapod.VecWalker`). Finished
    sub-environments are reset in the same step (the final observation is in
    ``info["final_obs"]``, with ``info["_final_obs"]`` as its mask).
    """

    metadata = {"render_modes": [], "autoreset_mode": getattr(gym.vector, "AutoresetMode", None) and gym.vector.AutoresetMode.SAME_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        command: str = "velocity",
        gait: str = "tripod",
        ticks_per_step: int | None = None,
        max_episode_steps: int = MAX_EPISODE_STEPS,
        preset: str = "fast",
        num_threads: int | None = None,
    ) -> None:
        self._task = _Task(command, ticks_per_step)
        self.num_envs = num_envs
        self.single_action_space = self._task.action_space
        self.single_observation_space = _observation_space()
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.max_episode_steps = max_episode_steps
        self._walkers = VecWalker(num_envs, gait, preset=preset, num_threads=num_threads)
        self.preset = preset
        self.ticks_per_step = _ticks_per_step(ticks_per_step, self._walkers.control_dt_s)
        self.step_dt_s = self.ticks_per_step * self._walkers.control_dt_s
        self._targets = np.zeros((num_envs, 3))
        self._steps = np.zeros(num_envs, dtype=np.int64)
        self._rng = np.random.default_rng()

    @property
    def num_threads(self) -> int:
        """The threads that step the walkers (the calling one included)."""
        return self._walkers.num_threads

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._walkers.reset()
        self._targets = np.stack([_Task.sample_target(self._rng) for _ in range(self.num_envs)])
        self._steps[:] = 0
        return np.concatenate([self._walkers.observations(), self._targets], axis=1), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        yaws = self._walkers.observations()[:, 5] if self._task.command == "heading" else np.zeros(self.num_envs)
        cmds = self._task.body_commands(actions, yaws)
        obs, fallen = self._walkers.step(cmds)
        for _ in range(self.ticks_per_step - 1):
            obs, f = self._walkers.step(cmds)
            fallen |= f
        full = np.concatenate([obs, self._targets], axis=1)
        rewards = _Task.rewards(full, self._targets, fallen)
        self._steps += 1
        truncated = (self._steps >= self.max_episode_steps) & ~fallen
        done = fallen | truncated
        info: dict[str, Any] = {}
        if done.any():
            info["final_obs"] = np.where(done[:, None], full, np.nan)
            info["_final_obs"] = done.copy()
            self._walkers.reset(done)
            for i in np.flatnonzero(done):
                self._targets[i] = _Task.sample_target(self._rng)
            self._steps[done] = 0
            full = np.concatenate([self._walkers.observations(), self._targets], axis=1)
        return full, rewards, fallen, truncated, info


class HexapodMazeEnv(gym.Env):
    """The paper's maze as a Gymnasium env: ``Discrete(4)`` moves, the cell index as observation.

    ``rewards="reference"`` (Sichkar's code: +1 goal, -1 obstacle, episode ends on
    both) or ``"paper"`` (the paper's text: +1 closer, -1 obstacle, 0 idle).
    Pass ``maze=`` a :class:`pyhexapod.Maze` or maze text for another maze.
    """

    metadata = {"render_modes": []}

    def __init__(self, maze: Maze | str | None = None, rewards: str = "reference") -> None:
        if maze is None:
            self.maze = Maze.paper()
        elif isinstance(maze, str):
            self.maze = Maze(maze)
        else:
            self.maze = maze
        if rewards not in ("reference", "paper"):
            raise ValueError(f'rewards must be "reference" or "paper", got {rewards!r}')
        self.rewards = rewards
        self.action_space = spaces.Discrete(4)
        self.observation_space = spaces.Discrete(self.maze.width * self.maze.height)
        self._cell = self.maze.start

    def _obs(self) -> int:
        return self.maze.index(*self._cell)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self._cell = self.maze.start
        return self._obs(), {"cell": self._cell}

    def step(self, action: Any) -> tuple[int, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise HexapodError(f"action must be 0 up, 1 down, 2 right or 3 left, got {action!r}")
        col, row, reward, ends, outcome = self.maze.transition(*self._cell, int(action), self.rewards)
        self._cell = (col, row)
        return self._obs(), reward, ends, False, {"cell": self._cell, "outcome": outcome}


def register() -> None:
    """Registers the environments with Gymnasium (done on ``import pyhexapod``)."""
    if "pyhexapod/HexapodWalk-v0" not in gym.registry:
        gym.register(
            id="pyhexapod/HexapodWalk-v0",
            entry_point="pyhexapod.envs:HexapodWalkEnv",
            vector_entry_point="pyhexapod.envs:HexapodWalkVecEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
        )
    if "pyhexapod/HexapodMaze-v0" not in gym.registry:
        gym.register(id="pyhexapod/HexapodMaze-v0", entry_point="pyhexapod.envs:HexapodMazeEnv", max_episode_steps=200)
