"""Target checks and median-seed choice on hand-made summaries."""

from __future__ import annotations

from cfql.experiments.metrics import median_index, targets


def _agent(avoid: float, all_starts: float, ratio: float | None, length: float | None,
           turning: float | None) -> dict:
    def med(v: float | None) -> dict | None:
        return None if v is None else {"median": v}

    return {
        "avoid": {"accumulated_paper_scale": {"median": avoid}},
        "navigation": {"all_starts_success_rate": all_starts, "path_length_ratio": med(ratio),
                       "path_length_m_reached": med(length), "turning_rad_reached": med(turning)},
    }


def _by_name(ts: list[dict]) -> dict[str, bool]:
    return {t["name"]: t["met"] for t in ts}


def test_targets_met_and_missed() -> None:
    agents = {
        "fql": _agent(650, 1.0, 1.2, 1.0, 10.0),
        "cfql": _agent(630, 0.95, 1.4, 1.1, 11.0),
        "ql": _agent(200, 0.5, 2.0, 1.5, 20.0),
        "random": {"avoid": {"accumulated_paper_scale": {"median": -300.0}}},
    }
    met = _by_name(targets(agents))
    assert all(met.values()), met
    agents["cfql"] = _agent(610, 0.9, 1.6, 1.6, 25.0)  # 610 < 0.95 * 650 = 617.5
    met = _by_name(targets(agents))
    # The paper's OA reward is no target (a constant pivot passes any threshold on it).
    assert not any("accumulated OA reward" in name for name in met)
    assert not met["CFQL seeds reaching the target from all 3 starts"]
    assert not met["CFQL median path length / optimum (reached runs)"]
    assert not met["median path length (reached runs): CFQL <= QL"]
    assert met["median path length (reached runs): FQL <= CFQL"]
    # A missing value (no run reached) is never a met target.
    agents["cfql"] = _agent(640, 0.0, None, None, None)
    met = _by_name(targets(agents))
    assert not met["median turning (reached runs): FQL <= CFQL"]


def test_median_index_picks_the_lower_median_and_breaks_ties_by_index() -> None:
    assert median_index([5.0, 1.0, 3.0], [0, 1, 2]) == 2
    assert median_index([1.0, 2.0, 3.0, 4.0], [0, 1, 2, 3]) == 1
    assert median_index([7.0, 7.0, 7.0], [4, 2, 9]) == 4
