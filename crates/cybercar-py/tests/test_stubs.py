"""The type stub of the extension module matches the module as built; the package type-checks."""

import subprocess
import sys
from pathlib import Path
from typing import List


def mypy(tmp_path: Path, args: List[str]) -> subprocess.CompletedProcess:
    # Run in a temporary directory: mypy's cache goes there, not into the checkout, and the
    # installed package is checked, not a source tree that happens to be in the working directory.
    return subprocess.run(
        [sys.executable, "-m", *args], capture_output=True, text=True, cwd=tmp_path
    )


def test_stub_matches_module(tmp_path: Path) -> None:
    done = mypy(tmp_path, ["mypy.stubtest", "cybercar._cybercar"])
    assert done.returncode == 0, done.stdout + done.stderr


def test_package_type_checks_strictly(tmp_path: Path) -> None:
    done = mypy(tmp_path, ["mypy", "--strict", "-p", "cybercar"])
    assert done.returncode == 0, done.stdout + done.stderr
