"""Bio-inspired hexapod locomotion from Python.

The native module :mod:`pyhexapod._pyhexapod` (Rust, pyo3) holds everything;
this package re-exports it, registers the Gymnasium environments on import
(``pyhexapod/HexapodWalk-v0``, ``pyhexapod/HexapodMaze-v0``) and offers plots
in :mod:`pyhexapod.plot` (``pip install pyhexapod[plot]``).

Conventions: body frame x forward, y left, z up; legs in the paper's order
LH, RH, LM, RM, LF, RF (index 0..5 of every array of 6); joint angles in
radians, per leg coxa, femur, tibia. Bulk data goes in and out as numpy
arrays (float64). Every error is a :class:`HexapodError` (a ``ValueError``)
or one of its subclasses; wrong dtypes are ``TypeError``.
"""

from ._pyhexapod import (
    LEG_NAMES,
    OBS_LEN,
    Coordinator,
    EscapeNetwork,
    Gait,
    GaitEngine,
    GaitError,
    HexapodError,
    KinematicsError,
    LegGeometry,
    Maze,
    MazeError,
    RobotGeometry,
    Route,
    SimError,
    SnnError,
    Training,
    UrdfError,
    VecWalker,
    Walker,
    benchmark_strikes,
    heading_after_turn_rad,
    run_kinematic_escape,
    stability_margin_m,
    stimulus_angle_deg,
    table2,
    table2_row_order,
    train,
    wrap_deg,
)

__all__ = [
    "LEG_NAMES",
    "OBS_LEN",
    "Coordinator",
    "EscapeNetwork",
    "Gait",
    "GaitEngine",
    "GaitError",
    "HexapodError",
    "KinematicsError",
    "LegGeometry",
    "Maze",
    "MazeError",
    "RobotGeometry",
    "Route",
    "SimError",
    "SnnError",
    "Training",
    "UrdfError",
    "VecWalker",
    "Walker",
    "benchmark_strikes",
    "heading_after_turn_rad",
    "run_kinematic_escape",
    "stability_margin_m",
    "stimulus_angle_deg",
    "table2",
    "table2_row_order",
    "train",
    "wrap_deg",
]

__version__ = "0.1.0"

from . import envs as envs  # noqa: E402  (registers the environments)

envs.register()
