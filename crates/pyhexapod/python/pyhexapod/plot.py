"""Figures with matplotlib (``pip install pyhexapod[plot]``).

Each function draws on a new figure, saves it when ``path`` is given (the format
follows the file extension) and returns the :class:`matplotlib.figure.Figure`.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Mapping, Optional, Sequence, Union

import numpy as np

from ._pyhexapod import LEG_NAMES, Maze, Route, Training

if TYPE_CHECKING:
    from matplotlib.figure import Figure

PathLike = Union[str, "os.PathLike[str]"]


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError("pyhexapod.plot needs matplotlib: pip install 'pyhexapod[plot]'") from e
    return plt


def _finish(fig: "Figure", path: Optional[PathLike]) -> "Figure":
    fig.tight_layout()
    if path is not None:
        fig.savefig(os.fspath(path), dpi=120)
    return fig


def gait_diagram(stance: np.ndarray, dt_s: float, path: Optional[PathLike] = None, title: str = "Gait diagram") -> "Figure":
    """Footfall diagram: a bar per leg where it is in stance. ``stance`` is (N, 6), legs LH..RF."""
    s = np.asarray(stance, dtype=bool)
    if s.ndim != 2 or s.shape[1] != 6:
        raise ValueError(f"stance must have shape (N, 6), got {s.shape}")
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s must be > 0, got {dt_s}")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 3))
    # Front legs on top, as in the usual footfall diagrams.
    order = [4, 2, 0, 5, 3, 1]
    for row, leg in enumerate(order):
        col = s[:, leg]
        edges = np.flatnonzero(np.diff(np.concatenate([[0], col.astype(np.int8), [0]])))
        spans = [(a * dt_s, (b - a) * dt_s) for a, b in zip(edges[::2], edges[1::2])]
        ax.broken_barh(spans, (row - 0.4, 0.8), color="0.2")
    ax.set_yticks(range(6))
    ax.set_yticklabels([LEG_NAMES[i] for i in order])
    ax.invert_yaxis()
    ax.set_xlabel("time (s)")
    ax.set_title(title + " (black = stance)")
    return _finish(fig, path)


def escape_trajectory(result: Mapping[str, Any], path: Optional[PathLike] = None, title: str = "Escape from the toad") -> "Figure":
    """The robot's path away from the toad; ``result`` as returned by ``run_kinematic_escape``
    (keys ``path_m`` (K, 2) and ``toad_xy_m`` (2,))."""
    p = np.asarray(result["path_m"], dtype=np.float64)
    toad = np.asarray(result["toad_xy_m"], dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"path_m must have shape (K, 2), got {p.shape}")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot(p[:, 0], p[:, 1], "o-", label="robot")
    ax.plot(p[0, 0], p[0, 1], "gs", label="start")
    ax.plot(toad[0], toad[1], "r*", markersize=16, label="toad")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend()
    ax.set_title(title)
    return _finish(fig, path)


def maze_route(maze: Maze, route: Optional[Route] = None, path: Optional[PathLike] = None, title: str = "Maze route") -> "Figure":
    """The maze grid (walls dark, start green, goal red) with ``route`` drawn through the cell centres."""
    plt = _pyplot()
    walls = maze.walls()
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.imshow(walls, cmap="Greys", vmin=0, vmax=1.5, origin="upper")
    sc, sr = maze.start
    gc, gr = maze.goal
    ax.add_patch(plt.Rectangle((sc - 0.5, sr - 0.5), 1, 1, color="tab:green", alpha=0.6))
    ax.add_patch(plt.Rectangle((gc - 0.5, gr - 0.5), 1, 1, color="tab:red", alpha=0.6))
    if route is not None:
        cells = route.cells()
        ax.plot(cells[:, 0], cells[:, 1], "-o", color="tab:blue", markersize=4, label=f"route, {route.moves} moves")
        ax.legend(loc="upper right")
    ax.set_xticks(range(maze.width))
    ax.set_yticks(range(maze.height))
    ax.set_xticks(np.arange(-0.5, maze.width), minor=True)
    ax.set_yticks(np.arange(-0.5, maze.height), minor=True)
    ax.grid(which="minor", color="0.7")
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    ax.set_title(title)
    return _finish(fig, path)


def learning_curves(training: Training, path: Optional[PathLike] = None, title: str = "Q-learning") -> "Figure":
    """Steps and cost per episode (the reference code's two curves)."""
    plt = _pyplot()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    steps = training.steps
    cost = training.cost
    a1.plot(np.arange(len(steps)), steps, lw=0.8)
    a1.set_ylabel("steps")
    a2.plot(np.arange(len(cost)), cost, lw=0.8, color="tab:orange")
    a2.set_ylabel("cost")
    a2.set_xlabel("episode")
    a1.set_title(title)
    return _finish(fig, path)


def joint_angles(
    time_s: np.ndarray, angles_rad: np.ndarray, path: Optional[PathLike] = None, legs: Sequence[int] = (0, 2, 4), title: str = "Joint angles"
) -> "Figure":
    """Coxa, femur and tibia angles over time for some legs; ``angles_rad`` is (N, 6, 3)."""
    t = np.asarray(time_s, dtype=np.float64)
    q = np.asarray(angles_rad, dtype=np.float64)
    if q.ndim != 3 or q.shape[1:] != (6, 3) or t.shape != (q.shape[0],):
        raise ValueError(f"need time_s (N,) and angles_rad (N, 6, 3), got {t.shape} and {q.shape}")
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
    for j, (ax, name) in enumerate(zip(axes, ("coxa", "femur", "tibia"))):
        for leg in legs:
            ax.plot(t, q[:, leg, j], label=LEG_NAMES[leg])
        ax.set_ylabel(f"{name} (rad)")
    axes[0].legend(ncol=len(legs))
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(title)
    return _finish(fig, path)


def search_history(history: Mapping[str, Any], path: Optional[PathLike] = None, title: str = "Gait search (CMA-ES)") -> "Figure":
    """Best-so-far objective (cost of transport of a walk that meets the
    speed and has no fall) against generation, each generation's candidates
    as dots and the default parameters' value as a line, from the history of
    :func:`pyhexapod.search.search`. Infeasible and penalised candidates
    (objective >= 10) are left out of the dots."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    gens = history["generations"]
    g = [row["generation"] for row in gens]
    for i, row in enumerate(gens):
        ys = [c["objective"] for c in row["candidates"] if c["objective"] < 10.0]
        label = "candidates (speed met, no fall)" if i == 0 else None
        ax.plot([row["generation"]] * len(ys), ys, ".", color="0.6", ms=5, label=label)
    ax.plot(g, [row["best_so_far"] for row in gens], "-o", color="C0", label="best so far")
    d = history["default"]["objective"]
    if d < 10.0:
        ax.axhline(d, color="C3", ls="--", label=f"default parameters ({d:.3f})")
    ax.set_xlabel("generation")
    ax.set_ylabel("cost of transport")
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    return _finish(fig, path)
