"""Shared helpers: the repository root and the Rust examples' JSON output."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]


def cargo_json(example: str, *args: str) -> Any:
    """Runs a Rust example of the facade (release profile, so the wheel's build is the peer) and parses its JSON."""
    cargo = os.environ.get("CARGO", "cargo")
    proc = subprocess.run(
        [cargo, "run", "-q", "--release", "--example", example, "--", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    if proc.returncode != 0:
        raise AssertionError(f"cargo example {example} failed:\n{proc.stderr}")
    return json.loads(proc.stdout)


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT
