"""Running the bench scripts that score on the validation arenas (bench/bench_schedules.py and
the scripts built on its options) from their tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run_bench(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    """``python bench/SCRIPT ARGS...`` from the repository root."""
    return subprocess.run([sys.executable, str(ROOT / "bench" / script), *args],
                          capture_output=True, text=True, cwd=ROOT, timeout=600)


def assert_zero_seeds_refused(script: str, out: Path) -> None:
    """``--seeds 0`` exits 2 with one line naming ``--seeds`` and writes nothing at ``out``."""
    proc = run_bench(script, "--seeds", "0", "--out", str(out))
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "--seeds" in proc.stderr
    assert not out.exists()
