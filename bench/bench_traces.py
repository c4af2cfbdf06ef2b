"""Eligibility traces: does Q(lambda) find the best table where one-step Q-learning does not?

With 9 crisp states standing for many situations, a one-step bootstrapped value ranks a state's
actions by what follows them under the learner's own mixture of situations
(docs/learning-benchmark.md, "Why the seeds scatter"). Eligibility traces are the textbook
answer to such aliasing: they credit each step's reward to the pairs that led to it, so a value
leans towards the return the policy really gets. This bench asks whether they would be a lever.

The learning rule is the core's QL (eq. 1, with the benchmark's ``tuned`` schedule, in the
benchmark's training loop); :class:`Traced` adds only the trace's credit to the earlier pairs.
After each core update of the pair (s, a), whose step is alpha * delta, every other pair gets
alpha * delta * e, where e is a replacing trace: it is multiplied by gamma * lambda at every
step, zeroed for the other actions of a state when that state is taken again, and set to 1 for
the pair taken. ``watkins`` also clears the trace after an exploratory action (Watkins'
Q(lambda)); ``peng`` keeps it (a naive Q(lambda), close to Peng's). At lambda 0 the learner is
the core's QL bit for bit (a test checks it). Traces are not in the core: this is a measurement
of whether they would be worth putting there.

Every run trains once per seed index i (the study's training arena of i and its training seed)
and scores the frozen greedy table on the *validation* arenas, on the poses of seed index i; the
best table (the study's quick search) is scored on the same poses, as in
``bench/bench_learning_levers.py``. Seed indices beyond the study's 20 take the next generated
training arenas, which no validation or test arena shares.

    python3 bench/bench_traces.py                      # 60 seed indices, 10 poses (~3 min)
    python3 bench/bench_traces.py --seeds 2 --poses 1 --steps-scale 0.02   # smoke

Writes ``bench/results/traces.json`` (``--out``) and prints the table as markdown.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from bench_schedules import (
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

#: (label, lambda, kind): the rows of the table; lambda 0 is the core's QL.
CONFIGS = (
    ("one-step QL (the core's)", 0.0, "peng"),
    ("naive Q(lambda), lambda 1/2", 0.5, "peng"),
    ("naive Q(lambda), lambda 4/5", 0.8, "peng"),
    ("Watkins' Q(lambda), lambda 1/2", 0.5, "watkins"),
    ("Watkins' Q(lambda), lambda 4/5", 0.8, "watkins"),
)


class Traced:
    """The core's QL learner ``learner`` with a replacing eligibility trace on top.

    ``lam`` is lambda (0 <= lam <= 1); ``kind`` is ``"peng"`` (the trace survives exploratory
    actions) or ``"watkins"`` (it is cleared after one). The learner's discount is read from
    its parameters. Same ``act``, ``learn``, ``forget`` and ``q`` as the learner.
    """

    def __init__(self, learner: Any, lam: float, kind: str) -> None:
        if not 0.0 <= lam <= 1.0 or kind not in ("peng", "watkins"):
            raise ValueError(f"lambda must be in [0, 1] and kind peng or watkins "
                             f"(got {lam}, {kind!r})")
        self.learner, self.kind = learner, kind
        self.decay = lam * float(learner.params["gamma"])
        self.e = np.zeros((9, 3))
        self.last: tuple[int, int] | None = None

    @property
    def q(self) -> np.ndarray:
        return self.learner.q

    @q.setter
    def q(self, table: np.ndarray) -> None:
        self.learner.q = table

    def forget(self) -> None:
        self.learner.forget()
        self.e[:] = 0.0
        self.last = None

    def act(self, in0: int, in1: int) -> int:
        state = self.learner.state(in0, in1)
        action = self.learner.act(in0, in1)
        row = self.learner.q[state]
        if self.kind == "watkins" and row[action] < row.max():
            self.e[:] = 0.0  # An exploratory action: what follows is not the greedy policy's.
        self.last = (state, action)
        return action

    def learn(self, reward: float, in0: int, in1: int) -> None:
        if self.last is None or not self.learner.has_last:
            self.learner.learn(reward, in0, in1)
            return
        state, action = self.last
        before = float(self.learner.q[state, action])
        self.learner.learn(reward, in0, in1)  # Eq. (1) on (s, a): the core's own step.
        after = self.learner.q
        step = float(after[state, action]) - before  # alpha * delta
        self.e *= self.decay
        self.e[state, :] = 0.0  # Replacing: the pair itself has had its step.
        if step != 0.0 and self.e.any():
            self.learner.q = after + step * self.e
        self.e[state, action] = 1.0


def _run(job: tuple[str, float, str, int, int, int]) -> tuple[float, str]:
    """One training run scored on the validation arenas, and its greedy table."""
    from cfql.benchmark import suite
    from cfql.benchmark.policies import GreedyPolicy
    from cfql.benchmark.train import train

    _, lam, kind, steps, seed_index, poses = job
    run = train("ql", [suite.arena(suite.train_name(seed_index))], steps,
                train_seed("ql", "fig8", seed_index), learner_params=SCHEDULES["tuned"]["ql"],
                wrap=lambda learner: Traced(learner, lam, kind))
    score = validation_score(GreedyPolicy("ql", run["q"]), seed_index, poses)
    return score, "".join(str(int(a)) for a in np.argmax(run["q"], axis=1))


def main(argv: list[str] | None = None) -> int:
    args = validation_args(argv, __doc__, "bench_traces", 60, "bench/results/traces.json",
                           max_seeds=1000)
    if args is None:
        return 2
    best_result = search_result("best-table", BenchConfig(search="quick"))
    t0 = time.perf_counter()
    steps = max(1, round(TRAIN_STEPS * args.steps_scale))
    jobs = [(label, lam, kind, steps, i, args.poses)
            for label, lam, kind in CONFIGS for i in range(args.seeds)]
    with ProcessPoolExecutor(args.jobs) as pool:
        best = list(pool.map(best_table_score, [(i, args.poses) for i in range(args.seeds)]))
        runs = list(pool.map(_run, jobs))
    ref = float(np.mean(best))
    rows = []
    for k, (label, lam, kind) in enumerate(CONFIGS):
        part = runs[k * args.seeds:(k + 1) * args.seeds]
        rows.append({"config": label, "lambda": lam, "kind": kind,
                     **learner_summary([r[0] for r in part], best, ref),
                     "tables": [r[1] for r in part]})
    table = "".join(str(int(a)) for a in best_result["best"])
    out = {"command": "python3 bench/bench_traces.py" + "".join(
               f" {x}" for x in (argv if argv is not None else sys.argv[1:])),
           "seeds": args.seeds, "poses": args.poses, "arenas": "validation", "steps": steps,
           "schedule": "tuned", "best_table": {"scores": best, "mean": ref, "table": table},
           "fail_share": FAIL_SHARE, "rows": rows,
           "seconds": round(time.perf_counter() - t0, 1)}
    atomic_write_json(args.out, out)
    print(f"best table {table}: {ref:.1f} on the validation arenas ({args.seeds} seeds x "
          f"{args.poses} poses); QL: mean (share of the best table), worst seed, seeds below "
          f"{FAIL_SHARE:.0%} of the best table, seeds holding the best table")
    print("| learning rule | QL | holds the best table |")
    print("|---|---|---|")
    for r in rows:
        print(f"| {r['config']} | {cell(r)} | {sum(t == table for t in r['tables'])} |")
    print(f"({out['seconds']} s) -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
