"""The hand-written stub matches the native module (mypy.stubtest)."""

import subprocess
import sys


def test_stub_matches_module():
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "pyhexapod._pyhexapod"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_package_is_typed():
    import pyhexapod

    from pathlib import Path

    pkg = Path(pyhexapod.__file__).parent
    assert (pkg / "py.typed").exists() and (pkg / "_pyhexapod.pyi").exists()
