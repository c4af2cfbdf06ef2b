"""The integer-only proof (core/scripts/avr_check.py) passes on the core and fails on a
deliberate violation; skipped where the AVR toolchain is not installed."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "core" / "scripts" / "avr_check.py"

pytestmark = pytest.mark.skipif(shutil.which("avr-gcc") is None, reason="avr-gcc not installed")


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)


def test_core_is_integer_only_and_small() -> None:
    proc = _run("--only", "cfql", "--only", "cfql_robot", "--only", "cql")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count("flagged=True") == 5
    assert "cfql_cfql_t=64" in proc.stdout


def test_a_violating_group_fails() -> None:
    # A group whose code multiplies at run time must make the script fail.
    proc = _run("--only", "bad", "--group", "bad:core/scripts/avr/bad_mul.c:core/src/rewards.c")
    assert proc.returncode == 1
    assert "VIOLATION: libgcc/float routine __mulhi3" in proc.stdout
    assert proc.stdout.count("__udivmodhi4") >= 3  # Self-test twice, and this group.
