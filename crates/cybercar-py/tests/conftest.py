"""Shared fixtures: the release CLI binary the Python results are compared with."""

import json
import subprocess
from pathlib import Path
from typing import Any, List

import pytest

ROOT = Path(__file__).resolve().parents[3]
CLI = ROOT / "target" / "release" / "cybercar"


def run_cli(*args: str, expect: int = 0) -> subprocess.CompletedProcess:
    """Runs the release `cybercar` binary (scripts/test-all.sh builds it before pytest)."""
    assert CLI.exists(), f"{CLI} is missing: run `cargo build --release -p cybercar-cli` first"
    done = subprocess.run([str(CLI), *args], capture_output=True, text=True, timeout=600)
    assert done.returncode == expect, (done.returncode, done.stderr)
    return done


def cli_json(*args: str) -> Any:
    return json.loads(run_cli(*args).stdout)


@pytest.fixture(scope="session")
def solea_cli() -> Any:
    """`cybercar plan --example solea --json`."""
    return cli_json("plan", "--example", "solea", "--json")


def cli_error(*args: str) -> str:
    """The one-line message of a CLI input error (exit code 2), without `error: `."""
    done = run_cli(*args, expect=2)
    lines: List[str] = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("error: ")
    return lines[0][len("error: ") :]
