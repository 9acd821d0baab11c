"""Bad input raises the right exception, never a crash."""

import numpy as np
import pytest

import pyhexapod as hx


def test_hierarchy():
    for cls in (hx.GaitError, hx.KinematicsError, hx.MazeError, hx.SnnError, hx.SimError, hx.UrdfError):
        assert issubclass(cls, hx.HexapodError) and issubclass(cls, ValueError)
    assert issubclass(hx.KinematicsError, hx.GaitError)
    assert issubclass(hx.UrdfError, hx.SimError)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_inputs(bad):
    e = hx.GaitEngine()
    with pytest.raises(ValueError, match="finite"):
        e.tick(0.01, [bad, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        e.tick(bad, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        hx.RobotGeometry().inverse(np.full((6, 3), bad))
    with pytest.raises(ValueError):
        hx.stimulus_angle_deg([bad, 0.0, 0.0], [1.0, 1.0])
    net_input = np.array([0.0, bad])
    with pytest.raises(ValueError, match="finite"):
        hx.EscapeNetwork(10, hold_s=0.01).predict_batch(net_input)
    w = hx.Walker()
    with pytest.raises(ValueError, match="finite"):
        w.tick([0.05, bad, 0.0])


def test_wrong_shapes():
    e = hx.GaitEngine()
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        e.tick(0.01, [0.0, 0.0])
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        e.run(0.01, np.zeros((10, 4)))
    with pytest.raises(ValueError, match=r"shape \(6, 3\)"):
        hx.RobotGeometry().forward(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="contacts"):
        e.tick(0.01, [0.0, 0.0, 0.0], contacts=[True] * 5)
    with pytest.raises(ValueError, match="offsets_cycles"):
        hx.Gait.custom(0.5, [0.0, 0.5])
    v = hx.VecWalker(2)
    with pytest.raises(ValueError, match=r"shape \(2, 3\)"):
        v.step(np.zeros((3, 3)))


def test_wrong_dtypes():
    e = hx.GaitEngine()
    with pytest.raises(TypeError):
        e.tick(0.01, np.zeros(3, dtype=np.float32))
    with pytest.raises(TypeError):
        e.run(0.01, np.zeros((4, 3), dtype=np.int64))
    with pytest.raises((TypeError, ValueError)):
        e.tick(0.01, ["a", "b", "c"])
    with pytest.raises(TypeError):
        e.tick(0.01, [0.0, 0.0, 0.0], contacts=np.ones(6, dtype=np.float64))
    with pytest.raises(TypeError):
        hx.train(hx.Maze.paper(), seed="x")


def test_out_of_range_is_an_error_not_a_clamp():
    e = hx.GaitEngine()
    with pytest.raises(hx.GaitError, match="speed"):
        e.tick(0.01, [5.0, 0.0, 0.0])
    with pytest.raises(hx.GaitError):
        e.tick(1.0, [0.0, 0.0, 0.0])
    with pytest.raises(hx.MazeError, match="alpha"):
        hx.train(hx.Maze.paper(), alpha=2.0)
    with pytest.raises(hx.SnnError):
        hx.EscapeNetwork(0)
    with pytest.raises(hx.SnnError):
        hx.EscapeNetwork(10, reg=-1.0)
    with pytest.raises(IndexError):
        hx.RobotGeometry().leg(6)
    with pytest.raises(hx.SimError):
        hx.Walker(dt_s=-1.0)


@pytest.mark.parametrize(
    "text",
    ["", "not xml at all", "<robot name='x'></robot>", "<robot name='x'><link name='base_link'/></robot>"],
)
def test_bad_urdf_text(text):
    with pytest.raises(hx.UrdfError):
        hx.Walker(urdf=text)


def test_truncated_urdf(root):
    text = (root / "assets" / "hexapod.urdf").read_text()
    with pytest.raises(hx.UrdfError):
        hx.Walker(urdf=text[: len(text) // 2])
    with pytest.raises(hx.UrdfError, match="lf_femur_joint"):
        hx.Walker(urdf=text.replace("lf_femur_joint", "lf_thigh_joint"))


def test_missing_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        hx.Maze.from_file(tmp_path / "nope.txt")
    with pytest.raises(FileNotFoundError):
        hx.Walker(urdf_path=tmp_path / "nope.urdf")


def test_unreachable_and_malformed_mazes():
    with pytest.raises(hx.MazeError, match="unreachable"):
        hx.Maze("S#.\n##.\n..G\n")
    with pytest.raises(hx.MazeError, match="line 2"):
        hx.Maze("S..\n.x.\n..G\n")
    with pytest.raises(hx.MazeError):
        hx.Maze("S..\n...\n...\n")  # no goal
    with pytest.raises(hx.MazeError):
        hx.Route(hx.Maze.paper(), [(0, 0), (2, 0)])  # not one move
    with pytest.raises(ValueError):
        hx.Maze.paper().transition(0, 0, 7)
    with pytest.raises(ValueError):
        hx.Maze.paper().transition(-1, 0, 0)
