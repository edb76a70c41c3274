"""Shared fixtures: the command line the package is compared with."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs `orbitscope ARGS…` (the release binary of this checkout, or $ORBITSCOPE_BIN) and
    returns its stdout parsed as JSON."""
    binary = os.environ.get("ORBITSCOPE_BIN", str(ROOT / "target" / "release" / "orbitscope"))
    if not pathlib.Path(binary).exists():
        pytest.fail(f"the command line is not built: {binary} (cargo build --release)")

    def run(*args):
        out = subprocess.run([binary, *args], capture_output=True, text=True, check=True)
        return json.loads(out.stdout)

    return run
