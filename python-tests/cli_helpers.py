"""Helpers of the CLI tests: the release binary, running it, and scenario files derived from the
built-ins. (A module of its own name, not conftest: the bindings' tests have a conftest too.)"""

import json
import os
import subprocess
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = REPO / "crates" / "cybercar-sim" / "scenarios"


def target_dir() -> Path:
    """Cargo's target directory: CARGO_TARGET_DIR if set, else what `cargo metadata` reports
    (a config file may move it too), else the checkout's target/."""
    env = os.environ.get("CARGO_TARGET_DIR")
    if env:
        return Path(env) if Path(env).is_absolute() else REPO / env
    try:
        out = subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--no-deps"],
            cwd=REPO, capture_output=True, text=True, timeout=120, check=True,
        ).stdout
        return Path(json.loads(out)["target_directory"])
    except (OSError, subprocess.SubprocessError, ValueError, KeyError):
        return REPO / "target"


def binary() -> Path:
    """The release cybercar in Cargo's target directory (scripts/test-all.sh builds it first and
    passes it as CYBERCAR_BIN, which overrides)."""
    override = os.environ.get("CYBERCAR_BIN")
    return Path(override) if override else target_dir() / "release" / "cybercar"


def run_cli(exe: Path, *args: str, check: bool = True, timeout: float = 600) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"cybercar {' '.join(args)} exited {proc.returncode}: {proc.stderr}")
    return proc


def derived_scenario(builtin: str, out: Path, **top_level) -> dict:
    """Writes the built-in scenario `builtin` to `out` with top-level keys replaced.

    Returns the scenario as the run will see it (parsed back), so a test knows the period,
    duration and log decimation it asked for, independently of the writer under test."""
    text = (SCENARIOS / f"{builtin}.toml").read_text()
    lines = text.splitlines()
    first_table = next(i for i, l in enumerate(lines) if l.lstrip().startswith("["))
    head = [
        l for l in lines[:first_table]
        if l.split("=", 1)[0].strip() not in top_level
    ]
    new = [f"{k} = {v!r}" if isinstance(v, str) else f"{k} = {v}" for k, v in top_level.items()]
    out.write_text("\n".join(new + head + lines[first_table:]) + "\n")
    return tomllib.loads(out.read_text())
