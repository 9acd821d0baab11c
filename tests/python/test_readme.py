"""The README's Python example runs as written (and says what it claims)."""

import contextlib
import io
import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_example_runs_and_walks_the_maze():
    text = README.read_text()
    section = text.split("## Python in five lines", 1)[1]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block, str(README), "exec"), {})
    lines = out.getvalue().splitlines()
    assert lines[0] == "(500, 6) (500, 6, 3)"
    # The maze walk's result dict: the goal reached along the 16-move route.
    assert "'reached_goal': True" in lines[1]
    assert "'moves': 16" in lines[1]


def test_readme_ray_search_example_runs():
    import pytest

    pytest.importorskip("ray")
    pytest.importorskip("cma")
    text = README.read_text()
    section = text.split("A gait search on Ray", 1)[1]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    out = io.StringIO()
    ns: dict = {}
    with contextlib.redirect_stdout(out):
        exec(compile(block, str(README), "exec"), ns)
    lines = out.getvalue().splitlines()
    assert "'cost_of_transport':" in lines[0]
    h = ns["history"]
    best, default = h["best"], h["default"]
    assert lines[1] == f"{default['objective']} -> {best['objective']}"
    assert best["metrics"]["falls"] == 0 and best["metrics"]["speed_m_s"] > 0.85 * 0.1
    # The search found a cheaper walk than the default's.
    assert best["objective"] < default["objective"] and best["generation"] is not None
    import ray

    assert not ray.is_initialized()  # the with block shut its Ray down
