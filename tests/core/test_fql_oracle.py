"""The C FQL (cfql._core) against the independent float64 oracle on recorded sequences.

Each recorded trace (tests/core/data, see record_traces.py) is replayed open-loop into both
learners with the same seed and exploration: the per-rule choices k_i must be identical at
every step, the global action equal within 1 speed unit (rounding of a float32 vs a float64
sum at a .5 boundary), and the q-table equal within 1e-4 relative (float32 vs float64
accumulation over 1500 updates; measured worst error is printed).
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fql_oracle import OracleFQL  # noqa: E402

from cfql.learners import FQL  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"
TRACES = sorted(DATA.glob("fql_trace_*.csv"))
REL_TOL = 1e-4


def _load(path: Path) -> list[tuple[int, int, int]]:
    with open(path, newline="", encoding="utf-8") as f:
        return [(int(r["ir0"]), int(r["ir1"]), int(r["reward"])) for r in csv.DictReader(f)]


def test_traces_exist_and_reach_obstacles() -> None:
    assert len(TRACES) >= 3
    for path in TRACES:
        rows = _load(path)
        assert len(rows) >= 1000
        assert sum(1 for r in rows if max(r[0], r[1]) > 128) > 50, path


@pytest.mark.parametrize("path", TRACES, ids=lambda p: p.stem)
@pytest.mark.parametrize("epsilon", [0.0, 0.2])
def test_fql_matches_oracle(path: Path, epsilon: float) -> None:
    rows = _load(path)
    agent = FQL(seed=7, epsilon=epsilon)
    oracle = OracleFQL(epsilon=epsilon, seed=7)
    explored = 0
    worst = 0.0
    for step, (ir0, ir1, reward) in enumerate(rows):
        agent.learn(float(reward), ir0, ir1)
        oracle.learn(float(reward), ir0, ir1)
        wheels = agent.act(ir0, ir1)
        k, action = oracle.act(ir0, ir1)
        assert agent.last_choice == [int(v) for v in k], f"step {step}"
        assert np.all(np.abs(np.array(wheels) - action) <= 1.0), f"step {step}"
        explored += int(np.any(k != oracle.greedy_choice()))
        scale = max(1.0, float(np.abs(oracle.q).max()))
        err = float(np.abs(agent.q - oracle.q).max()) / scale
        worst = max(worst, err)
        assert err <= REL_TOL, f"step {step}: q differs by {err:.3g} (relative)"
    print(f"{path.stem} epsilon={epsilon}: worst relative q error {worst:.2e}")
    if epsilon > 0.0:
        assert explored > 50  # The exploration draws were exercised, not only greedy choices.
    assert np.abs(oracle.q).max() > 0.1  # Something was learned.


def test_oracle_membership_matches_c() -> None:
    agent = FQL()
    oracle = OracleFQL()
    for ir in range(0, 1024, 3):
        other = 1023 - ir
        np.testing.assert_allclose(agent.membership(ir), oracle.membership(ir), atol=1e-6)
        np.testing.assert_allclose(agent.firing(ir, other), oracle.firing(ir, other), atol=1e-6)
