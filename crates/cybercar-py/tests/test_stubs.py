"""The type stub of the extension module matches the module as built."""

import subprocess
import sys


def test_stub_matches_module() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "cybercar._cybercar"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_package_type_checks_strictly() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "-p", "cybercar"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
