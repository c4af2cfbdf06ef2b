"""Sensor faults, the analysis: which learner degrades least (see
:mod:`cfql.experiments.faults.experiment` for the conditions and the rule)."""

from __future__ import annotations

from typing import Any

import numpy as np

#: The reference condition every drop is measured from.
REFERENCE = "noise_x1"


def degradation(results: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Per learner, the mean drop from ``noise_x1`` over the other conditions, and the winner."""
    drops: dict[str, dict[str, float]] = {}
    for agent, per in results.items():
        ref = per["noise_x1"]
        others = [c for c in per if c != REFERENCE]
        if not others:
            continue
        sr = [100.0 * (ref["navigation"]["success_rate"] - per[c]["navigation"]["success_rate"])
              for c in others]
        rw = [ref["avoid"]["accumulated"]["mean"] - per[c]["avoid"]["accumulated"]["mean"]
              for c in others]
        ref_sr = ref["navigation"]["success_rate"]
        kept = [per[c]["navigation"]["success_rate"] for c in others]
        drops[agent] = {
            "success_rate_drop_pp": float(np.mean(sr)),
            "success_rate_relative_drop": (
                float(1.0 - np.mean(kept) / ref_sr) if ref_sr > 0 else None
            ),
            "accumulated_reward_drop": float(np.mean(rw)),
        }
    for agent in drops:
        drops[agent]["reference_success_rate"] = float(
            results[agent]["noise_x1"]["navigation"]["success_rate"]
        )
    eligible = [a for a in drops if drops[a]["reference_success_rate"] > 0]
    if eligible:
        rule = ("smallest relative success-rate drop among the learners that succeed under "
                "default noise")
        least: str | None = min(
            eligible,
            key=lambda a: (drops[a]["success_rate_relative_drop"],
                           drops[a]["accumulated_reward_drop"]),
        )
    elif drops:
        rule = "no learner succeeds under noise_x1: smallest mean OA reward drop"
        least = min(drops, key=lambda a: drops[a]["accumulated_reward_drop"])
    else:
        rule, least = "no conditions besides noise_x1", None
    return {"per_learner": drops, "degrades_least": least, "rule": rule}
