#!/usr/bin/env python3
"""CI check: re-run the MCU benchmark and compare it with the committed ``bench/results/mcu.json``.

    python3 bench/check_mcu.py [--expected FILE] [--trace FILE]

The MCU benchmark is deterministic (emulated cycles, fixed compiler), so every figure in
``run_bench.CHECKED_KEYS`` (cycles per step median and max, flash, RAM, state size) of every
MCU and step must be identical, as must the trace's checksum and whether each image fits.
Exit status: 0 when all figures agree, 1 on any difference (each printed on one line, old ->
new), 2 when the expected file is missing or unreadable. After a deliberate change, refresh
the committed figures with ``python3 bench/run_bench.py`` and commit them with the change.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import run_bench  # noqa: E402


def compare(expected: dict[str, Any], measured: dict[str, Any]) -> list[str]:
    """Every difference between two ``mcu.json`` contents, one line each ("" when equal)."""
    diffs = []
    old_sha = expected.get("bench", {}).get("trace_sha256")
    new_sha = measured.get("bench", {}).get("trace_sha256")
    if old_sha != new_sha:
        diffs.append(f"bench.trace_sha256: {old_sha} -> {new_sha} (the trace changed)")
    for mcu in run_bench.MCUS:
        old_rows, new_rows = expected.get(mcu, {}), measured.get(mcu, {})
        for name in sorted(set(old_rows) | set(new_rows)):
            if name not in new_rows:
                diffs.append(f"{mcu}.{name}: in the committed results, not measured now")
                continue
            if name not in old_rows:
                diffs.append(f"{mcu}.{name}: measured now, not in the committed results")
                continue
            old, new = old_rows[name], new_rows[name]
            for key in ("fits", *run_bench.CHECKED_KEYS):
                if old.get(key) != new.get(key):
                    diffs.append(f"{mcu}.{name}.{key}: {old.get(key)} -> {new.get(key)}")
    return diffs


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--expected", type=Path, default=run_bench.RESULTS / "mcu.json")
    ap.add_argument("--trace", type=Path, default=run_bench.DEFAULT_TRACE)
    args = ap.parse_args(argv)
    try:
        expected = json.loads(args.expected.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        print(f"check_mcu: {args.expected}: cannot read the expected results ({exc})",
              file=sys.stderr)
        return 2
    try:
        measured = run_bench.mcu_bench(args.trace.resolve())
    except run_bench.BenchError as exc:
        print(f"check_mcu: {exc}", file=sys.stderr)
        return 1
    diffs = compare(expected, measured)
    for line in diffs:
        print(f"check_mcu: {line}", file=sys.stderr)
    if diffs:
        print(f"check_mcu: {len(diffs)} figure(s) differ from {args.expected}; if the change is "
              "deliberate, run python3 bench/run_bench.py and commit the new figures",
              file=sys.stderr)
        return 1
    n = sum(len(measured[m]) for m in run_bench.MCUS)
    print(f"check_mcu: all {n} MCU rows match {args.expected}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
