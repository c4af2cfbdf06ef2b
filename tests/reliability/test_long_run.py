"""Long run: 10^6 batched navigation steps with stable memory (``bench/long_run.py``)."""

from __future__ import annotations

import importlib.util
from types import ModuleType

import pytest
from tests.reliability.conftest import REPO


def _long_run_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("long_run", REPO / "bench" / "long_run.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_short_run_restarts_arrived_robots_and_reports_memory() -> None:
    res = _long_run_module().long_run(steps=30_000, robots=8, agent="fql", seed=0)
    assert res["robot_steps"] == 240_000
    assert res["illegal_steps"] == 0 and res["q_finite"]
    # The FQL robots reach the light in this budget, so the restart path runs too.
    assert res["goal_arrivals"] > 0
    assert 0 < res["rss_start_mib"] <= res["rss_end_mib"] + 64
    assert [s for s, _ in res["rss_samples"]][0] == 0


@pytest.mark.slow
@pytest.mark.parametrize("agent", ["cfql"])
def test_one_million_steps_with_stable_memory(agent: str) -> None:
    res = _long_run_module().long_run(steps=1_000_000, robots=8, agent=agent, seed=0)
    print(
        f"\nlong run {agent}: RSS start {res['rss_start_mib']} MiB, after warm-up "
        f"{res['rss_after_warmup_mib']} MiB, end {res['rss_end_mib']} MiB, "
        f"{res['robot_steps_per_s']:.0f} robot-steps/s"
    )
    assert res["steps"] == 1_000_000
    assert res["illegal_steps"] == 0 and res["q_finite"]
    # Stable memory: after the warm-up the process may not grow by more than 2 MiB over 10^6
    # steps (a leak of one 16-byte object per step would add 15 MiB).
    assert res["rss_growth_after_warmup_mib"] <= 2.0
