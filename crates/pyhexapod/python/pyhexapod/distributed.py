"""Ray for the gait search and for parallel rollouts (``pip install pyhexapod[ray]``).

- :class:`RayRunner`: the runner of :func:`pyhexapod.search.search` that
  evaluates each generation's candidates as Ray tasks, on one machine
  (``ray.init()`` with ``workers`` CPUs) or on an existing cluster
  (``RAY_ADDRESS`` or ``address=``). A task whose worker dies is retried
  (``max_retries``); one that still fails raises, nothing is dropped.
- :class:`RolloutPool` / :func:`rollouts`: Gymnasium environments of this
  package inside Ray actors, each stepping its own env with NumPy policies
  (one for all episodes, or one per episode as random search needs) and
  sending back whole episodes. The pattern of Ray's own env runners
  (RLlib's ``EnvRunner``): no torch needed here; RLlib users register the
  env instead (``docs/scaling.md``).

Ray is imported when a runner or a worker is made, not with this module.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._pyhexapod import HexapodError

__all__ = ["RayRunner", "RolloutPool", "RolloutWorker", "linear_policy", "rollouts", "serial_rollouts"]


def _ray() -> Any:
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise HexapodError("Ray is not installed: pip install pyhexapod[ray]") from e
    return ray


class RayRunner:
    """Evaluates calls as Ray tasks, results in call order.

    ``workers``: CPUs of a new local Ray started here (None: all of this
    machine's), even beside a ``ray start`` cluster on the same machine.
    With ``address`` or the ``RAY_ADDRESS`` environment variable it joins
    that cluster and uses all its CPUs; in a process where Ray already runs
    it uses that Ray. Either way ``workers`` must then be None (a
    HexapodError otherwise: it could not be honoured).
    ``max_retries``: re-runs of a task whose worker process died (Ray's
    system failures); exceptions raised by the evaluation itself are not
    retried, they are the caller's bad input. Use as a context manager, or
    call :meth:`shutdown`, to stop the Ray this runner started."""

    def __init__(self, workers: Optional[int] = None, *, address: Optional[str] = None, max_retries: int = 3) -> None:
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise HexapodError(f"workers must be an int >= 1 or None, got {workers!r}")
        if isinstance(max_retries, bool) or not isinstance(max_retries, int) or max_retries < 0:
            raise HexapodError(f"max_retries must be an int >= 0, got {max_retries!r}")
        ray = _ray()
        self.max_retries = max_retries
        address = address or os.environ.get("RAY_ADDRESS")
        self._started = False
        if workers is not None and (address or ray.is_initialized()):
            where = f"the cluster at {address}" if address else "the Ray already running in this process"
            raise HexapodError(f"workers={workers} cannot size {where}: pass workers=None to use all its CPUs")
        if not ray.is_initialized():
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                # "local": a new Ray, not one a `ray start` left on this machine.
                ray.init(address="local", num_cpus=workers, include_dashboard=False, log_to_driver=False)
                self._started = True
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._ray = ray
        # One remote function for the runner's life, not one per generation.
        self._task = ray.remote(num_cpus=1, max_retries=max_retries, retry_exceptions=False)(_call)

    def map(
        self, fn: Callable[..., Any], calls: Sequence[Dict[str, Any]], done: Optional[Callable[[], None]] = None
    ) -> List[Any]:
        """``[fn(**c) for c in calls]`` as Ray tasks (one CPU each), in call
        order whatever finishes first; ``done()`` as each one finishes."""
        refs = [self._task.remote(fn, c) for c in calls]
        if done is not None:
            pending = list(refs)
            while pending:
                ready, pending = self._ray.wait(pending, num_returns=1)
                done()
        return self._ray.get(refs)

    def shutdown(self) -> None:
        """Stops the local Ray this runner started (a joined cluster keeps running)."""
        if self._started and self._ray.is_initialized():
            self._ray.shutdown()
        self._started = False

    def __enter__(self) -> "RayRunner":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.shutdown()


def _call(fn: Callable[..., Any], kwargs: Dict[str, Any]) -> Any:
    return fn(**kwargs)


def linear_policy(
    weights: np.ndarray, bias: Optional[np.ndarray] = None, low: Any = -1.0, high: Any = 1.0
) -> Callable[[np.ndarray], np.ndarray]:
    """``action = clip(weights @ obs + bias, low, high)``: a picklable NumPy
    policy for rollouts (pass the env's ``action_space.low`` / ``.high``)."""
    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 2:
        raise HexapodError(f"weights must be 2-D (actions, observations), got shape {w.shape}")
    b = np.zeros(w.shape[0]) if bias is None else np.asarray(bias, dtype=np.float64)
    if b.shape != (w.shape[0],):
        raise HexapodError(f"bias must have shape ({w.shape[0]},), got {b.shape}")
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(b))):
        raise HexapodError("weights and bias must be finite")
    return _Linear(w, b, np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64))


class _Linear:
    def __init__(self, w: np.ndarray, b: np.ndarray, low: np.ndarray, high: np.ndarray) -> None:
        self.w, self.b, self.low, self.high = w, b, low, high

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.clip(self.w @ obs + self.b, self.low, self.high)


def _episode(env: Any, policy: Callable[[np.ndarray], np.ndarray], seed: int, max_steps: int) -> Dict[str, Any]:
    obs, _ = env.reset(seed=seed)
    observations, actions, rewards = [obs], [], []
    terminated = truncated = False
    for _ in range(max_steps):
        a = np.asarray(policy(obs), dtype=env.action_space.dtype)
        obs, r, terminated, truncated, _ = env.step(a)
        observations.append(obs)
        actions.append(a)
        rewards.append(r)
        if terminated or truncated:
            break
    return {
        "seed": seed,
        "observations": np.asarray(observations),
        "actions": np.asarray(actions),
        "rewards": np.asarray(rewards, dtype=np.float64),
        "return": float(np.sum(rewards)),
        "terminated": bool(terminated),
        "truncated": bool(truncated),
    }


Policy = Callable[[np.ndarray], np.ndarray]


class RolloutWorker:
    """One Gymnasium env (``gym.make(env_id, **env_kwargs)``) kept alive
    between episodes; :meth:`episodes` plays one episode per (policy, seed)
    pair. Plain Python here; :class:`RolloutPool` runs it as Ray actors."""

    def __init__(self, env_id: str = "pyhexapod/HexapodWalk-v0", env_kwargs: Optional[Dict[str, Any]] = None) -> None:
        import gymnasium as gym

        import pyhexapod  # noqa: F401  (registers the envs in the worker process)

        self.env = gym.make(env_id, **(env_kwargs or {}))

    def episodes(self, jobs: Sequence[Tuple[Policy, int]], max_steps: int) -> List[Dict[str, Any]]:
        """One episode per (policy, seed): reset with the seed, at most ``max_steps`` steps."""
        return [_episode(self.env, policy, int(s), max_steps) for policy, s in jobs]

    def close(self) -> None:
        self.env.close()


def _positive(name: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise HexapodError(f"{name} must be an int >= 1, got {v!r}")
    return v


def _jobs(policy: Union[Policy, Sequence[Policy]], seeds: Sequence[int], max_steps: int) -> List[Tuple[Policy, int]]:
    """(policy, seed) pairs, every argument checked: one policy for all seeds or one per seed."""
    seeds = list(seeds)
    if not seeds or any(isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0 for s in seeds):
        raise HexapodError(f"seeds must be a non-empty list of ints >= 0, got {seeds!r}")
    _positive("max_steps", max_steps)
    if callable(policy):
        policies: List[Policy] = [policy] * len(seeds)
    else:
        try:
            policies = list(policy)
        except TypeError:
            raise HexapodError(f"policy must be a callable or a sequence of them, got {policy!r}") from None
        if len(policies) != len(seeds):
            raise HexapodError(f"policy must be a callable or one callable per seed ({len(seeds)}), got {len(policies)}")
        bad = [i for i, p in enumerate(policies) if not callable(p)]
        if bad:
            raise HexapodError(f"policy {bad[0]} is not callable: {policies[bad[0]]!r}")
    return list(zip(policies, [int(s) for s in seeds]))


def serial_rollouts(
    policy: Union[Policy, Sequence[Policy]],
    seeds: Sequence[int],
    *,
    max_steps: int = 200,
    env_id: str = "pyhexapod/HexapodWalk-v0",
    env_kwargs: Optional[Dict[str, Any]] = None,
) -> List[Dict[str, Any]]:
    """The episodes of :func:`rollouts`, in this process with one env."""
    jobs = _jobs(policy, seeds, max_steps)
    w = RolloutWorker(env_id, env_kwargs)
    try:
        return w.episodes(jobs, max_steps)
    finally:
        w.close()


class RolloutPool:
    """``workers`` Ray actors, each holding one env for as long as the pool
    lives (an env and a worker process are made once, not per batch).
    :meth:`run` deals (policy, seed) jobs round robin and returns the
    episodes in job order, equal to :func:`serial_rollouts` since each
    episode depends only on its policy and seed. An actor whose process
    dies is restarted once and its batch retried. Needs Ray initialised
    (e.g. inside ``with RayRunner(...)``); a context manager."""

    def __init__(
        self,
        workers: int = 2,
        *,
        max_steps: int = 200,
        env_id: str = "pyhexapod/HexapodWalk-v0",
        env_kwargs: Optional[Dict[str, Any]] = None,
    ) -> None:
        _positive("workers", workers)
        _positive("max_steps", max_steps)
        ray = _ray()
        if not ray.is_initialized():
            raise HexapodError("Ray is not initialised: call ray.init() or use RayRunner first")
        cpus = int(ray.cluster_resources().get("CPU", 0))
        if workers > cpus:
            # An actor takes one CPU for its life: more than the cluster has would wait forever.
            raise HexapodError(f"workers={workers} is more than the {cpus} CPUs of the Ray cluster")
        import gymnasium as gym

        import pyhexapod  # noqa: F401  (registers the envs here too)

        try:
            gym.spec(env_id)
        except gym.error.Error as e:
            raise HexapodError(f"unknown env_id {env_id!r}: {e}") from None
        self._ray = ray
        self.max_steps = max_steps
        actor = ray.remote(num_cpus=1, max_restarts=1, max_task_retries=1)(RolloutWorker)
        self._pool = [actor.remote(env_id, env_kwargs) for _ in range(workers)]

    def run(self, policy: Union[Policy, Sequence[Policy]], seeds: Sequence[int]) -> List[Dict[str, Any]]:
        """One episode per seed, with ``policy`` (one for all) or one policy per seed."""
        if not self._pool:
            raise HexapodError("the rollout pool is closed")
        jobs = _jobs(policy, seeds, self.max_steps)
        n = min(len(self._pool), len(jobs))
        parts = [jobs[i::n] for i in range(n)]
        done = self._ray.get([a.episodes.remote(part, self.max_steps) for a, part in zip(self._pool, parts)])
        out: List[Dict[str, Any]] = [{}] * len(jobs)
        for i, (eps, part) in enumerate(zip(done, parts)):
            if len(eps) != len(part):
                raise HexapodError(f"rollout worker {i} returned {len(eps)} episodes for {len(part)} jobs")
            for k, ep in enumerate(eps):
                out[i + k * n] = ep
        return out

    def close(self) -> None:
        """Ends the actors."""
        for a in self._pool:
            self._ray.kill(a)
        self._pool = []

    def __enter__(self) -> "RolloutPool":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def rollouts(
    policy: Union[Policy, Sequence[Policy]],
    seeds: Sequence[int],
    *,
    workers: int = 2,
    max_steps: int = 200,
    env_id: str = "pyhexapod/HexapodWalk-v0",
    env_kwargs: Optional[Dict[str, Any]] = None,
) -> List[Dict[str, Any]]:
    """One episode per seed on a :class:`RolloutPool` of ``min(workers,
    len(seeds))`` actors made for this call (keep a pool for many batches)."""
    jobs = _jobs(policy, seeds, max_steps)
    with RolloutPool(min(_positive("workers", workers), len(jobs)), max_steps=max_steps, env_id=env_id, env_kwargs=env_kwargs) as pool:
        return pool.run([p for p, _ in jobs], [s for _, s in jobs])
