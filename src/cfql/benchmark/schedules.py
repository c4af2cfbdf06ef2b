"""Exploration and learning-rate schedules of the three learners, as the benchmark trains them.

A schedule is a set of the C learners' own parameters (their ``decay_*`` fields, cfql/ql.h,
cfql/fql.h, cfql/cfql.h): every ``decay_period``-th update, epsilon halves down to a floor and
the learning rate halves down to a floor, in QL and FQL in floats and in CFQL with shifts (the
rate 2^-alpha_shift grows by one shift, epsilon /256 shifts right by one).

- ``constant``: the paper's setting, epsilon and the learning rate fixed (the learners'
  defaults).
- ``decay``: the same powers of two in all three learners, so CFQL stays FQL in integers.
- ``tuned``: the benchmark's default. For each learner, the row of the sensitivity table
  (``bench/bench_schedules.py``, validation arenas, the benchmark's budget) with the highest
  mean score: :data:`TUNED`. It is chosen on the validation arenas, never on the test arenas;
  with 6 seeds per row the choice is noisy, and the test arenas show what it is worth.

:func:`learner_params` scales a schedule's initial rate and epsilon by powers of two, for the
sensitivity table.
"""

from __future__ import annotations

from typing import Any

#: Named schedules: learner -> its parameter overrides (C field names).
SCHEDULES: dict[str, dict[str, dict[str, Any]]] = {
    "constant": {"ql": {}, "fql": {}, "cfql": {}},
    "decay": {
        # Explore with 0.2 at first, halving every 2500 updates to about 0.012 (after 10 000
        # updates); the rate halves with it down to 1/8 of its default.
        "ql": {"epsilon": 0.2, "epsilon_min": 0.012, "decay_period": 2500,
               "alpha_min": 0.25 / 8},
        "fql": {"epsilon": 0.2, "epsilon_min": 0.012, "decay_period": 2500,
                "beta_min": 0.125 / 8},
        "cfql": {"epsilon": 51, "epsilon_min": 3, "decay_period": 2500, "alpha_shift_max": 6},
    },
}
#: The schedule the benchmark study and ``cfql learn`` train with unless told otherwise.
DEFAULT_SCHEDULE = "tuned"
#: The learners' default initial rate and epsilon (cfql/*.h), for the scaled variants.
_RATE = {"ql": ("alpha", 0.25), "fql": ("beta", 0.125), "cfql": ("alpha_shift", 3)}
_EPSILON = {"ql": 0.05, "fql": 0.05, "cfql": 13}


def learner_params(agent: str, schedule: str = DEFAULT_SCHEDULE, rate_shift: int = 0,
                   epsilon_shift: int = 0) -> dict[str, Any]:
    """The parameter overrides of ``agent`` under ``schedule``, with the initial learning rate
    and epsilon multiplied by ``2**rate_shift`` and ``2**epsilon_shift`` (floors unchanged).

    Raises:
        ValueError: An unknown learner or schedule, or a scaled value out of its range.
    """
    if schedule not in SCHEDULES:
        raise ValueError(f"schedule must be one of {', '.join(SCHEDULES)} (got {schedule!r})")
    if agent not in _RATE:
        raise ValueError(f"agent must be one of {', '.join(_RATE)} (got {agent!r})")
    out = dict(SCHEDULES[schedule][agent])
    name, rate = _RATE[agent]
    rate = out.get(name, rate)
    epsilon = out.get("epsilon", _EPSILON[agent])
    if agent == "cfql":
        out[name] = rate - rate_shift
        out["epsilon"] = min(255, epsilon << epsilon_shift if epsilon_shift >= 0
                             else epsilon >> -epsilon_shift)
        if not 0 <= out[name] <= 15:
            raise ValueError(f"cfql alpha_shift {out[name]} is out of 0..15")
    else:
        out[name] = rate * 2.0 ** rate_shift
        out["epsilon"] = min(1.0, epsilon * 2.0 ** epsilon_shift)
        if not 0 < out[name] <= 1:
            raise ValueError(f"{agent} {name} {out[name]} is out of (0, 1]")
    if rate_shift == 0 and epsilon_shift == 0 and not SCHEDULES[schedule][agent]:
        return {}  # The learner's own defaults, unchanged.
    return out


#: The ``tuned`` schedule: learner -> (schedule, rate shift, epsilon shift), the best row of
#: the sensitivity table at the benchmark's budget (bench/results/schedules.json; a test checks
#: that this is its pick).
TUNED: dict[str, tuple[str, int, int]] = {
    "ql": ("decay", -1, 0),
    "fql": ("decay", 0, 1),
    "cfql": ("decay", -1, 0),
}
SCHEDULES["tuned"] = {a: learner_params(a, *pick) for a, pick in TUNED.items()}
