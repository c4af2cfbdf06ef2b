"""bench/check_mcu.py finds every changed MCU figure, and passes on the committed results."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest
from benchtest_util import BENCH, needs_avr

sys.path.insert(0, str(BENCH))
import check_mcu  # noqa: E402
import run_bench  # noqa: E402

COMMITTED = BENCH / "results" / "mcu.json"


def sample() -> dict:
    """A small mcu.json-shaped dict."""
    row = {"cycles_per_step_median": 800, "cycles_per_step_max": 1500, "flash_bytes": 2000,
           "ram_bytes": 80, "state_bytes": 60, "fits": True, "stack_peak_bytes": 40}
    return {"bench": {"trace_sha256": "ab"}, "atmega328p": {"cfql": dict(row)},
            "attiny85": {"cfql": dict(row)}}


def test_identical_results_have_no_difference() -> None:
    assert check_mcu.compare(sample(), sample()) == []


@pytest.mark.parametrize("key", run_bench.CHECKED_KEYS)
def test_each_checked_figure_is_compared(key: str) -> None:
    new = sample()
    new["attiny85"]["cfql"][key] += 1
    diffs = check_mcu.compare(sample(), new)
    assert len(diffs) == 1
    assert diffs[0].startswith(f"attiny85.cfql.{key}: ")
    assert "->" in diffs[0]


def test_uncompared_figures_may_change() -> None:
    # The stack depth is informative (it can only err low), so it is not a CI figure.
    new = sample()
    new["atmega328p"]["cfql"]["stack_peak_bytes"] = 99
    assert check_mcu.compare(sample(), new) == []


def test_missing_rows_and_trace_changes_are_differences() -> None:
    new = sample()
    del new["atmega328p"]["cfql"]
    new["atmega328p"]["fql"] = dict(sample()["atmega328p"]["cfql"])
    new["bench"]["trace_sha256"] = "cd"
    diffs = check_mcu.compare(sample(), new)
    assert any(d.startswith("bench.trace_sha256") for d in diffs)
    assert "atmega328p.cfql: in the committed results, not measured now" in diffs
    assert "atmega328p.fql: measured now, not in the committed results" in diffs


@needs_avr
@pytest.mark.skipif(not COMMITTED.exists(), reason="bench/results/mcu.json not committed yet")
def test_check_passes_on_committed_and_fails_on_a_changed_figure(tmp_path: Path) -> None:
    # End to end: the real benchmark re-run must match the committed figures exactly, and a
    # copy with one cycle count changed by a single cycle must fail with that figure named.
    ok = subprocess.run([sys.executable, str(BENCH / "check_mcu.py")], capture_output=True,
                        text=True)
    assert ok.returncode == 0, ok.stderr
    expected = json.loads(COMMITTED.read_text())
    changed = copy.deepcopy(expected)
    changed["atmega328p"]["cfql"]["cycles_per_step_median"] -= 1
    path = tmp_path / "mcu.json"
    path.write_text(json.dumps(changed))
    bad = subprocess.run([sys.executable, str(BENCH / "check_mcu.py"), "--expected", str(path)],
                         capture_output=True, text=True)
    assert bad.returncode == 1
    assert "atmega328p.cfql.cycles_per_step_median" in bad.stderr


def test_unreadable_expected_file_exits_2(tmp_path: Path) -> None:
    bad = tmp_path / "mcu.json"
    bad.write_text("{not json")
    proc = subprocess.run([sys.executable, str(BENCH / "check_mcu.py"), "--expected", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert str(bad) in proc.stderr
