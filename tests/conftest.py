"""Shared helpers for the tests: run the command line as a user would."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args: str, check: bool = False, timeout: float = 600) -> subprocess.CompletedProcess:
    """Runs `python -m beaconswarm ARGS` and returns the finished process."""
    proc = subprocess.run(
        [sys.executable, "-m", "beaconswarm", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=ROOT,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"exit {proc.returncode}: {proc.stderr}")
    return proc


@pytest.fixture
def cli():
    """The command line as a function."""
    return run_cli
