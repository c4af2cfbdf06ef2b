"""bench/bench_traces.py: its trace is the core's QL at lambda 0 bit for bit, credits the
earlier pairs as Q(lambda) does, and its smoke run, bad input and docs table."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from validation_bench import ROOT, assert_zero_seeds_refused, run_bench

from cfql.benchmark import suite
from cfql.benchmark.schedules import SCHEDULES
from cfql.benchmark.train import train
from cfql.learners import QL

sys.path.insert(0, str(ROOT / "bench"))
from bench_traces import Traced  # noqa: E402


def _train(steps: int, wrap=None) -> np.ndarray:  # noqa: ANN001 - the bench's wrapper
    return train("ql", suite.arena(suite.train_name(0)), steps, 7,
                 learner_params=SCHEDULES["tuned"]["ql"], wrap=wrap)["q"]


def test_at_lambda_0_it_is_the_core_s_ql_bit_for_bit() -> None:
    plain = _train(1500)
    assert _train(1500, lambda ql: Traced(ql, 0.0, "peng")).tobytes() == plain.tobytes()
    assert _train(1500, lambda ql: Traced(ql, 0.0, "watkins")).tobytes() == plain.tobytes()
    assert _train(1500, lambda ql: Traced(ql, 0.8, "peng")).tobytes() != plain.tobytes()


@pytest.mark.parametrize("kind", ["peng", "watkins"])
def test_a_reward_is_credited_to_the_pair_before(kind: str) -> None:
    """Far (state 0) then near on the left (state 6), reward 1 on the second step only: the
    core gives the second pair alpha, the trace gives the first alpha * gamma * lambda."""
    traced = Traced(QL(100, 300, seed=3, alpha=0.5, epsilon=0.0), 0.8, kind)
    a0 = traced.act(0, 0)
    traced.learn(0.0, 600, 0)
    a1 = traced.act(600, 0)
    traced.learn(1.0, 0, 600)
    q = traced.q
    assert q[6, a1] == pytest.approx(0.5)
    assert q[0, a0] == pytest.approx(0.5 * 0.875 * 0.8)
    assert np.count_nonzero(q) == 2


def test_watkins_clears_the_trace_after_an_exploratory_action() -> None:
    table = np.zeros((9, 3), dtype=np.float32)
    table[6] = [1.0, 0.0, 0.0]  # Action 0 is state 6's greedy one.
    for kind, credited in (("peng", True), ("watkins", False)):
        ql = QL(100, 300, seed=5, alpha=0.5, epsilon=1.0)
        ql.q = table
        traced = Traced(ql, 0.8, kind)
        a0 = traced.act(0, 0)
        traced.learn(0.0, 600, 0)
        assert traced.act(600, 0) != 0  # The seed's draw: exploratory.
        before = traced.q[0, a0]
        traced.learn(1.0, 0, 600)
        assert (traced.q[0, a0] != before) == credited


def test_a_smoke_run_writes_every_row(tmp_path: Path) -> None:
    out = tmp_path / "traces.json"
    proc = run_bench("bench_traces.py", "--seeds", "1", "--poses", "1", "--steps-scale", "0.02",
                     "--jobs", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    assert [r["lambda"] for r in doc["rows"]] == [0.0, 0.5, 0.8, 0.5, 0.8]
    assert doc["steps"] == 400 and all(len(r["tables"][0]) == 9 for r in doc["rows"])
    assert "one-step QL (the core's)" in proc.stdout


def test_bad_input_exits_2_and_writes_nothing(tmp_path: Path) -> None:
    assert_zero_seeds_refused("bench_traces.py", tmp_path / "traces.json")
    with pytest.raises(ValueError, match="lambda"):
        Traced(QL(), 1.5, "peng")


def test_the_docs_table_is_the_committed_one() -> None:
    doc = json.loads((ROOT / "bench" / "results" / "traces.json").read_text())
    text = (ROOT / "docs" / "learning-benchmark.md").read_text()
    table = doc["best_table"]["table"]
    for r in doc["rows"]:
        held = sum(t == table for t in r["tables"])
        assert (f"| {r['config']} | {r['mean']:.0f} ({r['share_of_best_table']:.2f}), "
                f"{r['min']:.0f}, {r['seeds_below_fail_share']} | {held} |") in text
