"""Shared pieces of the Python tests: warnings are errors, and the `pongsearch` binary."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def pongsearch_bin() -> str:
    """The `pongsearch` command-line binary of this checkout (built when missing)."""
    given = os.environ.get("PONGSEARCH_BIN")
    if given:
        return given
    for profile in ("debug", "release"):
        path = REPO / "target" / profile / "pongsearch"
        if path.exists():
            return str(path)
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("no pongsearch binary and no cargo to build one")
    subprocess.run([cargo, "build", "-p", "pong-cli"], cwd=REPO, check=True)
    return str(REPO / "target" / "debug" / "pongsearch")
