"""Shared fixtures: the release CLI binary the Python results are compared with."""

import json
import os
import subprocess
from pathlib import Path
from typing import Any, List

import pytest

ROOT = Path(__file__).resolve().parents[3]


def _cli() -> Path:
    """The release binary: CYBERCAR_BIN (scripts/test-all.sh sets it), else the release build in
    CARGO_TARGET_DIR or the target directory `cargo metadata` reports."""
    if os.environ.get("CYBERCAR_BIN"):
        return Path(os.environ["CYBERCAR_BIN"])
    env = os.environ.get("CARGO_TARGET_DIR")
    if env:
        target = Path(env) if Path(env).is_absolute() else ROOT / env
    else:
        try:
            out = subprocess.run(
                ["cargo", "metadata", "--format-version", "1", "--no-deps"],
                cwd=ROOT, capture_output=True, text=True, timeout=120, check=True,
            ).stdout
            target = Path(json.loads(out)["target_directory"])
        except (OSError, subprocess.SubprocessError, ValueError, KeyError):
            target = ROOT / "target"
    return target / "release" / "cybercar"


CLI = _cli()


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
