"""bench/bench_learning_levers.py: a smoke run and its bad input (its docs table is checked
with the sensitivity table's, tests/benchmark/test_schedules.py)."""

from __future__ import annotations

import json
from pathlib import Path

from validation_bench import assert_zero_seeds_refused, run_bench


def test_a_smoke_run_writes_every_lever(tmp_path: Path) -> None:
    out = tmp_path / "levers.json"
    proc = run_bench("bench_learning_levers.py", "--seeds", "1", "--poses", "1",
                     "--steps-scale", "0.02", "--jobs", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    assert [r["lever"] for r in doc["rows"]][0] == "the benchmark's setting"
    assert len(doc["rows"]) == 9 and doc["steps"] == 400
    started = doc["rows"][-1]
    assert started["from_best_table"] and not doc["rows"][0]["from_best_table"]
    for agent in ("ql", "fql", "cfql"):
        for row in doc["rows"]:
            (table,) = row[agent]["tables"]
            assert len(table) == 9 and set(table) <= set("012")
            assert all(g >= 0 for g in row[agent]["gaps"][0])
    assert "the benchmark's setting" in proc.stdout


def test_bad_input_exits_2_and_writes_nothing(tmp_path: Path) -> None:
    assert_zero_seeds_refused("bench_learning_levers.py", tmp_path / "levers.json")
