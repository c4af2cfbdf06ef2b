"""Why the learners' seeds scatter: the levers tried beside the schedule, and the tables learned.

The sensitivity table (``bench/bench_schedules.py``) varies the schedule, the learning rate,
epsilon and the budget. This bench starts from the benchmark's setting (the ``tuned`` schedule,
20 000 steps, episodes of 500 steps in one training arena per seed index, discount 7/8) and
changes one other factor at a time:

- the discount (1/2, 3/4, 15/16; CFQL's ``gamma_shift`` 1, 2, 4);
- the episode length (100 and 2000 steps instead of 500);
- the training arenas: each episode in the next of 4 or of all 20 training arenas of the study
  (the arenas the best table is searched on) instead of the seed index's own;
- the start: the learner's initial table with the best table's action ahead by 1/8 of a reward
  unit in every state (CFQL: 256, its image of that), which asks whether the best table is a
  point the learning rule stays at.

Every run trains once per seed index i (the study's training seed) and scores its frozen greedy
policy on the *validation* arenas, on the poses of seed index i, as ``bench_schedules.py`` does;
the best table (the study's quick search) is scored on the same poses. For the benchmark's
setting it also prints each seed's greedy table (QL: its table; FQL and CFQL: the greedy action
of each rule) beside the best table, and the gap between each state's two best q values.

    python3 bench/bench_learning_levers.py                # 12 seeds, 10 poses (about 5 min)
    python3 bench/bench_learning_levers.py --seeds 2 --poses 2 --steps-scale 0.05   # smoke

Writes ``bench/results/levers.json`` (``--out``) and prints the tables as markdown.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from bench_schedules import (
    AGENTS,
    best_table_score,
    cell,
    learner_summary,
    validation_args,
    validation_score,
)
from cfql.benchmark import TRAIN_STEPS
from cfql.benchmark.schedules import SCHEDULES
from cfql.benchmark.study import FAIL_SHARE, BenchConfig, search_result, train_seed
from cfql.fileio import atomic_write_json

#: (label, discount shift or None, episode steps, training arenas per run or 0 for the seed's
#: own, start at the best table). A discount shift k is 1 - 2^-k (CFQL's gamma_shift; 3 is the
#: learners' 7/8).
LEVERS = (
    ("the benchmark's setting", None, 500, 0, False),
    ("discount 1/2", 1, 500, 0, False),
    ("discount 3/4", 2, 500, 0, False),
    ("discount 15/16", 4, 500, 0, False),
    ("episodes of 100 steps", None, 100, 0, False),
    ("episodes of 2000 steps", None, 2000, 0, False),
    ("4 training arenas", None, 500, 4, False),
    ("20 training arenas", None, 500, 20, False),
    ("started at the best table", None, 500, 0, True),
)
#: The best table's lead in a started table: 1/8 of a reward unit (QL, FQL), CFQL's image of it.
LEAD = {"ql": 0.125, "fql": 0.125, "cfql": 256}


def _params(agent: str, gamma_shift: int | None) -> dict[str, Any]:
    params = dict(SCHEDULES["tuned"][agent])
    if gamma_shift is not None:
        if agent == "cfql":
            params["gamma_shift"] = gamma_shift
        else:
            params["gamma"] = 1.0 - 2.0 ** -gamma_shift
    return params


def _start(agent: str, params: dict[str, Any], best: list[int]) -> np.ndarray:
    """The learner's initial table with the best table's action ahead by :data:`LEAD`."""
    from cfql.benchmark.train import new_learner

    q = np.array(new_learner(agent, "progress", 0, **params).q)
    q[np.arange(len(best)), best] += LEAD[agent]
    return q


def _run(job: tuple[Any, ...]) -> tuple[float, list[list[float]]]:
    """One training run scored on the validation arenas, and its q table."""
    from cfql.benchmark import suite
    from cfql.benchmark.policies import GreedyPolicy
    from cfql.benchmark.train import train

    agent, gamma_shift, episode, n_arenas, best, steps, seed_index, poses = job
    names = ([suite.train_name((seed_index + k) % 20) for k in range(n_arenas)] if n_arenas
             else [suite.train_name(seed_index)])
    params = _params(agent, gamma_shift)
    run = train(agent, [suite.arena(n) for n in names], steps,
                train_seed(agent, "fig8", seed_index), episode_steps=episode,
                learner_params=params, q0=_start(agent, params, best) if best else None)
    score = validation_score(GreedyPolicy(agent, run["q"]), seed_index, poses)
    return score, np.asarray(run["q"], dtype=float).tolist()


def _table_str(actions: Any) -> str:
    return "".join(str(int(a)) for a in actions)


def _table(q: list[list[float]]) -> str:
    return _table_str(np.argmax(np.asarray(q), axis=1))


def _gaps(agent: str, q: list[list[float]]) -> list[float]:
    """Each state's gap between its two best q values, in reward units of the QL / FQL scale
    (CFQL's q values are its levels, twice that scale's units, times 2^CFQL_Q_SHIFT)."""
    from cfql._core import lib

    s = np.sort(np.asarray(q), axis=1)
    unit = 2.0 ** (int(lib.CFQL_Q_SHIFT) + 1) if agent == "cfql" else 1.0
    return [float(g) for g in (s[:, -1] - s[:, -2]) / unit]


def main(argv: list[str] | None = None) -> int:
    args = validation_args(argv, __doc__, "bench_learning_levers", 12,
                           "bench/results/levers.json", max_seeds=20)
    if args is None:
        return 2
    best_result = search_result("best-table", BenchConfig(search="quick"))
    t0 = time.perf_counter()
    steps = max(1, round(TRAIN_STEPS * args.steps_scale))
    table = [int(x) for x in best_result["best"]]
    jobs = [(a, g, e, n, table if b else None, steps, i, args.poses)
            for _, g, e, n, b in LEVERS for a in AGENTS for i in range(args.seeds)]
    with ProcessPoolExecutor(args.jobs) as pool:
        best = list(pool.map(best_table_score, [(i, args.poses) for i in range(args.seeds)]))
        runs = list(pool.map(_run, jobs))
    ref = float(np.mean(best))
    rows, k = [], 0
    for label, gamma_shift, episode, n_arenas, from_best in LEVERS:
        row: dict[str, Any] = {"lever": label, "gamma_shift": gamma_shift,
                               "episode_steps": episode, "training_arenas": n_arenas or 1,
                               "from_best_table": from_best}
        for a in AGENTS:
            q = [r[1] for r in runs[k:k + args.seeds]]
            row[a] = {**learner_summary([r[0] for r in runs[k:k + args.seeds]], best, ref),
                      "tables": [_table(x) for x in q], "gaps": [_gaps(a, x) for x in q]}
            k += args.seeds
        rows.append(row)
    out = {"command": "python3 bench/bench_learning_levers.py" + "".join(
               f" {x}" for x in (argv if argv is not None else sys.argv[1:])),
           "seeds": args.seeds, "poses": args.poses, "arenas": "validation", "steps": steps,
           "best_table": {"scores": best, "mean": ref, "table": _table_str(table)},
           "fail_share": FAIL_SHARE, "rows": rows, "seconds": round(time.perf_counter() - t0, 1)}
    atomic_write_json(args.out, out)
    print(f"best table {out['best_table']['table']}: {ref:.1f} on the validation arenas "
          f"({args.seeds} seeds x {args.poses} poses); learner: mean (share of the best table), "
          f"worst seed, seeds below {FAIL_SHARE:.0%} of the best table")
    print("| lever | " + " | ".join(a.upper() for a in AGENTS) + " |")
    print("|---|" + "---|" * len(AGENTS))
    for r in rows:
        print(f"| {r['lever']} | " + " | ".join(cell(r[a]) for a in AGENTS) + " |")
    base = rows[0]
    print(f"\nThe benchmark's setting, per seed: greedy table (state 3 x left + right, "
          f"0 left / 1 forward / 2 right; the best table {out['best_table']['table']}), "
          f"share of the best table, the smallest and the median over states of the gap "
          f"between the two best q values (reward units)")
    print("| seed | " + " | ".join(a.upper() for a in AGENTS) + " |")
    print("|---|" + "---|" * len(AGENTS))
    for i in range(args.seeds):
        cells = [f"{base[a]['tables'][i]} {base[a]['scores'][i] / best[i]:.2f} "
                 f"{min(base[a]['gaps'][i]):.3f} {np.median(base[a]['gaps'][i]):.3f}"
                 for a in AGENTS]
        print(f"| {i} | " + " | ".join(cells) + " |")
    distinct = {a: len(set(base[a]["tables"])) for a in AGENTS}
    print("distinct greedy tables: " + ", ".join(f"{a.upper()} {n} of {args.seeds}"
                                                 for a, n in distinct.items()))
    print(f"({out['seconds']} s) -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
