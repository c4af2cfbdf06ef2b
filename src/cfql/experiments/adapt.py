"""What learning is for: fixed policies and online learning on robots that are not the nominal one.

``cfql adapt`` runs, for every robot variant (:mod:`cfql.sim.robot`), the benchmark's protocol
(:mod:`cfql.benchmark.suite`: training, validation and test arenas; the study's evaluation
seeds; hierarchical intervals over seeds and test arenas, :func:`cfql.stats.hierarchical_ci`):

1. **The variant's ceiling**: the best of the 3^9 crisp tables over Table 1's states, found by
   exhaustive search (:mod:`cfql.benchmark.best_table`) on the variant's *training* arenas,
   driving the variant. The nominal variant's ceiling is "the best table found on the nominal
   robot".
2. **Fixed policies**, designed or trained on the nominal robot and never changed:
   ``best-table`` (the nominal ceiling's table), ``best-reflex`` (the reflex of
   :data:`cfql.benchmark.study.REFLEXES` with the highest score on the nominal robot's
   *validation* arenas), ``reactive`` (the hand-written table), ``braitenberg``, and the
   learners QL, FQL and CFQL trained on the nominal robot (seed index i trains as the study's
   seed i: its training arena, :func:`cfql.benchmark.study.train_seed`), frozen.
3. **Online learning** on the variant: each learner trains on the variant in the training
   arena of seed index i, from scratch (:func:`cfql.benchmark.train.train`, the study's own
   training with the learners' schedule, :func:`cfql.benchmark.schedules.learner_params`) and
   from the nominal-trained table of the same seed index (the same training, its ``q0``: the
   learner's q table set first). The nominal training (item 2) uses the same
   schedule; its frozen policy is its last table (the benchmark's early stopping on the
   nominal validation arenas is not applied). Every
   ``checkpoint_every`` steps the frozen greedy policy is scored on the validation arenas (the
   curve); the final policy on the test arenas. Both starts of a seed index draw the same
   exploration, pose and noise streams (a seed of their own, shared by every variant), so the
   two starts are paired.

Scores: a policy's score on (seed index i, arena) is its mean progress reward over ``poses``
random poses of ``eval_steps`` steps, on the study's evaluation poses and noise of (arena, i),
the same for every policy (:func:`cfql.benchmark.study.eval_seed`). Fixed policies and the
ceiling use seed index i for their pose sets only. A policy's **fraction of the ceiling** on a
variant is its mean test score over the variant's ceiling's mean test score, with a hierarchical
bootstrap interval of that ratio (the same resampled seeds and arenas for both). **Steps to
90 %**: the first checkpoint at which the mean curve over seeds reaches 0.9 x the ceiling's mean
validation score (same poses); per seed as well. None: not within the run's steps.

Engines: ``engine`` runs every evaluation and every training run in that engine; the ceiling
search always runs in the cfql engine's batched kernel (3^9 tables x poses robots), its table
is then scored in ``engine`` like every other policy.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from cfql.benchmark import TRAIN_STEPS, best_table, suite
from cfql.benchmark.best_table import Round
from cfql.benchmark.policies import (
    LEARNERS,
    GreedyPolicy,
    TablePolicy,
    baseline,
)
from cfql.benchmark.schedules import DEFAULT_SCHEDULE, SCHEDULES, learner_params
from cfql.benchmark.study import REFLEXES, eval_arenas, train_seed
from cfql.stats import hierarchical_ci, hierarchical_means

#: The ten shipped variants, nominal first (the order of every table and figure).
VARIANTS = ("nominal", "left-motor-reversed", "motors-swapped", "ir-swapped", "ir-wide",
            "ir-gain-half", "ir-gain-double", "dead-left-ir", "weak-left-motor", "big-body")
#: The variants of ``cfql reproduce --quick`` (the 20-seed run has them all): a motor wired
#: backwards and swapped IR cables, rewirings the nominal rules were not written for, and a
#: weaker IR gain, a change they were measured to survive (docs/robots.md).
REPRODUCE_QUICK_VARIANTS = ("nominal", "left-motor-reversed", "ir-swapped", "ir-gain-half")
#: Fixed policies, in the order reports show them (learners: trained on nominal, frozen).
FIXED = ("best-table", "best-reflex", "reactive", "braitenberg", "ql", "fql", "cfql")
#: Starts of online learning.
STARTS = ("scratch", "nominal")
#: The policy of the best reflex's fixed tasks is this prefix and the reflex's name.
BEST_REFLEX = "best-reflex="
#: The share of the ceiling a learner must reach (steps to 90 %).
REACH_SHARE = 0.9
#: Budgets of the ceiling search: (training arenas, rounds).
SEARCHES: dict[str, tuple[int, tuple[Round, ...]]] = {
    "full": (4, (Round(0, 2, 300), Round(500, 4, 500), Round(50, 24, 500))),
    "quick": (2, (Round(0, 1, 300), Round(300, 4, 400), Round(30, 16, 400))),
    "tiny": (1, (Round(0, 1, 40),)),
}


@dataclass(frozen=True)
class AdaptConfig:
    """What ``cfql adapt`` runs.

    Attributes:
        variants: Robot variants (shipped names or robot files), nominal among them.
        seeds: Seed indices (training seeds of every learner; pose sets of fixed policies).
        learners: Learners trained on nominal and run online.
        online: Learners run online on every variant (a subset of ``learners``).
        nominal_steps: Learning steps of each nominal training run.
        online_steps: Learning steps of each online run on a variant.
        checkpoint_every: Steps between two points of an online curve.
        poses: Random start poses of each test evaluation.
        curve_poses: Random start poses of each validation evaluation (curve points).
        eval_steps: Steps from each pose (validation and test alike).
        quick: The quick arena suite (fewer validation and test arenas).
        search: Budget of the ceiling search, a key of :data:`SEARCHES`.
        engine: ``"cfql"`` or ``"mujoco"`` (evaluations and training; the search is cfql's).
        schedule: The learners' exploration and learning-rate schedule in every training run
            (nominal and online), a key of :data:`cfql.benchmark.schedules.SCHEDULES`; the
            benchmark's by default.
    """

    variants: tuple[str, ...] = VARIANTS
    seeds: int = 5
    learners: tuple[str, ...] = LEARNERS
    online: tuple[str, ...] = LEARNERS
    nominal_steps: int = TRAIN_STEPS
    online_steps: int = 10_000
    checkpoint_every: int = 1_000
    # 16 / 10 poses (the benchmark's final evaluations use 16): the evaluation batches all
    # poses in one kernel call, so 16 poses cost about 10 % more than 8 (measured: 0.34 s
    # against 0.31 s for six test arenas x 1000 steps), while the standard error of an arena's
    # score falls by sqrt(2) (65 against 104 progress units for the reactive rule on
    # ir-swapped). Steps to 90 % read a curve against a level, so its noise matters most.
    poses: int = 16
    curve_poses: int = 10
    eval_steps: int = 1000
    quick: bool = False
    search: str = "full"
    engine: str = "cfql"
    schedule: str = DEFAULT_SCHEDULE

    @classmethod
    def quick_config(cls) -> AdaptConfig:
        """``--quick``: 2 seeds, FQL and CFQL online, the quick suite, shorter evaluations."""
        return cls(seeds=2, online=("fql", "cfql"), nominal_steps=10_000,
                   checkpoint_every=2_000, poses=12, curve_poses=10, eval_steps=500, quick=True,
                   search="quick")

    @classmethod
    def reproduce_quick_config(cls) -> AdaptConfig:
        """``cfql reproduce --quick``'s share: :meth:`quick_config` on
        :data:`REPRODUCE_QUICK_VARIANTS` only."""
        return replace(cls.quick_config(), variants=REPRODUCE_QUICK_VARIANTS)

    def check(self) -> None:
        """Raise ValueError (one line naming the field) for an inconsistent configuration."""
        if "nominal" not in self.variants:
            raise ValueError("variants must include nominal (its search gives best-table)")
        if len(set(self.variants)) != len(self.variants) or not self.variants:
            raise ValueError("variants must be distinct and not empty")
        if not self.learners or any(a not in LEARNERS for a in self.learners):
            raise ValueError(f"learners must be some of {', '.join(LEARNERS)}")
        if any(a not in self.learners for a in self.online):
            raise ValueError("online learners must be among the learners")
        for name in ("seeds", "nominal_steps", "online_steps", "checkpoint_every", "poses",
                     "curve_poses", "eval_steps"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1 (got {getattr(self, name)})")
        if self.search not in SEARCHES:
            raise ValueError(f"search must be one of {', '.join(SEARCHES)}")
        if self.engine not in ("cfql", "mujoco"):
            raise ValueError(f"engine must be cfql or mujoco (got {self.engine!r})")
        if self.schedule not in SCHEDULES:
            raise ValueError(f"schedule must be one of {', '.join(SCHEDULES)}")


@dataclass(frozen=True)
class AdaptTask:
    """One independent run of the experiment (a pure function of its fields).

    Attributes:
        kind: ``search`` (a variant's ceiling), ``nominal`` (a learner trained on nominal),
            ``reflex`` (a reflex scored on the nominal validation arenas), ``fixed`` (a fixed
            policy scored on a variant) or ``online`` (a learner learning on a variant).
        variant: The robot variant (``""`` where none applies).
        policy: A learner, a fixed policy's name, ``ceiling`` or a reflex.
        start: ``scratch`` or ``nominal`` (online only, else ``""``).
        seed_index: 0 .. seeds - 1.
        config: The configuration.
        table: A crisp table (9 action indices) or a q table (9 x 3), as nested tuples.
    """

    kind: str
    variant: str
    policy: str
    start: str
    seed_index: int
    config: AdaptConfig
    table: tuple[Any, ...] = field(default=(), compare=False)

    @property
    def key(self) -> str:
        """A stable identity, used to sort results."""
        return (f"adapt/{self.kind}/{self.variant or '-'}/{self.policy}/{self.start or '-'}/"
                f"seed{self.seed_index:04d}")


def online_seed(agent: str, seed_index: int) -> int:
    """Seed of every online run of ``agent`` at seed index i (both starts, every variant):
    a stream of its own, never the nominal training's (:func:`cfql.benchmark.study
    .train_seed`) nor an evaluation's."""
    text = f"cfql-adapt/online/{agent}/{seed_index}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "big") & 0x7FFFFFFF


# --------------------------------------------------------------------------- running


def _search(cfg: AdaptConfig, variant: str) -> dict[str, Any]:
    """The ceiling search of ``variant`` on its training arenas (cached by content hash)."""
    n, rounds = SEARCHES[cfg.search]
    arenas = [suite.arena(a) for a in best_table.training_arenas(n)]
    return best_table.cached_search("table", arenas, rounds, best_table.SEARCH_SEED,
                                    robot=None if variant == "nominal" else variant)


def _scores(policy: Any, names: list[str], poses: int, task: AdaptTask,
            robot: Any) -> list[float]:
    """``policy``'s mean progress per arena of ``names`` on seed index i's poses."""
    cfg = task.config
    res = eval_arenas(policy, names, poses, cfg.eval_steps, task.seed_index, engine=cfg.engine,
                      robot=robot)
    return [res[n]["progress"] for n in names]


def _robot(variant: str) -> Any:
    return None if variant in ("", "nominal") else variant


def _fixed_policy(task: AdaptTask) -> Any:
    if task.policy.startswith(BEST_REFLEX):
        return baseline(task.policy.removeprefix(BEST_REFLEX))
    if task.policy in LEARNERS:
        return GreedyPolicy(task.policy, np.asarray(task.table))
    if task.policy in ("ceiling", "best-table"):
        return TablePolicy(task.policy, np.asarray(task.table))
    return baseline(task.policy)


def run_adapt_task(task: AdaptTask) -> dict[str, Any]:
    """Run one task; a pure function of ``task`` (module level, so workers can import it)."""
    from cfql.benchmark.train import train

    cfg = task.config
    robot = _robot(task.variant)
    val, test = suite.validation_names(cfg.quick), suite.held_out_names(cfg.quick)
    result: dict[str, Any]
    if task.kind == "search":
        r = _search(cfg, task.variant)
        result = {"best": r["best"], "best_index": r["best_index"],
                  "training_score": r["best_score"], "round0_scores": r["scores"],
                  "quantiles": r["quantiles"], "key": r["key"], "setting": r["setting"]}
    elif task.kind == "nominal":
        run = train(task.policy, suite.arena(suite.train_name(task.seed_index)),
                    cfg.nominal_steps, train_seed(task.policy, "fig8", task.seed_index),
                    engine=cfg.engine, learner_params=learner_params(task.policy, cfg.schedule))
        result = {"q": run["q"].tolist()}
    elif task.kind == "reflex":
        result = {"validation": _scores(baseline(task.policy), val, cfg.curve_poses, task,
                                        None)}
    elif task.kind == "fixed":
        pol = _fixed_policy(task)
        result = {"test": _scores(pol, test, cfg.poses, task, robot)}
        if task.policy == "ceiling":  # The level the online curves are read against.
            result["validation"] = _scores(pol, val, cfg.curve_poses, task, robot)
    elif task.kind == "online":
        def point(step: int, q: np.ndarray) -> list[float]:
            pol = GreedyPolicy(task.policy, q)
            return [step, float(np.mean(_scores(pol, val, cfg.curve_poses, task, robot)))]

        marks = range(0, cfg.online_steps + 1, cfg.checkpoint_every)
        arena = suite.arena(suite.train_name(task.seed_index))
        seed = online_seed(task.policy, task.seed_index)
        params = learner_params(task.policy, cfg.schedule)
        run = train(task.policy, arena, cfg.online_steps, seed, checkpoints=marks,
                    on_checkpoint=point, engine=cfg.engine, robot=robot, learner_params=params,
                    q0=None if task.start == "scratch" else np.asarray(task.table))
        final = GreedyPolicy(task.policy, run["q"])
        result = {"curve": run["checkpoints"], "test": _scores(final, test, cfg.poses, task,
                                                               robot)}
    else:
        raise ValueError(f"unknown adapt task kind {task.kind!r}")
    return {"key": task.key, "result": result}


def _nested(a: Any) -> tuple[Any, ...]:
    """A list (of lists) as nested tuples (a frozen task's field)."""
    return tuple(_nested(x) if isinstance(x, list) else x for x in a)


def first_tasks(cfg: AdaptConfig) -> list[AdaptTask]:
    """The tasks every later one depends on: the searches, nominal training, reflex scores."""
    tasks = [AdaptTask("search", v, "ceiling", "", 0, cfg) for v in cfg.variants]
    tasks += [AdaptTask("nominal", "nominal", a, "", i, cfg) for a in cfg.learners
              for i in range(cfg.seeds)]
    tasks += [AdaptTask("reflex", "nominal", r, "", i, cfg) for r in REFLEXES
              for i in range(cfg.seeds)]
    return tasks


def best_reflex(first: dict[str, dict[str, Any]], cfg: AdaptConfig) -> str:
    """The reflex with the highest mean validation score on the nominal robot (ties: name)."""
    means = {r: float(np.mean([first[AdaptTask("reflex", "nominal", r, "", i, cfg).key]
                               ["validation"] for i in range(cfg.seeds)])) for r in REFLEXES}
    return max(REFLEXES, key=lambda r: (means[r], r))


def second_tasks(cfg: AdaptConfig, first: dict[str, dict[str, Any]]) -> list[AdaptTask]:
    """Every fixed-policy evaluation and online run, given the first tasks' results by key."""
    def res(kind: str, variant: str, policy: str, i: int = 0) -> dict[str, Any]:
        return first[AdaptTask(kind, variant, policy, "", i, cfg).key]

    nominal_best = _nested(res("search", "nominal", "ceiling")["best"])
    reflex = best_reflex(first, cfg)
    tasks = []
    for v in cfg.variants:
        ceiling = _nested(res("search", v, "ceiling")["best"])
        for i in range(cfg.seeds):
            tasks.append(AdaptTask("fixed", v, "ceiling", "", i, cfg, ceiling))
            tasks.append(AdaptTask("fixed", v, "best-table", "", i, cfg, nominal_best))
            # A key of its own: the best reflex may be the hand-written table itself.
            tasks.append(AdaptTask("fixed", v, f"{BEST_REFLEX}{reflex}", "", i, cfg))
            for b in ("reactive", "braitenberg"):
                tasks.append(AdaptTask("fixed", v, b, "", i, cfg))
            for a in cfg.learners:
                q = _nested(res("nominal", "nominal", a, i)["q"])
                tasks.append(AdaptTask("fixed", v, a, "", i, cfg, q))
                if a in cfg.online:
                    tasks.append(AdaptTask("online", v, a, "scratch", i, cfg))
                    tasks.append(AdaptTask("online", v, a, "nominal", i, cfg, q))
    return tasks


Runner = Callable[[list[AdaptTask]], list[dict[str, Any]]]


def run_adapt(cfg: AdaptConfig, run: Runner) -> dict[str, Any]:
    """Run the experiment with ``run`` (tasks -> results sorted by key) and analyse it: the
    ``adapt.json`` document."""
    cfg.check()
    # The searches first, in this process's order, so the workers fill the cache once each.
    first_list = first_tasks(cfg)
    first = {r["key"]: r["result"] for r in run(first_list)}
    second_list = second_tasks(cfg, first)
    second = {r["key"]: r["result"] for r in run(second_list)}
    return analyse(cfg, first, second)


def task_count(cfg: AdaptConfig) -> int:
    """The number of tasks of :func:`first_tasks` and :func:`second_tasks` together."""
    per = 5 + len(cfg.learners) + 2 * len(cfg.online)  # Ceiling, 4 fixed rules, learners.
    return len(first_tasks(cfg)) + len(cfg.variants) * cfg.seeds * per


class AdaptWaves:
    """The experiment as two waves of tasks on an executor shared with other work (``cfql
    reproduce``): :meth:`start` gives the first tasks, :meth:`done` takes each result and gives
    the second wave once the first is in; :attr:`doc` is the ``adapt.json`` document once the
    second is in. The document is :func:`run_adapt`'s, whatever order results arrive in.
    """

    def __init__(self, cfg: AdaptConfig) -> None:
        cfg.check()
        self.cfg = cfg
        self.doc: dict[str, Any] | None = None
        self._first: dict[str, dict[str, Any]] = {}
        self._second: dict[str, dict[str, Any]] = {}
        self._waiting: set[str] = set()
        self._wave = 0

    def start(self) -> list[AdaptTask]:
        """The first wave (searches, nominal training, reflex scores)."""
        tasks = first_tasks(self.cfg)
        self._waiting, self._wave = {t.key for t in tasks}, 1
        return tasks

    def done(self, result: dict[str, Any]) -> list[AdaptTask]:
        """Record one task's result (``{"key", "result"}``); returns the tasks to submit now."""
        key = result["key"]
        if key not in self._waiting:
            raise ValueError(f"unexpected adapt result {key!r}")
        self._waiting.discard(key)
        (self._first if self._wave == 1 else self._second)[key] = result["result"]
        if self._waiting:
            return []
        if self._wave == 1:
            tasks = second_tasks(self.cfg, self._first)
            self._waiting, self._wave = {t.key for t in tasks}, 2
            return tasks
        self.doc = analyse(self.cfg, self._first, self._second)
        return []


# --------------------------------------------------------------------------- analysis


def _ratio(num: np.ndarray, den: np.ndarray) -> dict[str, Any]:
    """mean(num) / mean(den) with a hierarchical 95 % interval (same resampled seeds and
    arenas for both); None where the denominator is not positive."""
    d = float(den.mean())
    if d <= 0:
        return {"share": None, "ci95": None}
    a, b = hierarchical_means(num), hierarchical_means(den)
    ok = b > 0
    low, high = np.quantile(a[ok] / b[ok], [0.025, 0.975])
    return {"share": float(num.mean() / d), "ci95": [float(low), float(high)]}


def steps_to(curve_steps: list[int], values: np.ndarray, level: float) -> int | None:
    """The first step whose value is >= ``level`` (None: never)."""
    for s, v in zip(curve_steps, values.tolist(), strict=True):
        if v >= level:
            return int(s)
    return None


def _policy_block(test: np.ndarray, ceiling: np.ndarray) -> dict[str, Any]:
    return {"mean": float(test.mean()), "ci95": hierarchical_ci(test),
            "per_seed": test.mean(axis=1).tolist(), "ceiling_share": _ratio(test, ceiling)}


def analyse(cfg: AdaptConfig, first: dict[str, dict[str, Any]],
            second: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The ``adapt.json`` document from the tasks' results (keyed by task key)."""
    reflex = best_reflex(first, cfg)
    seeds = range(cfg.seeds)

    def get(kind: str, v: str, p: str, start: str = "", i: int = 0) -> dict[str, Any]:
        return second[AdaptTask(kind, v, p, start, i, cfg).key]

    variants: dict[str, Any] = {}
    for v in cfg.variants:
        search = first[AdaptTask("search", v, "ceiling", "", 0, cfg).key]
        c_test = np.array([get("fixed", v, "ceiling", "", i)["test"] for i in seeds])
        c_val = np.array([np.mean(get("fixed", v, "ceiling", "", i)["validation"])
                          for i in seeds])
        fixed: dict[str, Any] = {}
        for label, name in (("best-table", "best-table"), ("best-reflex", BEST_REFLEX + reflex),
                            ("reactive", "reactive"), ("braitenberg", "braitenberg"),
                            *((a, a) for a in cfg.learners)):
            m = np.array([get("fixed", v, name, "", i)["test"] for i in seeds])
            fixed[label] = _policy_block(m, c_test)
        online: dict[str, Any] = {}
        for a in cfg.online:
            online[a] = {}
            for start in STARTS:
                rows = [get("online", v, a, start, i) for i in seeds]
                steps = [int(p[0]) for p in rows[0]["curve"]]
                pts = np.array([[p[1] for p in r["curve"]] for r in rows])
                m = np.array([r["test"] for r in rows])
                level = REACH_SHARE * c_val
                per_seed = [steps_to(steps, pts[k], float(level[k])) for k in seeds]
                online[a][start] = {
                    "curve": {"steps": steps, "mean": pts.mean(axis=0).tolist(),
                              "per_seed": pts.tolist()},
                    "steps_to_90": steps_to(steps, pts.mean(axis=0), float(level.mean())),
                    "steps_to_90_per_seed": per_seed,
                    "final": _policy_block(m, c_test)}
        variants[v] = {
            "ceiling": {"table": search["best"], "table_index": search["best_index"],
                        "training_score": search["training_score"],
                        "search_key": search["key"], "search": search["setting"],
                        "test_mean": float(c_test.mean()), "test_ci95": hierarchical_ci(c_test),
                        "validation_mean": float(c_val.mean()),
                        "validation_per_seed": c_val.tolist(),
                        "crisp_training_scores": _crisp_scores(search, first, cfg)},
            "fixed": fixed, "online": online}
    doc: dict[str, Any] = {
        "config": {**asdict(cfg), "variants": list(cfg.variants),
                   "learners": list(cfg.learners), "online": list(cfg.online)},
        "arenas": {"training": [suite.train_name(i) for i in seeds],
                   "search": best_table.training_arenas(SEARCHES[cfg.search][0]),
                   "validation": suite.validation_names(cfg.quick),
                   "test": suite.held_out_names(cfg.quick)},
        "best_reflex": reflex, "fixed_policies": ["best-table", "best-reflex", "reactive",
                                                  "braitenberg", *cfg.learners],
        "variants": variants}
    doc["targets"] = targets_of(doc)
    return doc


def _crisp_scores(search: dict[str, Any], first: dict[str, dict[str, Any]],
                  cfg: AdaptConfig) -> dict[str, float]:
    """Round-0 training scores (the search's own setting) of the crisp fixed tables and of
    the ceiling: the nominal best table, the hand-written one, the nominal QL greedy tables."""
    from cfql.benchmark.policies import _REACTIVE

    s = search["round0_scores"]
    nominal = first[AdaptTask("search", "nominal", "ceiling", "", 0, cfg).key]["best"]
    out = {"ceiling": s[search["best_index"]],
           "best-table": s[best_table.table_index(nominal)],
           "reactive": s[best_table.table_index(_REACTIVE)]}
    if "ql" in cfg.learners:
        for i in range(cfg.seeds):
            q = np.asarray(first[AdaptTask("nominal", "nominal", "ql", "", i, cfg).key]["q"])
            out[f"ql-seed{i}"] = s[best_table.table_index(np.argmax(q, axis=1))]
    return {k: float(v) for k, v in out.items()}


def targets_of(doc: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue's targets, measured: reach 90 % within 10 000 steps on >= 8 of 10 variants
    (FQL, CFQL, from scratch), and from the nominal tables at least as fast on >= 8."""
    rows = []
    variants = doc["variants"]
    n = len(variants)
    need = int(np.ceil(0.8 * n))
    budget = min(10_000, doc["config"]["online_steps"])
    for a in ("fql", "cfql"):
        if a not in doc["config"]["online"]:
            continue
        reached = [v for v, b in variants.items()
                   if (s := b["online"][a]["scratch"]["steps_to_90"]) is not None
                   and s <= budget]
        rows.append({"name": f"online {a} from scratch reaches {REACH_SHARE:.0%} of the "
                             f"variant's ceiling within {budget} steps (validation arenas, "
                             "mean curve)", "value": len(reached), "op": ">=",
                     "threshold": need, "of": n, "met": len(reached) >= need,
                     "variants": reached})
        faster = []
        for v, b in variants.items():
            s = b["online"][a]["scratch"]["steps_to_90"]
            w = b["online"][a]["nominal"]["steps_to_90"]
            if w is not None and (s is None or w <= s):
                faster.append(v)
        rows.append({"name": f"online {a} from the nominal tables reaches {REACH_SHARE:.0%} "
                             "at least as fast as from scratch (a start that never reaches "
                             "it does not count)", "value": len(faster), "op": ">=",
                     "threshold": need, "of": n, "met": len(faster) >= need,
                     "variants": faster})
    return rows


# --------------------------------------------------------------------------- outputs


def columns(doc: dict[str, Any]) -> list[tuple[str, Callable[[dict[str, Any]], Any]]]:
    """The heat map's and the report's columns: (label, variant block -> share block)."""
    cols: list[tuple[str, Callable[[dict[str, Any]], Any]]] = []
    for p in doc["fixed_policies"]:
        label = f"{p} (nominal)" if p in LEARNERS else p
        if p == "best-reflex":
            label = f"best reflex ({doc['best_reflex']})"
        cols.append((label, lambda b, p=p: b["fixed"][p]["ceiling_share"]))
    for a in doc["config"]["online"]:
        for start in STARTS:
            cols.append((f"{a} online ({start})",
                         lambda b, a=a, s=start: b["online"][a][s]["final"]["ceiling_share"]))
    return cols


def share_matrix(doc: dict[str, Any]) -> tuple[list[str], list[str], np.ndarray]:
    """(variants, column labels, fraction of each variant's ceiling; NaN where undefined)."""
    cols = columns(doc)
    names = list(doc["config"]["variants"])  # The run's order (the JSON's keys are sorted).
    m = np.full((len(names), len(cols)), np.nan)
    for r, v in enumerate(names):
        for c, (_, f) in enumerate(cols):
            share = f(doc["variants"][v])["share"]
            if share is not None:
                m[r, c] = share
    return names, [c[0] for c in cols], m


def figure(doc: dict[str, Any], path: Path) -> None:
    """The heat map (variants x policies, fraction of each variant's ceiling) as PNG."""
    from cfql.experiments.figures import plt

    names, labels, m = share_matrix(doc)
    fig, ax = plt.subplots(figsize=(1.0 + 0.75 * len(labels), 1.2 + 0.45 * len(names)))
    im = ax.imshow(np.clip(m, -0.5, 1.2), cmap="RdYlGn", vmin=-0.5, vmax=1.2, aspect="auto")
    ax.set_xticks(range(len(labels)), labels, rotation=40, ha="right", fontsize=8)
    ax.set_yticks(range(len(names)), names, fontsize=8)
    for r in range(len(names)):
        for c in range(len(labels)):
            text = "-" if np.isnan(m[r, c]) else f"{m[r, c]:.2f}"
            ax.text(c, r, text, ha="center", va="center", fontsize=7,
                    color="black" if np.isnan(m[r, c]) else _ink(im, m[r, c]))
    fig.colorbar(im, ax=ax, label="fraction of the variant's ceiling (test arenas)")
    ax.set_title("Fixed policies and online learning on robot variants", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)


def _ink(im: Any, value: float) -> str:
    """Black on a light cell of ``im``'s colour map, white on a dark one (relative luminance
    below 0.4: the darkest reds and greens of RdYlGn)."""
    r, g, b, _ = im.cmap(im.norm(value))  # Beyond the colour bar: its end colours.
    return "white" if 0.2126 * r + 0.7152 * g + 0.0722 * b < 0.4 else "black"


def _fmt(x: float | None, digits: int = 2) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _share_cell(s: dict[str, Any]) -> str:
    if s["share"] is None:
        return "-"
    return f"{s['share']:.2f} [{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}]"


def intro(doc: dict[str, Any], command: str = "cfql adapt") -> str:
    """The paragraph that says what the tables of "What learning is for" measure."""
    cfg = doc["config"]
    return (
        "Each robot variant's ceiling is the best of the 3^9 crisp tables over Table 1's states, "
        "found by exhaustive search on the variant's training arenas "
        f"({', '.join(doc['arenas']['search'])}). Every policy is scored on the variant on the "
        f"test arenas ({len(doc['arenas']['test'])} arenas, {cfg['poses']} poses x "
        f"{cfg['eval_steps']} steps, {cfg['seeds']} seed indices, engine {cfg['engine']}); "
        "each cell is its mean score as a fraction of the variant's ceiling, with a "
        "hierarchical bootstrap 95 % interval over seeds and arenas. Fixed policies were "
        "designed or trained on the nominal robot; online learners learn "
        f"{cfg['online_steps']} steps on the variant, from scratch or from the nominal-trained "
        f"table of the same seed, with the `{cfg.get('schedule', 'constant')}` schedule. The "
        "best reflex (chosen on the nominal validation arenas) is "
        f"{doc['best_reflex']}. Printed by `{command}`.")


def share_table(doc: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """(header, rows) of the fractions of each variant's ceiling."""
    names, labels, _ = share_matrix(doc)
    cols = columns(doc)
    rows = [[v, f"{doc['variants'][v]['ceiling']['test_mean']:.1f}",
             *(_share_cell(f(doc["variants"][v])) for _, f in cols)] for v in names]
    return ["variant", "ceiling score", *labels], rows


def steps_caption(doc: dict[str, Any]) -> str:
    cfg = doc["config"]
    return (f"Steps to {REACH_SHARE:.0%} of the variant's ceiling (mean validation curve over "
            f"seeds, checkpoints every {cfg['checkpoint_every']} steps; '-' = not within "
            f"{cfg['online_steps']} steps; per seed in brackets):")


def steps_table(doc: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """(header, rows) of the steps to 90 % of each variant's ceiling."""
    cfg = doc["config"]
    rows = []
    for v in cfg["variants"]:
        cells = [v]
        for a in cfg["online"]:
            for s in STARTS:
                o = doc["variants"][v]["online"][a][s]
                per = ", ".join("-" if x is None else str(x) for x in o["steps_to_90_per_seed"])
                cells.append(f"{'-' if o['steps_to_90'] is None else o['steps_to_90']} [{per}]")
        rows.append(cells)
    return ["variant", *(f"{a} {s}" for a in cfg["online"] for s in STARTS)], rows


def target_lines(doc: dict[str, Any]) -> list[str]:
    """One sentence per target: value, threshold, met or missed, the variants counted."""
    out = []
    for t in doc["targets"]:
        verdict = "met" if t["met"] else "missed"
        out.append(f"{t['name']}: {t['value']} of {t['of']} (need {t['threshold']}): "
                   f"**{verdict}** ({', '.join(t['variants']) or 'none'})")
    return out


SURVIVE_CAPTION = ("Where a fixed rule survives (keeps >= 90 % of the variant's ceiling, point "
                   "estimate):")


def survivors(doc: dict[str, Any]) -> list[tuple[str, list[str]]]:
    """Per variant, the fixed policies keeping >= 90 % of its ceiling (point estimate)."""
    names, labels, m = share_matrix(doc)
    fixed_cols = len(doc["fixed_policies"])
    return [(v, [labels[c] for c in range(fixed_cols)
                 if not np.isnan(m[r, c]) and m[r, c] >= 0.9]) for r, v in enumerate(names)]


def markdown(doc: dict[str, Any], command: str = "cfql adapt") -> str:
    """The report section "What learning is for" (markdown)."""
    def table(head: list[str], rows: list[list[str]]) -> list[str]:
        return (["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
                + ["| " + " | ".join(r) + " |" for r in rows])

    lines = ["## What learning is for", "", intro(doc, command), "", *table(*share_table(doc)),
             "", steps_caption(doc), "", *table(*steps_table(doc)), "", "Targets:", ""]
    lines += [f"- {t}" for t in target_lines(doc)]
    lines += ["", SURVIVE_CAPTION, ""]
    lines += [f"- {v}: {', '.join(keep) or 'none'}" for v, keep in survivors(doc)]
    return "\n".join(lines) + "\n"
