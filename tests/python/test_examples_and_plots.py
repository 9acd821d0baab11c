"""The plots write files; the Python examples run."""

import subprocess
import sys

import numpy as np
import pytest

import pyhexapod as hx
from conftest import ROOT

plot = pytest.importorskip("pyhexapod.plot")


_MAGIC = {".png": b"\x89PNG\r\n\x1a\n", ".pdf": b"%PDF-", ".svg": b"<svg"}


def _is_image(path):
    """A picture of its format with something drawn in it (not one flat colour)."""
    if not path.exists():
        return False
    data = path.read_bytes()
    magic = _MAGIC[path.suffix]
    head = data[:200].lstrip()
    if not (head.startswith(magic) or (path.suffix == ".svg" and b"<svg" in head)):
        return False
    if path.suffix == ".png":
        import matplotlib.image

        pixels = matplotlib.image.imread(path)
        return bool(np.ptp(pixels[..., :3]) > 0.5)
    if path.suffix == ".svg":
        return data.count(b"<path") + data.count(b"<polyline") + data.count(b"<line") >= 3
    return len(data) > 2000


def test_plots_write_files(tmp_path):
    engine = hx.GaitEngine("wave")
    rec = engine.run(0.01, np.tile([0.05, 0.0, 0.0], (300, 1)))
    plot.gait_diagram(rec["stance"], 0.01, tmp_path / "gait.png")
    plot.joint_angles(np.arange(300) * 0.01, rec["joint_angles_rad"], tmp_path / "joints.svg")
    maze = hx.Maze.paper()
    t = hx.train(maze, seed=3, episodes=300)
    plot.maze_route(maze, t.best_route, tmp_path / "maze.png")
    plot.learning_curves(t, tmp_path / "curves.pdf")
    r = hx.run_kinematic_escape([0.0, -0.3], [0.0, 0.0, 0.0])
    plot.escape_trajectory(r, tmp_path / "escape.png")
    for name in ("gait.png", "joints.svg", "maze.png", "curves.pdf", "escape.png"):
        assert _is_image(tmp_path / name), name


def test_plot_inputs_are_checked(tmp_path):
    with pytest.raises(ValueError):
        plot.gait_diagram(np.zeros((10, 5), dtype=bool), 0.01)
    with pytest.raises(ValueError):
        plot.joint_angles(np.zeros(3), np.zeros((3, 6, 2)))


@pytest.mark.parametrize(
    "script, args, outputs",
    [
        ("walk_and_gaits.py", ["--seconds", "1"], ["gait_diagram.png", "joint_angles.png"]),
        ("maze.py", ["--seed", "3"], ["maze_route.png", "learning_curves.png"]),
        ("escape.py", ["--neurons", "50"], ["escape_trajectory.png"]),
        ("gym_walk.py", [], []),
        # The escape network on both Nengo simulators (the script asserts
        # equal probe data), with SciPy (BsrDotInc) and without.
        ("escape_nengo.py", ["--neurons", "50", "--hold", "0.05", "--repeats", "1"],
         ["escape_nengo.png"]),
        ("escape_nengo.py",
         ["--neurons", "50", "--hold", "0.05", "--repeats", "1", "--without-scipy"], []),
        # Populations split over two threads (the script asserts the same
        # probe data as on one thread and as Nengo's).
        ("escape_nengo.py",
         ["--neurons", "2100", "--hold", "0.01", "--repeats", "1", "--threads", "2"], []),
    ],
)
def test_examples_run(tmp_path, script, args, outputs):
    cmd = [sys.executable, str(ROOT / "examples" / "python" / script), *args]
    if outputs:
        cmd += ["--out", str(tmp_path)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip()
    for name in outputs:
        assert _is_image(tmp_path / name), name
