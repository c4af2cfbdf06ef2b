"""CFQL vs FQL greedy agreement (tests/core/agreement.py), with floors below the measured
figures so a regression of the integer design shows up; the figures themselves are printed by
``python3 tests/core/agreement.py`` and quoted in docs/algorithms.md."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from agreement import measure  # noqa: E402


def test_same_stream_agreement() -> None:
    # 5 seeds, FQL breaking greedy ties at random (CFQL by lowest index): measured 87.7 %
    # (grid) / 88.8 % (trained points) for the turning direction, 96.0 % for the rule's greedy
    # action on trained points, 3640 trained points. (Before FQL's random tie-breaking:
    # 98.3 % / 97.0 %, because both learners then walked the same lowest-index choices.)
    r = measure(seeds=5, steps=3000, replay=True)
    print(r)
    assert r.trained_points > 3000
    assert r.turn_trained >= 0.85
    assert r.rule_trained >= 0.90
    assert r.turn_all >= 0.85


def test_online_spin_learns_as_well_as_fql() -> None:
    # 20 seeds online: measured medians FQL 2886, CFQL (spin=1) 2890 of at most 3000.
    r = measure(seeds=20, steps=3000, spin=1)
    print(r)
    assert r.fql_accumulated > 1000
    assert r.cfql_accumulated >= 0.95 * r.fql_accumulated
