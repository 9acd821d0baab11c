"""Gait search: one seeded physics walk per set of gait parameters, and a
CMA-ES search over them, run serially or on Ray workers.

:func:`evaluate` is the unit of work: a :class:`GaitParams` and a seed in, a
dict of metrics out (speed, cost of transport, stability margin, falls,
heading drift). It is pure: the walk is deterministic physics and the seed
only draws the command noise (and, over rough ground, the slats), so the
same parameters and seed give the same metrics in any process on any
machine with the same wheel.

:func:`search` asks CMA-ES (the ``cma`` package) for a population of
candidates per generation, evaluates them with a runner (:class:`SerialRunner`
here, :class:`pyhexapod.distributed.RayRunner` across Ray workers) and
keeps the whole history. Results come back in candidate order whatever
finishes first, so the history does not depend on the runner or the number
of workers.

``pip install pyhexapod[ray]`` brings ``cma``, ``ray`` and ``tqdm``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ._pyhexapod import Gait, HexapodError, SimError, Walker

__all__ = [
    "GAITS",
    "RANGES",
    "SEARCHED",
    "GaitParams",
    "SerialRunner",
    "ask_feasible",
    "check_search",
    "commands",
    "evaluate",
    "new_cma",
    "objective",
    "place_obstacles",
    "search",
]

#: Gait families by name: the contralateral lag (cycles) of the back-to-front
#: (metachronal) pattern, as in :meth:`Gait.metachronal`. At their own duty
#: factor they are the named gaits (tripod 1/2, tetrapod 2/3, wave 5/6); a
#: given ``duty_factor`` keeps the lag and changes the duty (tripod and wave
#: are then the same family).
GAITS: Dict[str, float] = {"tripod": 0.5, "tetrapod": 1.0 / 3.0, "wave": 0.5}

#: Allowed range of each float parameter (inclusive), around the simulated
#: robot's defaults. Values outside are a HexapodError; inside, a
#: combination the legs cannot reach is one too (gait-core's workspace check:
#: e.g. a wide stance needs a low body, a high lift a high one), which
#: :func:`search` scores as infeasible.
RANGES: Dict[str, Tuple[float, float]] = {
    "speed_m_s": (0.01, 0.25),
    "frequency_hz": (0.5, 2.0),
    "duty_factor": (0.5, 0.85),
    "lift_height_m": (0.01, 0.05),
    "stance_width_m": (0.14, 0.18),
    "stance_height_m": (0.07, 0.11),
}

#: The parameters :func:`search` varies (the speed is the requirement, the
#: gait family is chosen by the caller; as the duty factor is searched, the
#: family only sets the contralateral lag and the starting duty, so "wave"
#: searches the same family as "tripod" from another start).
SEARCHED: Tuple[str, ...] = (
    "frequency_hz",
    "duty_factor",
    "lift_height_m",
    "stance_width_m",
    "stance_height_m",
)


#: The simulated walker's speed limit (sim-rapier's ``WalkerConfig``).
WALKER_SPEED_LIMIT_M_S = 0.25

#: Default command noise of a walk (:func:`commands`): 5 % of the speed and
#: 0.05 rad/s of yaw rate, standard deviations.
NOISE = 0.05

#: Default speed tolerance of :func:`objective`: a walk must reach 85 % of
#: the required speed (a 4 s walk from standing averages about 95 %).
TOLERANCE = 0.15


@dataclass(frozen=True)
class GaitParams:
    """One set of gait parameters. The defaults are the simulated robot's
    walker defaults (gait-core's ``EngineConfig::default`` with its speed
    limit at 0.25 m/s), so ``GaitParams()`` walks as ``Walker("tripod")``.

    - ``speed_m_s``: forward speed command.
    - ``frequency_hz``: the stepping frequency's floor, gait-core's
      ``min_frequency_hz``: the engine steps at it unless a stance stroke
      would then exceed 0.06 m (``max_stride_m``), when it steps faster
      (at 0.1 m/s and duty 1/2, 0.83 Hz): the metrics' ``frequency_hz`` is
      the frequency walked.
    - ``duty_factor``: fraction of the cycle in stance; None is the gait's own.
    - ``lift_height_m``: peak foot lift in swing.
    - ``stance_width_m``: horizontal distance of a neutral foot from its coxa
      (gait-core's ``foot_radius_m``).
    - ``stance_height_m``: body origin above the ground (``stand_height_m``).
    - ``gait``: a family of :data:`GAITS`.
    """

    speed_m_s: float = 0.10
    frequency_hz: float = 0.8
    duty_factor: Optional[float] = None
    lift_height_m: float = 0.038
    stance_width_m: float = 0.16
    stance_height_m: float = 0.09
    gait: str = "tripod"

    def to_dict(self) -> Dict[str, Any]:
        """The parameters as a plain dict (JSON-ready)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "GaitParams":
        """Parameters from a dict of field names (unknown names are a HexapodError)."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise HexapodError(f"unknown gait parameter(s) {unknown} (known: {sorted(known)})")
        return cls(**dict(d))

    def validate(self) -> "GaitParams":
        """Checks every parameter (NaN, :data:`RANGES`, the gait name) and
        that the walker accepts the combination (gait-core's workspace check
        with the walker's engine configuration, load sharing's depth
        included: the feet can reach their workspace). Raises HexapodError
        (a GaitError from gait-core) naming
        the problem, TypeError for a value that is not a number (the
        package's rule for wrong types); returns self."""
        if not isinstance(self.gait, str) or self.gait not in GAITS:
            raise HexapodError(f"unknown gait {self.gait!r} (known: {', '.join(GAITS)})")
        for name, (lo, hi) in RANGES.items():
            v = getattr(self, name)
            if name == "duty_factor" and v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise TypeError(f"{name} must be a float, got {type(v).__name__}")
            if not math.isfinite(v):
                raise HexapodError(f"{name} must be finite, got {v}")
            if not lo <= v <= hi:
                raise HexapodError(f"{name} = {v} is outside [{lo}, {hi}]")
        # The walker's engine, as evaluate() builds it (both presets share it).
        Walker(self.gait_object(), engine=self.engine_options()).close()
        return self

    def gait_object(self) -> Gait:
        """The gait-core gait: the named gait, or its family at ``duty_factor``."""
        if self.duty_factor is None:
            return Gait.from_name(self.gait)
        return Gait.metachronal(float(self.duty_factor), GAITS[self.gait])

    def engine_options(self) -> Dict[str, float]:
        """The ``engine`` dict of :class:`Walker` for these parameters."""
        return {
            "min_frequency_hz": float(self.frequency_hz),
            "lift_height_m": float(self.lift_height_m),
            "foot_radius_m": float(self.stance_width_m),
            "stand_height_m": float(self.stance_height_m),
        }


def _noise(rng: np.random.Generator, n: int, dt_s: float, tau_s: float) -> np.ndarray:
    """Unit-variance Ornstein-Uhlenbeck noise, n samples dt_s apart."""
    a = math.exp(-dt_s / tau_s)
    b = math.sqrt(1.0 - a * a)
    out = np.empty(n)
    x = rng.standard_normal()
    for i in range(n):
        out[i] = x
        x = a * x + b * rng.standard_normal()
    return out


#: Time constant of the command noise's Ornstein-Uhlenbeck process (s).
TAU_S = 0.5


def commands(
    params: GaitParams,
    seconds: float,
    seed: int,
    control_dt_s: float,
    *,
    noise: float = NOISE,
    tau_s: float = TAU_S,
) -> np.ndarray:
    """The (N, 3) command sequence of a walk: forward at ``params.speed_m_s``
    with seeded operator noise, an Ornstein-Uhlenbeck process of time
    constant ``tau_s``: the speed varies by ``noise`` of itself (standard
    deviation) and the yaw rate by ``noise`` rad/s. Like a joystick, the
    noisy speed saturates at 0 and at the walker's limit (0.25 m/s; at the
    default noise only a command of 0.22 m/s or more reaches it, 3 standard
    deviations). ``noise=0`` walks straight at constant speed (the seed is
    then unused)."""
    params.validate()
    _check_seconds(seconds)
    _check_seed(seed)
    _check_noise(noise)
    for name, v in (("control_dt_s", control_dt_s), ("tau_s", tau_s)):
        _check_number(name, v, 1e-4, 10.0, " s")
    return _commands(params, seconds, seed, control_dt_s, noise, tau_s)


def _commands(params: GaitParams, seconds: float, seed: int, control_dt_s: float, noise: float, tau_s: float) -> np.ndarray:
    """:func:`commands` on checked arguments."""
    n = int(round(seconds / control_dt_s))
    cmd = np.zeros((n, 3))
    cmd[:, 0] = params.speed_m_s
    if noise > 0.0:
        rng = np.random.default_rng(seed)
        cmd[:, 0] *= 1.0 + noise * _noise(rng, n, control_dt_s, tau_s)
        cmd[:, 2] = noise * _noise(rng, n, control_dt_s, tau_s)
        np.clip(cmd[:, 0], 0.0, WALKER_SPEED_LIMIT_M_S, out=cmd[:, 0])
    return cmd


def _check_number(name: str, v: Any, lo: float, hi: float, unit: str = "") -> None:
    """``v`` is a number (not a bool) in ``[lo, hi]`` (NaN is not)."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not (lo <= v <= hi):
        raise HexapodError(f"{name} must be in [{lo:g}, {hi:g}]{unit}, got {v!r}")


def _check_seconds(seconds: Any) -> None:
    _check_number("seconds", seconds, 0.1, 600.0)


def _check_seed(seed: Any) -> None:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not (0 <= seed < 2**32):
        raise HexapodError(f"seed must be an int in [0, 2**32), got {seed!r}")


def _check_noise(noise: Any) -> None:
    _check_number("noise", noise, 0.0, 0.5)


def _check_preset(preset: Any) -> None:
    if preset not in ("accurate", "balanced", "fast"):
        raise HexapodError(f"unknown preset {preset!r} (accurate, balanced, fast)")


def _check_obstacles(obstacles_m: Any) -> None:
    _check_number("obstacles_m", obstacles_m, 0.0, MAX_OBSTACLE_M, " m")


def _check_walk(seconds: float, seed: int, noise: float, preset: str, obstacles_m: float = 0.0) -> None:
    """Every argument of a walk but its parameters."""
    _check_seconds(seconds)
    _check_seed(seed)
    _check_noise(noise)
    _check_preset(preset)
    _check_obstacles(obstacles_m)


#: Tallest slat :func:`evaluate` places (m): about the robot's lift range.
MAX_OBSTACLE_M = 0.03


#: Half depth of a slat along the path (m), and the clearance kept between a
#: slat's centre and a foot standing at the start (m).
SLAT_HALF_DEPTH_M = 0.01
SLAT_FOOT_CLEARANCE_M = 0.04


def place_obstacles(walker: Walker, height_m: float, seed: int, length_m: float) -> List[Tuple[float, float]]:
    """Seeded slats across the walk's path under every leg: fixed boxes 20 mm
    deep and 0.8 m wide, one every 0.05-0.09 m from just ahead of the hind
    feet to ``length_m`` beyond the front feet, each of height uniform in
    [1/2, 1] x ``height_m``; a slat that would lie within 4 cm of a foot
    standing at the start is left out (the robot starts on flat ground).
    They are drawn from a stream of their own (``default_rng([seed, 1])``),
    so a seed's command noise is the same with and without them. Returns
    each slat's (x from the body's start, height)."""
    _check_seed(seed)
    _check_obstacles(height_m)
    if isinstance(length_m, bool) or not isinstance(length_m, (int, float)) or not (0.0 < length_m <= 100.0):
        raise HexapodError(f"length_m must be in (0, 100] m, got {length_m!r}")
    rng = np.random.default_rng([int(seed), 1])
    x0, y0, _ = walker.position_m
    feet_x = walker.foot_positions_m[:, 0] - x0
    slats = []
    x = float(feet_x.min()) + SLAT_FOOT_CLEARANCE_M
    end = float(feet_x.max()) + float(length_m)
    while x < end:
        h = float(height_m * rng.uniform(0.5, 1.0))
        if np.all(np.abs(feet_x - x) >= SLAT_FOOT_CLEARANCE_M):
            walker.add_wall([x0 + x, y0, h / 2.0], [SLAT_HALF_DEPTH_M, 0.4, h / 2.0])
            slats.append((x, h))
        x += float(rng.uniform(0.05, 0.09))
    return slats


def evaluate(
    params: GaitParams | Mapping[str, Any],
    seconds: float = 4.0,
    seed: int = 0,
    *,
    noise: float = NOISE,
    preset: str = "accurate",
    obstacles_m: float = 0.0,
) -> Dict[str, Any]:
    """One seeded physics walk of ``seconds`` with ``params``, on flat ground
    or, with ``obstacles_m`` > 0, over seeded slats up to that high
    (:func:`place_obstacles`); returns its metrics:

    - ``speed_m_s``: mean speed along the body's x axis;
    - ``cost_of_transport``: servo work over m g times the path (None on a
      path under 1 mm);
    - ``stability_margin_m``: smallest static stability margin;
    - ``falls``: falls (base below half height or tilted over 40 degrees),
      1 if the simulation stopped (diverged);
    - ``heading_drift_deg``: |measured heading - the commanded yaw rate's
      integral| at the end;
    - ``frequency_hz``: the stepping frequency at the end of the walk;
    - ``energy_j``, ``distance_m``; ``stopped``: why the walk stopped early,
      or None.

    Pure: no clock, no global random state, so equal arguments give equal
    metrics (bit for bit) in any process."""
    p = params if isinstance(params, GaitParams) else GaitParams.from_dict(params)
    p.validate()
    _check_walk(seconds, seed, noise, preset, obstacles_m)
    w = Walker(p.gait_object(), preset=preset, engine=p.engine_options())
    cmd = _commands(p, seconds, int(seed), w.control_dt_s, noise, TAU_S)
    if obstacles_m > 0.0:
        # Slats over 1.5x the path at the commanded speed beyond the front feet, at least 0.3 m.
        place_obstacles(w, float(obstacles_m), int(seed), max(0.3, 1.5 * p.speed_m_s * seconds))
    stopped = None
    try:
        w.run(cmd, record=False)
    except SimError as e:  # a diverged walk: its metrics so far, counted as a fall
        stopped = str(e)
    s = w.summary()
    return {
        "speed_m_s": s["mean_forward_speed_m_s"],
        "cost_of_transport": s["cost_of_transport"],
        "stability_margin_m": s["stability_margin_m"][0],
        "falls": int(s["falls"]) + (1 if stopped else 0),
        "heading_drift_deg": abs(s["final_heading_error_deg"]),
        "frequency_hz": w.frequency_hz,
        "energy_j": s["mechanical_energy_j"],
        "distance_m": s["distance_m"],
        "stopped": stopped,
    }


#: Objective of an infeasible candidate (a gait-core rejection): above any
#: walking candidate's.
INFEASIBLE = 100.0


def objective(
    metrics: Optional[Mapping[str, Any]],
    required_speed_m_s: float,
    tolerance: float = TOLERANCE,
    min_margin_m: Optional[float] = None,
) -> float:
    """What :func:`search` minimises: the cost of transport of a walk without
    a fall that reaches ``(1 - tolerance)`` of the required speed (and, with
    ``min_margin_m``, whose smallest static stability margin is at least
    that); otherwise 10 plus penalties (10 per fall, 100 per m/s of missing
    speed, 1000 per m of missing margin), so that every walking candidate
    that meets the constraints beats every one that does not. None
    (gait-core rejected the parameters) is :data:`INFEASIBLE`."""
    if metrics is None:
        return INFEASIBLE
    cot = metrics["cost_of_transport"]
    short = max(0.0, (1.0 - tolerance) * required_speed_m_s - metrics["speed_m_s"])
    unsafe = 0.0
    if min_margin_m is not None:
        unsafe = max(0.0, min_margin_m - metrics["stability_margin_m"])
    if metrics["falls"] == 0 and short == 0.0 and unsafe == 0.0 and cot is not None:
        return float(cot)
    return 10.0 + 10.0 * metrics["falls"] + 100.0 * short + 1000.0 * unsafe


class SerialRunner:
    """Evaluates one call after another in this process."""

    workers = 1

    def map(
        self, fn: Callable[..., Any], calls: Sequence[Dict[str, Any]], done: Optional[Callable[[], None]] = None
    ) -> List[Any]:
        """``[fn(**c) for c in calls]``, in order; ``done()`` after each call."""
        out = []
        for c in calls:
            out.append(fn(**c))
            if done is not None:
                done()
        return out


def _to_unit(p: GaitParams) -> np.ndarray:
    x = []
    for name in SEARCHED:
        v = getattr(p, name)
        if name == "duty_factor" and v is None:
            v = p.gait_object().duty_factor
        lo, hi = RANGES[name]
        x.append((v - lo) / (hi - lo))
    return np.array(x)


def _from_unit(x: Sequence[float], base: GaitParams) -> GaitParams:
    values: Dict[str, Any] = {}
    for name, u in zip(SEARCHED, x):
        lo, hi = RANGES[name]
        # Rounded to 6 decimals (1 um, 1 uHz) for a readable history.
        values[name] = round(lo + (hi - lo) * min(1.0, max(0.0, float(u))), 6)
    return dataclasses.replace(base, **values)


def _feasible(p: GaitParams) -> bool:
    try:
        p.validate()
        return True
    except HexapodError:
        return False


def check_search(
    generations: int,
    population: int,
    seconds: float,
    seed: int,
    preset: str = "accurate",
    *,
    noise: float = NOISE,
    sigma: float = 0.2,
    tolerance: float = TOLERANCE,
    obstacles_m: float = 0.0,
) -> None:
    """The argument checks of :func:`search` (a HexapodError naming the bad
    one), for callers that check before they start Ray."""
    _check_walk(seconds, seed, noise, preset, obstacles_m)
    for name, v, lo in (("generations", generations, 1), ("population", population, 2)):
        if isinstance(v, bool) or not isinstance(v, int) or not (lo <= v <= 10_000):
            raise HexapodError(f"{name} must be an int in [{lo}, 10000], got {v!r}")
    if isinstance(sigma, bool) or not isinstance(sigma, (int, float)) or not (0.0 < sigma <= 1.0):
        raise HexapodError(f"sigma must be in (0, 1], got {sigma!r}")
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not (0.0 <= tolerance < 1.0):
        raise HexapodError(f"tolerance must be in [0, 1), got {tolerance!r}")


def new_cma(cma: Any, start: GaitParams, sigma: float, population: int, seed: int) -> Any:
    """CMA-ES at ``start`` in the unit box, drawing from its own generator
    (``numpy.random.default_rng(seed)``): cma's ``seed`` option would reseed
    NumPy's global generator, which anything else in the process may draw
    from between generations."""
    rng = np.random.default_rng(seed)

    def randn(*shape: int) -> np.ndarray:
        return rng.standard_normal(shape)

    return cma.CMAEvolutionStrategy(
        _to_unit(start).tolist(),
        sigma,
        {"randn": randn, "popsize": population, "bounds": [0.0, 1.0], "verbose": -9},
    )


#: Draws per candidate before an infeasible one is kept (scored INFEASIBLE).
RESAMPLES = 30


def ask_feasible(es: Any, population: int, start: GaitParams) -> Tuple[List[Any], List[GaitParams], List[bool]]:
    """A generation of ``population`` candidates the legs can reach, from a
    CMA-ES made by :func:`new_cma` at ``start``, for a loop of one's own
    (``es.tell(xs, costs)`` after the walks): each infeasible draw is replaced
    by a new one from the same distribution (CMA-ES's own resampling, as in
    ``ask_and_eval``), up to :data:`RESAMPLES` draws; the check is
    gait-core's (:meth:`GaitParams.validate`), microseconds, on the driver.
    Returns the unit-box points, the candidates and whether each is
    feasible (``False`` only after every draw was rejected)."""
    xs = list(es.ask())
    cands = [_from_unit(x, start) for x in xs]
    ok = [_feasible(c) for c in cands]
    for i in range(population):
        for _ in range(RESAMPLES - 1):
            if ok[i]:
                break
            xs[i] = es.ask(1)[0]
            cands[i] = _from_unit(xs[i], start)
            ok[i] = _feasible(cands[i])
    return xs, cands, ok


def search(
    *,
    generations: int = 10,
    population: int = 8,
    seconds: float = 4.0,
    seed: int = 0,
    start: Optional[GaitParams | Mapping[str, Any]] = None,
    sigma: float = 0.2,
    tolerance: float = TOLERANCE,
    min_margin_m: Optional[float] = None,
    noise: float = NOISE,
    preset: str = "accurate",
    obstacles_m: float = 0.0,
    runner: Any = None,
    progress: bool = False,
) -> Dict[str, Any]:
    """CMA-ES over :data:`SEARCHED` (scaled to [0, 1] by :data:`RANGES`) for
    the lowest cost of transport at ``start.speed_m_s`` without a fall
    (and, with ``min_margin_m``, statically stable by that margin at every
    tick: :func:`objective`), each generation's ``population`` candidates walked
    for ``seconds`` with the same walk ``seed`` (common random numbers: they
    meet the same noise and, with ``obstacles_m``, the same slats) by
    ``runner`` (default :class:`SerialRunner`).

    Everything is checked before the first walk: a bad argument or start is
    a HexapodError. Returns the history: ``config``, ``default`` (the
    start's params, metrics, objective), ``generations`` (each candidate's
    params, metrics, objective), ``best``. The seed fixes CMA-ES's samples
    too, so the history is the same for any runner."""
    try:
        import cma  # the [ray] extra
    except ImportError as e:
        raise HexapodError("the gait search needs cma: pip install pyhexapod[ray]") from e

    if start is None:
        start = GaitParams()
    elif not isinstance(start, GaitParams):
        start = GaitParams.from_dict(start)
    start.validate()
    check_search(generations, population, seconds, seed, preset, noise=noise, sigma=sigma, tolerance=tolerance,
                 obstacles_m=obstacles_m)
    if min_margin_m is not None and (
        isinstance(min_margin_m, bool)
        or not isinstance(min_margin_m, (int, float))
        or not (-0.1 <= min_margin_m <= 0.1)
    ):
        raise HexapodError(f"min_margin_m must be in [-0.1, 0.1] m or None, got {min_margin_m!r}")
    runner = runner or SerialRunner()
    walk = {"seconds": float(seconds), "seed": int(seed), "noise": float(noise), "preset": preset,
            "obstacles_m": float(obstacles_m)}
    v_req = start.speed_m_s

    def record(p: GaitParams, m: Optional[Dict[str, Any]]) -> Dict[str, Any]:
        return {"params": p.to_dict(), "metrics": m, "objective": objective(m, v_req, tolerance, min_margin_m)}

    default = record(start, runner.map(evaluate, [dict(params=start, **walk)])[0])
    es = new_cma(cma, start, sigma, population, int(seed))
    bar = _bar(generations * population) if progress else None
    history: List[Dict[str, Any]] = []
    best = default
    for g in range(generations):
        xs, cands, ok = ask_feasible(es, population, start)
        calls = [dict(params=c, **walk) for c, f in zip(cands, ok) if f]
        tick = (lambda: bar.update(1)) if bar is not None else None
        results = iter(runner.map(evaluate, calls, tick))
        rows = [record(c, next(results) if f else None) for c, f in zip(cands, ok)]
        es.tell(xs, [r["objective"] for r in rows])
        gen_best = min(rows, key=lambda r: r["objective"])
        if gen_best["objective"] < best["objective"]:
            best = dict(gen_best, generation=g)
        history.append({"generation": g, "candidates": rows, "best_objective": gen_best["objective"],
                        "best_so_far": best["objective"]})
        if bar is not None:
            bar.update(population - len(calls))  # the infeasible ones, not walked
            bar.set_postfix(best=f"{best['objective']:.3f}")
    if bar is not None:
        bar.close()
    return {
        "config": {
            "generations": generations,
            "population": population,
            "sigma": sigma,
            "tolerance": tolerance,
            "min_margin_m": min_margin_m,
            "required_speed_m_s": v_req,
            "searched": list(SEARCHED),
            "ranges": {k: list(v) for k, v in RANGES.items()},
            **walk,
        },
        "default": default,
        "generations": history,
        "best": best if "generation" in best else dict(best, generation=None),
    }


def _bar(total: int) -> Any:
    try:
        from tqdm import tqdm
    except ImportError:  # no bar without tqdm
        return None
    return tqdm(total=total, unit="walk", desc="gait search")
