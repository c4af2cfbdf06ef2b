"""Helpers of the benchmark tests (tests/bench): paths, the skip marker, make."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "bench"

needs_avr = pytest.mark.skipif(
    shutil.which("avr-gcc") is None or not Path("/usr/include/simavr/sim_avr.h").exists(),
    reason="needs gcc-avr, avr-libc and libsimavr-dev (scripts/setup.sh installs them)",
)


def make(build: Path, *targets: str, **variables: str) -> None:
    """Run bench/Makefile into ``build``; fail the test with make's output on error."""
    cmd = ["make", "-s", "-C", str(BENCH), f"BUILD={build}"]
    cmd += [f"{k}={v}" for k, v in variables.items()] + list(targets)
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


