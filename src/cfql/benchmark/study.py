"""The obstacle-avoidance benchmark study: does a learner learn, and how close is CFQL to FQL?

Protocol (a function of :class:`BenchConfig` alone; the arena sets of :mod:`cfql.benchmark.suite`):

1. Each learner (QL, FQL, CFQL) trains ``seeds`` times, seed index i in its own generated
   *training* arena (:func:`cfql.benchmark.suite.train_name`), ``train_steps`` steps of the
   progress reward, nothing but the learner driving (:mod:`cfql.benchmark.train`).
2. Every ``checkpoint_every`` steps the frozen greedy policy is evaluated on the *validation*
   arenas (the learning curve; never on the test arenas).
3. The final policy is evaluated on every *test* arena (and the shipped ones), ``poses`` random
   poses of ``eval_steps`` steps each. Each baseline, comparator and each learner's untrained
   policy is evaluated on exactly the same poses: the evaluation seed of (arena, seed index) is
   shared, so every comparison is paired by seed index and arena.
4. A policy's score for (seed index i, arena) is its mean progress reward over the poses (the
   expected return from a random pose, over ``eval_steps`` steps); its score for seed index i
   is the mean over the test arenas.

The analysis (:func:`analyse`) gives medians with bootstrap 95 % intervals over seeds, each
learner's paired improvement over its untrained policy and over every baseline (bootstrap
interval of the mean paired difference, Wilcoxon signed-rank test), the learners against each
other, and the paper's claim CFQL >= 0.95 FQL (ratio of means with a paired bootstrap
interval). Against the strongest comparators (:func:`strongest`) every interval is a
hierarchical bootstrap over seeds *and* test arenas (:func:`cfql.stats.hierarchical_ci`), and
"as good as" is a TOST non-inferiority test with a margin fixed in advance:
:data:`MARGIN_SHARE` of the best table's score, or of the strongest comparator's when the best
table is not run.

The same protocol with the robots' Fig. 9 pivots (``actions = "fig9"``) runs beside it on the
test arenas, so the effect of the action set is measured, not assumed.
"""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from cfql.benchmark import TRAIN_STEPS, best_table, suite
from cfql.benchmark.best_table import Round
from cfql.benchmark.policies import BASELINES, COMPARATORS, LEARNERS, GreedyPolicy, baseline
from cfql.benchmark.schedules import DEFAULT_SCHEDULE, learner_params
from cfql.stats import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    bootstrap_ci,
    hierarchical_ci,
    hierarchical_means,
    summarise,
    tost,
)

#: Seeds and budgets of the full study and of ``--quick``.
SEEDS, QUICK_SEEDS = 20, 3
#: The TOST margin, fixed before any run: this share of the best table's score (or of the
#: strongest comparator's, when the best table is not in the study).
MARGIN_SHARE = 0.05
#: A seed fails when its score is below this share of the best table's score.
FAIL_SHARE = 0.80
#: A seed forgets when its final score is below this share of its best curve point.
KEEP_SHARE = 0.90
#: The comparators the study runs by default: every reflex and both searched ones.
STUDY_COMPARATORS = COMPARATORS
#: Budget of the searched comparators per ``BenchConfig.search``: (training arenas of seed
#: indices 0 .. n - 1, table rounds, constant rounds).
SEARCHES = {
    "full": (best_table.SEARCH_ARENAS, best_table.TABLE_ROUNDS, best_table.CONSTANT_ROUNDS),
    "quick": (4, (Round(0, 2, 300), Round(500, 4, 500), Round(50, 24, 500)),
              (Round(0, 8, 500),)),
    "tiny": (2, (Round(0, 1, 50), Round(20, 1, 50)), (Round(0, 1, 50),)),
}
#: Comparators that are reflexes (a fixed rule a person would write in a few lines).
REFLEXES = ("reactive", "reflex-left", "reflex-right", "reflex-away", "wall-left", "wall-right",
            "fuzzy-onehot")


@dataclass(frozen=True)
class BenchConfig:
    """What the benchmark study runs.

    Attributes:
        seeds: Training seeds per learner (and evaluation pose sets per arena).
        train_steps: Learning steps of each training run.
        checkpoint_every: Steps between two points of the learning curve.
        poses: Random start poses of each final evaluation.
        eval_steps: Steps from each pose (final evaluations and curve points).
        curve_poses: Random start poses of each curve point.
        quick: The quick suite (fewer arenas).
        fig9: Also run the Fig. 9 variant (robots' pivots) on the target arenas.
        search: Budget of the searched comparators (``best-table``, ``best-constant``), a
            key of :data:`SEARCHES`: ``full``, ``quick`` or ``tiny``.
        transfer_poses: Poses per arena of the transfer check (0: off): every learned fig8
            policy is also scored in both engines, cfql and MuJoCo, from the same poses of
            the first medium and the first high density test arena (:func:`transfer_arenas`).
        comparators: The competent comparators run beside the baselines
            (:data:`cfql.benchmark.policies.COMPARATORS`); the learners are judged against the
            strongest of them (:func:`strongest`).
        schedule: The learners' exploration and learning-rate schedule, a key of
            :data:`cfql.benchmark.schedules.SCHEDULES` (``decay``, or ``constant``: the
            paper's fixed rates).
        stopping: Early stopping on the validation arenas: a learner's final policy is its
            curve point (checkpoint) with the best validation score, not its last table. The
            last table is scored on the test arenas too, so what stopping adds is measured.
    """

    seeds: int = SEEDS
    train_steps: int = TRAIN_STEPS
    checkpoint_every: int = 2_000
    poses: int = 16
    eval_steps: int = 1000
    curve_poses: int = 20
    quick: bool = False
    fig9: bool = True
    comparators: tuple[str, ...] = STUDY_COMPARATORS
    transfer_poses: int = 8
    search: str = "full"
    schedule: str = DEFAULT_SCHEDULE
    stopping: bool = True

    @classmethod
    def quick_config(cls, seeds: int = QUICK_SEEDS) -> BenchConfig:
        """The ``--quick`` study: 3 seeds, the quick suite, shorter training."""
        return cls(seeds=seeds, train_steps=10_000, checkpoint_every=2_000, poses=10,
                   curve_poses=10, quick=True, search="quick")


@dataclass(frozen=True, order=True)
class BenchTask:
    """One independent benchmark run.

    Attributes:
        kind: ``"train"`` (a learner trains, then is evaluated), ``"baseline"`` or
            ``"untrained"`` (evaluation only).
        policy: A learner (``ql``, ``fql``, ``cfql``) or a baseline name.
        actions: ``"fig8"`` or ``"fig9"``.
        seed_index: 0 .. seeds - 1.
        config: The study's configuration.
    """

    kind: str
    policy: str
    actions: str
    seed_index: int
    config: BenchConfig

    @property
    def key(self) -> str:
        """A stable identity, used to sort results."""
        return f"bench/{self.kind}/{self.policy}/{self.actions}/seed{self.seed_index:04d}"


def _hash_seed(*parts: object) -> int:
    text = "cfql-benchmark/" + "/".join(str(p) for p in parts)
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "big") & 0x7FFFFFFF


def train_seed(policy: str, actions: str, seed_index: int) -> int:
    """Seed of the training run of learner ``policy`` over ``actions`` for seed index i."""
    return _hash_seed("train", policy, actions, seed_index)


def eval_seed(arena_name: str, seed_index: int) -> int:
    """Seed of the poses and noise of arena ``arena_name`` for seed index i (policy-free)."""
    return _hash_seed("eval", arena_name, seed_index)


def search_result(name: str, cfg: BenchConfig, threads: int = 1) -> dict[str, Any]:
    """The exhaustive search behind comparator ``name`` (``best-table`` or ``best-constant``)
    at the budget ``cfg.search``, run on the training arenas (``threads`` kernel threads; the
    result does not depend on them) or loaded from its cache."""
    kind = {v: k for k, v in best_table.KINDS.items()}[name]
    n, table_rounds, constant_rounds = SEARCHES[cfg.search]
    arenas = [suite.arena(a) for a in best_table.training_arenas(n)]
    return best_table.cached_search(kind, arenas, table_rounds if kind == "table"
                                    else constant_rounds, best_table.SEARCH_SEED,
                                    threads=threads)


def prepare(cfg: BenchConfig, threads: int = 1) -> None:
    """Run the study's searches once, before its tasks, so every worker loads them from the
    cache instead of searching again. Nothing else runs yet, so they may use ``threads``
    kernel threads (one per worker the tasks will have)."""
    for name in cfg.comparators:
        if name in best_table.KINDS.values():
            search_result(name, cfg, threads)


def _baseline_policy(task: BenchTask) -> Any:
    if task.policy in best_table.KINDS.values():
        return best_table.policy_of(search_result(task.policy, task.config), task.actions)
    return baseline(task.policy, task.actions)


def build_tasks(cfg: BenchConfig) -> list[BenchTask]:
    """Every run of the study."""
    tasks = []
    variants = ("fig8", "fig9") if cfg.fig9 else ("fig8",)
    for i in range(cfg.seeds):
        for actions in variants:
            for a in LEARNERS:
                tasks.append(BenchTask("train", a, actions, i, cfg))
                tasks.append(BenchTask("untrained", a, actions, i, cfg))
            for b in BASELINES:
                if actions == "fig9" and b == "braitenberg":
                    continue  # Braitenberg has no action set: one run is enough.
                tasks.append(BenchTask("baseline", b, actions, i, cfg))
        for c in cfg.comparators:  # Judged with the learners' own action set only.
            tasks.append(BenchTask("baseline", c, "fig8", i, cfg))
    return tasks


def _arenas(task: BenchTask, final: bool) -> list[str]:
    cfg = task.config
    if not final:
        return suite.validation_names(cfg.quick)
    # The untrained policies (identical to spin, checked by the tests) and the Fig. 9 variant
    # are scored where the targets are judged; the rest on the whole suite.
    if task.actions == "fig9" or task.kind == "untrained":
        return suite.target_names(cfg.quick)
    return suite.suite_names(cfg.quick)


def eval_arenas(policy: Any, names: list[str], poses: int, steps: int, seed_index: int,
                engine: str = "cfql", robot: Any = None) -> dict[str, Any]:
    """Per arena of ``names``: ``policy``'s means over ``poses`` poses of ``steps`` steps, on the
    poses and noise of seed index ``seed_index`` (the same for every policy), in ``engine``
    with the robot variant ``robot`` (None: nominal)."""
    from cfql.benchmark.evaluate import evaluate_many

    out = {}
    docs = evaluate_many(policy, [suite.arena(n) for n in names], poses, steps,
                         [eval_seed(n, seed_index) for n in names], engine=engine, robot=robot)
    for name, e in zip(names, docs, strict=True):
        pp = e["per_pose"]
        out[name] = {
            "progress": float(np.mean([p["progress_reward"] for p in pp])),
            "progress_median": e["summary"]["progress_reward"]["median"],
            "paper": float(np.mean([p["paper_reward"] for p in pp])),
            "collisions": float(np.mean([p["collisions"] for p in pp])),
            "coverage": float(np.mean([p["coverage_cells"] for p in pp])),
            "ceiling_runs": e["summary"]["ceiling_runs"],
            "no_obstacle_runs": e["summary"]["no_obstacle_runs"],
        }
    return out


def transfer_arenas(quick: bool) -> list[str]:
    """The test arenas of the transfer check: the first of each target density."""
    names = suite.target_names(quick)
    return [next(n for n in names if f"-{d}-" in n) for d in suite.TARGET_DENSITIES]


def transfer_scores(policy: Any, task: BenchTask) -> dict[str, float]:
    """``policy``'s score in each engine, from the same poses and noise streams (the mean
    over :func:`transfer_arenas` of its mean progress over ``transfer_poses`` poses)."""
    cfg, out = task.config, {}
    names = transfer_arenas(cfg.quick)
    for engine in ("cfql", "mujoco"):
        res = eval_arenas(policy, names, cfg.transfer_poses, cfg.eval_steps, task.seed_index,
                          engine=engine)
        out[engine] = float(np.mean([res[n]["progress"] for n in names]))
    return out


def _transfer(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Every learned policy's MuJoCo / cfql score ratio, per learner and seed."""
    out: dict[str, Any] = {}
    for a in LEARNERS:
        rows = sorted((r for r in results if r["task"]["kind"] == "train" and
                       r["task"]["policy"] == a and r["task"]["actions"] == "fig8" and
                       "transfer" in r["result"]), key=lambda r: r["key"])
        if not rows:
            continue
        c = [r["result"]["transfer"]["cfql"] for r in rows]
        m = [r["result"]["transfer"]["mujoco"] for r in rows]
        ratio = [mj / cf if cf > 0 else None for cf, mj in zip(c, m, strict=True)]
        known = [v for v in ratio if v is not None]
        out[a] = {"cfql": c, "mujoco": m, "ratio": ratio,
                  "ratio_median": float(np.median(known)) if known else None,
                  "ratio_min": float(min(known)) if known else None}
    return out


def _eval_all(policy: Any, task: BenchTask, names: list[str], poses: int) -> dict[str, Any]:
    return eval_arenas(policy, names, poses, task.config.eval_steps, task.seed_index)


def _curve_score(evals: dict[str, Any]) -> float:
    return float(np.mean([v["progress"] for v in evals.values()]))


def _stopping_point(curve: list[list[float]]) -> int | None:
    """Index of the curve point with the best validation score (the latest of equals), or
    None without a curve."""
    if not curve:
        return None
    return max(range(len(curve)), key=lambda k: (curve[k][1], k))


def run_bench_task(task: BenchTask) -> dict[str, Any]:
    """Run one benchmark task; a pure function of ``task``."""
    from cfql.benchmark.train import train

    cfg = task.config
    result: dict[str, Any] = {}
    if task.kind == "train":
        curve_names = _arenas(task, final=False)

        tables: list[np.ndarray] = []

        def point(step: int, q: np.ndarray) -> list[float]:
            tables.append(q)
            pol = GreedyPolicy(task.policy, q, actions=task.actions)
            return [step, _curve_score(_eval_all(pol, task, curve_names, cfg.curve_poses))]

        marks = range(0, cfg.train_steps + 1, cfg.checkpoint_every) if task.actions == "fig8" \
            else ()
        run = train(task.policy, suite.arena(suite.train_name(task.seed_index)),
                    cfg.train_steps, train_seed(task.policy, task.actions, task.seed_index),
                    checkpoints=marks, on_checkpoint=point, actions=task.actions,
                    learner_params=learner_params(task.policy, cfg.schedule))
        chosen = _stopping_point(run["checkpoints"]) if cfg.stopping else None
        q = run["q"] if chosen is None else tables[chosen]
        policy: Any = GreedyPolicy(task.policy, q, actions=task.actions)
        if chosen is not None:
            result["selected_step"] = run["checkpoints"][chosen][0]
            if chosen != len(tables) - 1:  # Else the last table's scores are the final ones.
                last = GreedyPolicy(task.policy, run["q"], actions=task.actions)
                result["final_last"] = _eval_all(last, task, suite.target_names(cfg.quick),
                                                 cfg.poses)
        rewards = np.asarray(run["rewards_paper_scale"])
        window = max(1, cfg.train_steps // 10)
        result["curve"] = run["checkpoints"]
        result["train_reward_per_step"] = [float(rewards[k:k + window].mean())
                                           for k in range(0, len(rewards), window)]
        result["train_collisions"] = int(run["collisions"])
        result["q"] = q.tolist()
        if chosen is not None:
            result["q_last"] = run["q"].tolist()
        if cfg.transfer_poses and task.actions == "fig8":
            result["transfer"] = transfer_scores(policy, task)
    elif task.kind == "untrained":
        policy = GreedyPolicy(task.policy, None, actions=task.actions)
    elif task.kind == "baseline":
        policy = _baseline_policy(task)
        if task.actions == "fig8":
            result["curve_score"] = _curve_score(
                _eval_all(policy, task, _arenas(task, final=False), cfg.curve_poses))
    else:
        raise ValueError(f"unknown benchmark task kind {task.kind!r}")
    result["final"] = _eval_all(policy, task, _arenas(task, final=True), cfg.poses)
    if "selected_step" in result and "final_last" not in result:
        result["final_last"] = {n: result["final"][n] for n in suite.target_names(cfg.quick)}
    return {"task": {**asdict(task), "config": asdict(cfg)}, "key": task.key, "result": result}


# --------------------------------------------------------------------------- analysis


def _wilcoxon(d: np.ndarray, alternative: str = "two-sided") -> float:
    """Wilcoxon signed-rank p value of the paired differences ``d`` (1.0 when all are 0)."""
    from scipy import stats

    d = np.asarray(d, dtype=np.float64)
    if d.size < 2 or not np.any(d != 0):
        return 1.0
    return float(stats.wilcoxon(d, alternative=alternative).pvalue)


def paired(a: np.ndarray, b: np.ndarray) -> dict[str, Any]:
    """Paired comparison of ``a`` against ``b`` (one value per seed index each).

    Returns ``{mean_diff, median_diff, ci95 (bootstrap of the mean difference), d_z, p}``;
    ``d_z`` is the mean difference over its standard deviation (0 when they do not vary).
    """

    d = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    sd = float(d.std(ddof=1)) if d.size > 1 else 0.0
    return {"mean_diff": float(d.mean()), "median_diff": float(np.median(d)),
            "ci95": bootstrap_ci(d, "mean"), "d_z": float(d.mean() / sd) if sd > 0 else 0.0,
            "p": _wilcoxon(d), "n": int(d.size)}


def ratio_test(num: np.ndarray, den: np.ndarray, bound: float = 0.95) -> dict[str, Any]:
    """Is ``mean(num) >= bound * mean(den)``? Ratio of means with a paired bootstrap interval.

    The interval resamples seed indices (pairs) with the fixed bootstrap generator; the test is
    the one-sided Wilcoxon signed-rank test of ``num - bound * den > 0``. The verdict is
    ``"shown"`` when the interval's lower end is >= ``bound``, ``"point estimate only"`` when
    the ratio is >= ``bound`` but the interval reaches below it, ``"missed"`` otherwise, and
    ``"undefined"`` when the denominator's mean is not positive.
    """

    x, y = np.asarray(num, dtype=np.float64), np.asarray(den, dtype=np.float64)
    if y.mean() <= 0:
        return {"ratio": None, "ci95": None, "p": None, "verdict": "undefined", "bound": bound}
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(0, x.size, size=(BOOTSTRAP_RESAMPLES, x.size))
    with np.errstate(divide="ignore", invalid="ignore"):
        boots = x[idx].mean(axis=1) / y[idx].mean(axis=1)
    boots = boots[np.isfinite(boots)]
    lo, hi = (float(v) for v in np.quantile(boots, [0.025, 0.975]))
    ratio = float(x.mean() / y.mean())
    verdict = "shown" if lo >= bound else ("point estimate only" if ratio >= bound else "missed")
    return {"ratio": ratio, "ci95": [lo, hi], "bound": bound,
            "p": _wilcoxon(x - bound * y, "greater"), "verdict": verdict}


def _scores(results: list[dict[str, Any]], kind: str, policy: str, actions: str,
            names: list[str], field: str = "progress") -> np.ndarray:
    rows = sorted((r for r in results if r["task"]["kind"] == kind and r["task"]["policy"] ==
                   policy and r["task"]["actions"] == actions), key=lambda r: r["key"])
    return np.array([np.mean([r["result"]["final"][n][field] for n in names]) for r in rows])


def _matrix(results: list[dict[str, Any]], kind: str, policy: str, actions: str,
            names: list[str], field: str = "progress") -> np.ndarray:
    """``(seeds, arenas)`` scores of one policy, rows in seed-index order."""
    rows = sorted((r for r in results if r["task"]["kind"] == kind and r["task"]["policy"] ==
                   policy and r["task"]["actions"] == actions), key=lambda r: r["key"])
    return np.array([[r["result"]["final"][n][field] for n in names] for r in rows])


def _ratio_ci(num: np.ndarray, den: np.ndarray) -> list[float] | None:
    """95 % interval of mean(num) / mean(den) over a hierarchical bootstrap of seeds and arenas
    (the same resampled seeds and arenas for both, so the pairing is kept)."""
    a, b = hierarchical_means(num), hierarchical_means(den)
    ok = b > 0
    if not ok.any():
        return None
    low, high = np.quantile(a[ok] / b[ok], [0.025, 0.975])
    return [float(low), float(high)]


def strongest(results: list[dict[str, Any]], names: list[str],
              comparators: list[str]) -> dict[str, Any]:
    """The learners against the strongest comparators, on the test arenas ``names``.

    The reference score ``R`` is the best table's mean score if it was run, else the strongest
    comparator's; the TOST margin is :data:`MARGIN_SHARE` x R. Per learner: its score as a
    fraction of R (hierarchical interval), TOST against the strongest comparator and against
    the best reflex, ``learner >= 0.9 R`` as non-inferiority of ``learner - 0.9 R``, the seeds
    below :data:`FAIL_SHARE` x R, and the seeds whose final score fell below
    :data:`KEEP_SHARE` of their best curve point.
    """
    mats = {c: _matrix(results, "baseline", c, "fig8", names) for c in comparators}
    means = {c: float(m.mean()) for c, m in mats.items()}
    best = max(comparators, key=lambda c: (means[c], c))
    reflexes = [c for c in comparators if c in REFLEXES]
    best_reflex = max(reflexes, key=lambda c: (means[c], c)) if reflexes else None
    ref = "best-table" if "best-table" in mats else best
    r_mat, r_mean = mats[ref], means[ref]
    margin = MARGIN_SHARE * abs(r_mean) if r_mean != 0 else 1.0
    out: dict[str, Any] = {
        "comparators": {c: {"mean": means[c], "ci95": hierarchical_ci(mats[c])}
                        for c in comparators},
        "strongest": best, "best_reflex": best_reflex, "reference": ref,
        "reference_mean": r_mean, "margin": margin, "learners": {}}
    if "best-constant" in mats and "best-table" in mats and means["best-table"] > 0:
        out["best_constant_share"] = means["best-constant"] / means["best-table"]
    for a in LEARNERS:
        m = _matrix(results, "train", a, "fig8", names)
        per_seed, ref_seed = m.mean(axis=1), r_mat.mean(axis=1)
        rows = sorted((r for r in results if r["task"]["kind"] == "train" and
                       r["task"]["policy"] == a and r["task"]["actions"] == "fig8"),
                      key=lambda r: r["key"])
        curves = [r["result"]["curve"] for r in rows]
        kept = [float(c[-1][1] / max(p[1] for p in c)) if max(p[1] for p in c) > 0 else 1.0
                for c in curves]
        # Without stopping, or when it chose the last checkpoint, the last table is the final.
        last = np.array([[r["result"].get("final_last", r["result"]["final"])[n]["progress"]
                          for n in names] for r in rows])
        row: dict[str, Any] = {
            "mean": float(m.mean()), "ci95": hierarchical_ci(m),
            "last_table_share_of_reference": float(last.mean() / r_mean) if r_mean > 0
            else None,
            "last_table_failed_seeds": int(np.sum(last.mean(axis=1) < FAIL_SHARE * ref_seed)),
            "selected_steps": [r["result"].get("selected_step") for r in rows],
            "share_of_reference": float(m.mean() / r_mean) if r_mean > 0 else None,
            "share_ci95": _ratio_ci(m, r_mat) if r_mean > 0 else None,
            "vs_strongest": tost(m - mats[best], margin),
            "at_least_090_reference": tost(m - 0.9 * r_mat, margin),
            "per_seed_share": (per_seed / ref_seed).tolist() if np.all(ref_seed > 0) else None,
            "failed_seeds": int(np.sum(per_seed < FAIL_SHARE * ref_seed)),
            "final_share_of_best_checkpoint": kept,
            "forgetting_seeds": int(sum(k < KEEP_SHARE for k in kept)), "seeds": int(len(m))}
        if best_reflex is not None:
            row["vs_best_reflex"] = tost(m - mats[best_reflex], margin)
        out["learners"][a] = row
    cf, fq = (_matrix(results, "train", a, "fig8", names) for a in ("cfql", "fql"))
    out["cfql_over_fql"] = {"ratio": float(cf.mean() / fq.mean()) if fq.mean() > 0 else None,
                            "ci95": _ratio_ci(cf, fq) if fq.mean() > 0 else None}
    return out


def _label(kind: str, policy: str) -> str:
    return {"train": policy, "untrained": f"{policy}-untrained"}.get(kind, policy)


def analyse(results: list[dict[str, Any]], cfg: BenchConfig) -> dict[str, Any]:
    """Summaries, curves and tests of the study (the ``benchmark`` block of metrics.json)."""

    targets = suite.target_names(cfg.quick)
    names = suite.suite_names(cfg.quick)
    bench = [r for r in results if r["key"].startswith("bench/")]
    policies = ([("train", a) for a in LEARNERS] + [("untrained", a) for a in LEARNERS]
                + [("baseline", b) for b in (*BASELINES, *cfg.comparators)])
    scores: dict[str, Any] = {}
    per_arena: dict[str, Any] = {}
    paper: dict[str, Any] = {}
    for kind, pol in policies:
        lab = _label(kind, pol)
        s = _scores(bench, kind, pol, "fig8", targets)
        scores[lab] = {"per_seed": s.tolist(), "summary": summarise(s),
                       "collisions": summarise(_scores(bench, kind, pol, "fig8", targets,
                                                       "collisions")),
                       "coverage": summarise(_scores(bench, kind, pol, "fig8", targets,
                                                     "coverage"))}
        rows = [r for r in bench if r["task"]["kind"] == kind and r["task"]["policy"] == pol
                and r["task"]["actions"] == "fig8"]
        evaluated = list(rows[0]["result"]["final"])
        per_arena[lab] = {n: {f: float(np.median(_scores(bench, kind, pol, "fig8", [n], f)))
                              for f in ("progress", "progress_median", "paper", "collisions",
                                        "coverage")} for n in evaluated}
        runs = cfg.poses * len(rows) * len(evaluated)
        paper[lab] = {
            "paper_reward": summarise(_scores(bench, kind, pol, "fig8", evaluated, "paper")),
            "ceiling_runs": int(sum(r["result"]["final"][n]["ceiling_runs"] for r in rows
                                    for n in evaluated)),
            "no_obstacle_runs": int(sum(r["result"]["final"][n]["no_obstacle_runs"]
                                        for r in rows for n in evaluated)),
            "runs": int(runs)}
    tests: dict[str, Any] = {"vs_untrained": {}, "vs_baselines": {}, "learners": {}}
    for a in LEARNERS:
        s = np.array(scores[a]["per_seed"])
        tests["vs_untrained"][a] = paired(s, np.array(scores[f"{a}-untrained"]["per_seed"]))
        tests["vs_baselines"][a] = {b: paired(s, np.array(scores[b]["per_seed"]))
                                    for b in BASELINES}
    for x, y in (("fql", "cfql"), ("fql", "ql"), ("cfql", "ql")):
        tests["learners"][f"{x}_vs_{y}"] = paired(np.array(scores[x]["per_seed"]),
                                                  np.array(scores[y]["per_seed"]))
    tests["cfql_vs_095_fql"] = ratio_test(np.array(scores["cfql"]["per_seed"]),
                                          np.array(scores["fql"]["per_seed"]))
    curves: dict[str, Any] = {}
    for a in LEARNERS:
        rows = sorted((r for r in bench if r["task"]["kind"] == "train" and
                       r["task"]["policy"] == a and r["task"]["actions"] == "fig8"),
                      key=lambda r: r["key"])
        pts = np.array([[p[1] for p in r["result"]["curve"]] for r in rows])
        steps = [p[0] for p in rows[0]["result"]["curve"]]
        curves[a] = {"steps": steps, "median": np.median(pts, axis=0).tolist(),
                     "ci95": [bootstrap_ci(pts[:, k], "median") for k in range(pts.shape[1])],
                     "per_seed": pts.tolist()}
    curves["baselines"] = {b: float(np.median([r["result"]["curve_score"] for r in bench
                                               if r["task"]["kind"] == "baseline" and
                                               r["task"]["policy"] == b and
                                               r["task"]["actions"] == "fig8"]))
                           for b in BASELINES}
    out: dict[str, Any] = {"config": asdict(cfg), "suite": names, "target_arenas": targets,
                           "validation_arenas": suite.validation_names(cfg.quick),
                           "scores": scores, "per_arena": per_arena, "paper_reward": paper,
                           "tests": tests, "curves": curves}
    if cfg.fig9:
        fig9: dict[str, Any] = {}
        for kind, pol in policies:
            if pol == "braitenberg" or pol in cfg.comparators:
                continue  # Run with the learners' own action set only.
            s = _scores(bench, kind, pol, "fig9", targets)
            fig9[_label(kind, pol)] = {"per_seed": s.tolist(), "summary": summarise(s)}
        fig9_tests = {a: paired(np.array(fig9[a]["per_seed"]),
                                np.array(fig9[f"{a}-untrained"]["per_seed"])) for a in LEARNERS}
        out["fig9"] = {"scores": fig9, "vs_untrained": fig9_tests}
    comparators = [b for b in (*BASELINES, *cfg.comparators)]
    out["strongest"] = strongest(bench, targets, comparators)
    out["searches"] = {}
    for name in cfg.comparators:
        if name in best_table.KINDS.values():
            r = search_result(name, cfg)
            out["searches"][name] = {"best": r["best"], "training_score": r["best_score"],
                                     "quantiles": r["quantiles"], "setting": r["setting"]}
    if cfg.transfer_poses:
        out["transfer"] = {"arenas": transfer_arenas(cfg.quick), "poses": cfg.transfer_poses,
                           "learners": _transfer(bench)}
    out["targets"] = targets_of(out)
    return out


def targets_of(b: dict[str, Any]) -> list[dict[str, Any]]:
    """The benchmark's targets, each judged on the lower end of a 95 % interval.

    ``value`` is that lower end (of the paired difference, or of the CFQL / FQL ratio), so a
    target is met only when the interval clears the threshold, not just the point estimate;
    ``detail`` holds the rest.
    """
    t = b["tests"]
    rows = []
    for a in LEARNERS:
        lows = {x: t["vs_baselines"][a][x]["ci95"][0] for x in ("spin", "forward", "random")}
        worst = min(lows.values())
        rows.append({
            "name": f"{a} above spin, forward and random (lowest end of the paired 95 % "
                    "intervals)", "value": worst, "op": ">", "threshold": 0.0,
            "met": bool(worst > 0), "detail": {x: t["vs_baselines"][a][x] for x in lows}})
        d = t["vs_untrained"][a]
        rows.append({"name": f"{a} above its untrained policy (lower end of the paired 95 % "
                             "interval)", "value": d["ci95"][0], "op": ">", "threshold": 0.0,
                     "met": bool(d["ci95"][0] > 0), "detail": d})
    rows += _strongest_targets(b["strongest"])
    if b.get("transfer"):
        ratios = [v for r in b["transfer"]["learners"].values() for v in r["ratio"]
                  if v is not None]
        if ratios:
            med, low = float(np.median(ratios)), float(min(ratios))
            rows.append({"name": "learned OA policies, median MuJoCo / cfql score ratio",
                         "value": med, "op": ">=", "threshold": 0.9, "met": med >= 0.9,
                         "detail": b["transfer"]["learners"]})
            rows.append({"name": "learned OA policies, lowest MuJoCo / cfql score ratio",
                         "value": low, "op": ">=", "threshold": 0.75, "met": low >= 0.75,
                         "detail": None})
    r = t["cfql_vs_095_fql"]
    low = r["ci95"][0] if r["ci95"] else None
    rows.append({"name": "CFQL / FQL on the progress score (lower end of the paired 95 % "
                         "interval)", "value": low, "op": ">=", "threshold": r["bound"],
                 "met": r["verdict"] == "shown", "detail": r})
    return rows


def _strongest_targets(st: dict[str, Any]) -> list[dict[str, Any]]:
    """The targets judged against the strongest comparators (hierarchical intervals, TOST)."""
    rows = []
    ref, margin = st["reference"], st["margin"]
    for a in ("fql", "cfql"):
        row = st["learners"][a]
        if "vs_best_reflex" in row:
            d = row["vs_best_reflex"]
            rows.append({"name": f"{a} non-inferior to the best reflex ({st['best_reflex']}; "
                                 f"TOST margin {margin:.1f}, lower end of the 90 % interval "
                                 "of the mean difference)", "value": d["ci90"][0], "op": ">",
                         "threshold": -margin, "met": d["non_inferior"], "detail": d})
        d = row["at_least_090_reference"]
        rows.append({"name": f"{a} >= 90 % of {ref} (TOST margin {margin:.1f} on {a} - 0.9 x "
                             f"{ref})", "value": d["ci90"][0], "op": ">", "threshold": -margin,
                     "met": d["non_inferior"], "detail": d})
    for a in LEARNERS:
        row = st["learners"][a]
        allowed = row["seeds"] // 20
        rows.append({"name": f"{a} seeds below {FAIL_SHARE:.0%} of {ref} (at most 1 in 20)",
                     "value": row["failed_seeds"], "op": "<=", "threshold": allowed,
                     "met": row["failed_seeds"] <= allowed, "detail": row["per_seed_share"]})
        rows.append({"name": f"{a} seeds whose final score is below {KEEP_SHARE:.0%} of their "
                             "best checkpoint", "value": row["forgetting_seeds"], "op": "<=",
                     "threshold": 0, "met": row["forgetting_seeds"] == 0,
                     "detail": row["final_share_of_best_checkpoint"]})
    r = st["cfql_over_fql"]
    low = r["ci95"][0] if r["ci95"] else None
    rows.append({"name": "CFQL / FQL on the test arenas (lower end of the hierarchical 95 % "
                         "interval over seeds and arenas)", "value": low, "op": ">=",
                 "threshold": 0.95, "met": bool(low is not None and low >= 0.95), "detail": r})
    if "best_constant_share" in st:
        v = st["best_constant_share"]
        rows.append({"name": "best constant command / best table", "value": v, "op": "<",
                     "threshold": 0.5, "met": bool(v < 0.5), "detail": None})
    return rows
