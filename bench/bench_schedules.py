"""The learners' sensitivity to their schedule, learning rate, epsilon and step budget.

Every configuration trains each learner (QL, FQL, CFQL) once per seed index i in its training
arena (the study's, :func:`cfql.benchmark.suite.train_name`, with the study's training seed) and
scores the frozen greedy policy on the *validation* arenas (never the test arenas), on the poses
of seed index i. The best table (the study's quick search) is scored on the same poses, so each
score also reads as a fraction of the best table, paired by seed. One factor changes at a time
from the ``decay`` schedule at the benchmark's budget: the schedule (``constant``: the paper's
fixed rates), the initial learning rate and epsilon (halved and doubled) and the budget.

    python3 bench/bench_schedules.py                  # 6 seeds, 10 poses: the committed table
    python3 bench/bench_schedules.py --seeds 2 --poses 2 --steps-scale 0.05   # a smoke run

Writes ``bench/results/schedules.json`` (``--out``) and prints the table as markdown.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from cfql.benchmark import TRAIN_STEPS
from cfql.benchmark.schedules import learner_params
from cfql.benchmark.study import FAIL_SHARE, BenchConfig, eval_arenas, search_result, train_seed
from cfql.fileio import atomic_write_json

AGENTS = ("ql", "fql", "cfql")
#: (label, schedule, rate shift, epsilon shift, budget as a multiple of the benchmark's).
CONFIGS = (
    ("decay", "decay", 0, 0, 1.0),
    ("constant (the paper's)", "constant", 0, 0, 1.0),
    ("decay, rate x 1/2", "decay", -1, 0, 1.0),
    ("decay, rate x 2", "decay", 1, 0, 1.0),
    ("decay, epsilon x 1/2", "decay", 0, -1, 1.0),
    ("decay, epsilon x 2", "decay", 0, 1, 1.0),
    ("decay, budget x 1/2", "decay", 0, 0, 0.5),
    ("decay, budget x 2", "decay", 0, 0, 2.0),
    ("constant, budget x 2", "constant", 0, 0, 2.0),
)


def validation_score(policy: Any, seed_index: int, poses: int) -> float:
    """``policy``'s mean progress score on the validation arenas, on the poses of seed index
    ``seed_index`` (``poses`` per arena, 1000 steps each)."""
    from cfql.benchmark import suite

    evals = eval_arenas(policy, suite.validation_names(False), poses, 1000, seed_index)
    return float(np.mean([v["progress"] for v in evals.values()]))


def _run(job: tuple[str, str, int, int, int, int, int]) -> float:
    """One training run scored on the validation arenas."""
    from cfql.benchmark import suite
    from cfql.benchmark.policies import GreedyPolicy
    from cfql.benchmark.train import train

    agent, schedule, rate_shift, epsilon_shift, steps, seed_index, poses = job
    params = learner_params(agent, schedule, rate_shift, epsilon_shift)
    run = train(agent, suite.arena(suite.train_name(seed_index)), steps,
                train_seed(agent, "fig8", seed_index), learner_params=params)
    return validation_score(GreedyPolicy(agent, run["q"]), seed_index, poses)


def best_table_score(job: tuple[int, int]) -> float:
    """The best table's (the study's quick search) :func:`validation_score` for ``(seed index,
    poses)``."""
    from cfql.benchmark import best_table

    seed_index, poses = job
    policy = best_table.policy_of(search_result("best-table", BenchConfig(search="quick")))
    return validation_score(policy, seed_index, poses)


def learner_summary(scores: list[float], best: list[float], ref: float) -> dict[str, Any]:
    """One learner's scores over the seed indices beside the best table's on the same poses
    (``best``, paired by seed; ``ref`` their mean): the figures of a table cell."""
    frac = [x / b for x, b in zip(scores, best, strict=True)]
    return {"scores": scores, "mean": float(np.mean(scores)), "min": float(min(scores)),
            "share_of_best_table": float(np.mean(scores)) / ref,
            "seeds_below_fail_share": int(sum(f < FAIL_SHARE for f in frac))}


def cell(summary: dict[str, Any]) -> str:
    """A :func:`learner_summary` as a markdown cell: mean (share), worst seed, failed seeds."""
    return (f"{summary['mean']:.0f} ({summary['share_of_best_table']:.2f}), "
            f"{summary['min']:.0f}, {summary['seeds_below_fail_share']}")


def validation_args(argv: list[str] | None, doc: str, name: str, seeds: int, out: str,
                    max_seeds: int | None = None) -> argparse.Namespace | None:
    """The options of the benches that score on the validation arenas (this one,
    ``bench_learning_levers.py``, ``bench_traces.py``): ``--seeds`` (default ``seeds``, at most
    ``max_seeds``), ``--poses``, ``--steps-scale``, ``--jobs`` and ``--out`` (default ``out``).
    None, after one line on stderr, when a value is out of range."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=seeds, help=f"seed indices (default {seeds})")
    ap.add_argument("--poses", type=int, default=10, help="poses per validation arena (10)")
    ap.add_argument("--steps-scale", type=float, default=1.0,
                    help="multiply every training budget (default 1; < 1 for a smoke run)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--out", default=out)
    args = ap.parse_args(argv)
    too_many = max_seeds is not None and args.seeds > max_seeds
    if args.seeds < 1 or too_many or args.poses < 1 or not args.steps_scale > 0 or args.jobs < 1:
        bound = f" 1..{max_seeds}" if max_seeds is not None else ""
        print(f"{name}: --seeds{bound}, --poses, --jobs >= 1 and --steps-scale > 0",
              file=sys.stderr)
        return None
    return args


def main(argv: list[str] | None = None) -> int:
    args = validation_args(argv, __doc__, "bench_schedules", 6, "bench/results/schedules.json")
    if args is None:
        return 2
    search_result("best-table", BenchConfig(search="quick"))  # Cached before the workers.
    t0 = time.perf_counter()
    jobs = [(a, c[1], c[2], c[3], max(1, round(TRAIN_STEPS * c[4] * args.steps_scale)), i,
             args.poses) for c in CONFIGS for a in AGENTS for i in range(args.seeds)]
    with ProcessPoolExecutor(args.jobs) as pool:
        best = list(pool.map(best_table_score, [(i, args.poses) for i in range(args.seeds)]))
        scores = list(pool.map(_run, jobs))
    ref = float(np.mean(best))
    rows, k = [], 0
    for label, schedule, rate_shift, epsilon_shift, _ in CONFIGS:
        row: dict[str, Any] = {"config": label, "schedule": schedule, "rate_shift": rate_shift,
                               "epsilon_shift": epsilon_shift,
                               "steps": jobs[k][4]}
        for a in AGENTS:
            row[a] = {**learner_summary(scores[k:k + args.seeds], best, ref),
                      "params": learner_params(a, schedule, rate_shift, epsilon_shift)}
            k += args.seeds
        rows.append(row)
    out = {"command": "python3 bench/bench_schedules.py" + "".join(
               f" {x}" for x in (argv if argv is not None else sys.argv[1:])),
           "seeds": args.seeds, "poses": args.poses, "arenas": "validation",
           "best_table": {"scores": best, "mean": ref}, "fail_share": FAIL_SHARE,
           "rows": rows, "seconds": round(time.perf_counter() - t0, 1)}
    atomic_write_json(args.out, out)
    print(f"best table {ref:.1f} on the validation arenas ({args.seeds} seeds x "
          f"{args.poses} poses); learner: mean (share of the best table), worst seed, "
          f"seeds below {FAIL_SHARE:.0%} of the best table")
    print("| configuration | steps | " + " | ".join(a.upper() for a in AGENTS) + " |")
    print("|---|---|" + "---|" * len(AGENTS))
    for r in rows:
        print(f"| {r['config']} | {r['steps']} | " + " | ".join(cell(r[a]) for a in AGENTS)
              + " |")
    print(f"({out['seconds']} s) -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
