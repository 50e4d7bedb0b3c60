"""The fixture of the CLI tests: the release binary, which must exist."""

from pathlib import Path

import pytest

from cli_helpers import binary


@pytest.fixture(scope="session")
def cybercar_bin() -> Path:
    exe = binary()
    if not exe.is_file():
        pytest.fail(f"{exe} is missing: run `cargo build --release -p cybercar-cli` first")
    return exe
