"""The whole reproduction: tasks → results → metrics, figures, replays and report.

:func:`reproduce` is what ``cfql reproduce`` runs. It builds the task list from a
:class:`ReproConfig`, runs it on the chosen executor, and writes into a staging folder next to
``out`` that replaces ``out`` as a whole, in one rename, only when everything is written
(:func:`cfql.fileio.published_dir`), so an interrupted run leaves ``out`` as it was. A lock
beside ``out`` makes a second run into the same folder fail at once. Every output except
``timing.json`` and the "Run" section of the report is a function of the configuration alone.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cfql.benchmark.seek import SeekTask, analyse_seek
from cfql.benchmark.study import analyse
from cfql.benchmark.study import build_tasks as bench_tasks
from cfql.errors import InputError
from cfql.experiments import figures as F
from cfql.experiments.executors import run_tasks
from cfql.experiments.metrics import AVOID_AGENTS, NAV_AGENTS, build_metrics, group
from cfql.experiments.planner import scene_from_arena
from cfql.experiments.tasks import LEARNERS, Task, run_task
from cfql.fileio import (
    atomic_write_bytes,
    check_replaceable,
    dumps_json,
    out_lock,
    published_dir,
)

#: What a run writes into ``--out``: a folder holding only these may be replaced whole.
OUTPUT_NAMES = frozenset(
    {"metrics.json", "runs.json", "report.md", "report.html", "timing.json", "figures"}
)
#: Seeds of a full run and of ``--quick``.
DEFAULT_SEEDS = 20
QUICK_SEEDS = 3
#: Learning iterations of the avoid and seek experiments (paper: 500 / 1000).
LEARN_STEPS = 1000
#: Navigation step budget (control steps of 32 ms, so 320 s) of a full run and of ``--quick``.
#: Measured (docs/controller.md, 100 seeds per start, ``bench``-style batch): FQL reached from all
#: 3 starts in 93 % of seeds within 6000 steps, 99 % within 10000 and 100 % within 20000; CFQL
#: 93 / 99 / 100 %. Most runs that reach do so within 2000 steps; the budget is for the few that
#: explore a shadowed pocket of the arena for long.
NAV_MAX_STEPS = 10000
QUICK_NAV_MAX_STEPS = 10000
#: Start used for the GIF replays (0-based).
REPLAY_START = 0


@dataclass(frozen=True)
class ReproConfig:
    """What a reproduction runs.

    Attributes:
        arena: Path of the arena TOML file.
        seeds: Seeds per experiment (N).
        learn_steps: Iterations of each learning run (control steps).
        nav_max_steps: Step budget of each navigation run (control steps of 32 ms).
        quick: Whether this is a ``--quick`` run (recorded in the outputs).
        bench_steps: A test knob: shrinks the benchmark and the seek study (``None``: their
            full or quick budgets).
    """

    arena: str
    seeds: int = DEFAULT_SEEDS
    learn_steps: int = LEARN_STEPS
    nav_max_steps: int = NAV_MAX_STEPS
    quick: bool = False
    bench_steps: int | None = None

    def bench_config(self) -> Any:
        """The benchmark study's configuration (:class:`cfql.benchmark.study.BenchConfig`).

        ``bench_steps`` (a test knob) shrinks it to that many training steps, 3 poses of 100
        steps and the quick suite.
        """
        from cfql.benchmark.study import BenchConfig

        if self.bench_steps is not None:
            return BenchConfig(seeds=self.seeds, train_steps=self.bench_steps,
                               checkpoint_every=max(1, self.bench_steps // 2), poses=3,
                               eval_steps=100, curve_poses=2, quick=True)
        if self.quick:
            return BenchConfig.quick_config(seeds=self.seeds)
        return BenchConfig(seeds=self.seeds)

    def seek_config(self) -> Any:
        """The learned-seek study's configuration (:class:`cfql.benchmark.seek.SeekConfig`)."""
        from cfql.benchmark.seek import SeekConfig

        if self.bench_steps is not None:
            return SeekConfig(seeds=self.seeds, episodes=2, episode_steps=50, test_poses=3,
                              eval_steps=50, figure_steps=50)
        if self.quick:
            return SeekConfig.quick_config(seeds=self.seeds)
        return SeekConfig(seeds=self.seeds)


def build_tasks(cfg: ReproConfig, n_starts: int) -> list[Any]:
    """Every run of the reproduction, as independent tasks."""
    tasks: list[Any] = [Task("plan", "planner", cfg.arena, start=s) for s in range(n_starts)]
    tasks += bench_tasks(cfg.bench_config())
    seek = cfg.seek_config()
    tasks += [SeekTask(i, seek) for i in range(seek.seeds)]
    for i in range(cfg.seeds):
        for a in AVOID_AGENTS:
            tasks.append(Task("learn", a, cfg.arena, "avoid", seed_index=i, steps=cfg.learn_steps))
        tasks.append(Task("learn", "ql", cfg.arena, "seek", seed_index=i, steps=cfg.learn_steps))
        for a in NAV_AGENTS:
            for s in range(n_starts):
                tasks.append(
                    Task("navigate", a, cfg.arena, start=s, seed_index=i, steps=cfg.nav_max_steps)
                )
    return tasks


def _pick(runs: list[dict[str, Any]], seed_index: int, start: int = -1) -> dict[str, Any]:
    for r in runs:
        if r["task"]["seed_index"] == seed_index and r["task"]["start"] == start:
            return r
    raise KeyError((seed_index, start))


@dataclass
class _Figures:
    """What every figure of the paper's experiments draws from, and what they produce."""

    g: dict[tuple[str, str, str], list[dict[str, Any]]]
    metrics: dict[str, Any]
    scene: Any
    starts: list[tuple[float, float, float]]
    fig_dir: Path
    data: dict[str, Any]
    captions: dict[str, str]

    def optimum(self, s: int) -> Any:
        return self.metrics["optimum"][f"start{s}"]["waypoints"]

    def median_learn_run(self, agent: str, behaviour: str) -> tuple[dict[str, Any], int]:
        idx = self.metrics["agents"][agent][behaviour]["median_seed_index"]
        return _pick(self.g[("learn", agent, behaviour)], idx)["result"], idx

    def median_nav_run(self, agent: str, s: int) -> tuple[dict[str, Any], int]:
        per = self.metrics["agents"][agent]["navigation"]["per_start"][f"start{s}"]
        idx = per["median_seed_index"]
        return _pick(self.g[("navigate", agent, "")], idx, s)["result"], idx


#: The paper's figure numbers of each learner: (OA reward per iteration, first trajectory).
PAPER_FIGURES = {"ql": (11, 15), "fql": (18, 20), "cfql": (23, 25)}


def _avoid_figures(f: _Figures, agent: str, fig: int) -> None:
    """Paper Figs. 11-12, 18-19, 23-24: the median-seed OA learning run of one learner."""
    run, idx = f.median_learn_run(agent, "avoid")
    n = 1000 if agent == "fql" else 500
    lab, own = F.AGENT_LABELS[agent], agent == "cfql"
    name = f"fig{fig}_{agent}_avoid_rewards"
    f.data[name] = F.rewards_figure(
        f.fig_dir, name, run["rewards"][:n],
        f"{lab} obstacle avoidance: reward per iteration (seed index {idx}, median seed)",
        "reward (CFQL own scale)" if own else "reward (QL/FQL scale)",
        [0, 1, 2] if own else [-1, 0, 1])
    f.captions[name] = (f"Paper Fig. {fig}: {lab} OA reward per iteration, first {n} "
                        f"iterations, median-seed run (seed index {idx}).")
    name = f"fig{fig + 1}_{agent}_avoid_accumulated"
    series = {"paper scale (-1/0/+1)": run["rewards_paper_scale"][:n]}
    if own:
        series = {"CFQL own scale (0/1/2)": run["rewards"][:n], **series}
    f.data[name] = F.accumulated_figure(
        f.fig_dir, name, series,
        f"{lab} obstacle avoidance: accumulated reward (seed index {idx}, median seed)",
        "accumulated reward")
    f.captions[name] = (f"Paper Fig. {fig + 1}: {lab} accumulated OA reward, first {n} "
                        f"iterations, median-seed run (seed index {idx}).")


def _trajectory_figures(f: _Figures, agent: str, fig: int) -> None:
    """Paper Figs. 15-17, 20-22, 25-27: one learner's median-seed run from each start."""
    lab = F.AGENT_LABELS[agent]
    for s in range(len(f.starts)):
        nav, idx = f.median_nav_run(agent, s)
        name = f"fig{fig + s}_{agent}_trajectory_start{s}"
        outcome = "reached" if nav["reached"] else "NOT reached"
        f.data[name] = F.trajectory_figure(
            f.fig_dir, name, f.scene, f.starts, nav,
            f"{lab} navigation from start {s}: {outcome}, {nav['steps']} steps, "
            f"{nav['path_length_m']:.2f} m\n(seed index {idx}, the median seed by steps)",
            f.optimum(s))
        f.captions[name] = (f"Paper Fig. {fig + s}: {lab} trajectory from start {s}, "
                            f"median-seed run by steps (seed index {idx}); trail coloured by "
                            f"the active behaviour; dotted: shortest path.")


def _seek_paper_figures(f: _Figures) -> None:
    """The QL search-target learning run in the paper's setting (prior on, arena's starts)."""
    run, idx = f.median_learn_run("ql", "seek")
    f.data["seek_shipped_start_rewards"] = F.rewards_figure(
        f.fig_dir, "seek_shipped_start_rewards", run["rewards_paper_scale"],
        f"QL search target: reward per iteration (seed index {idx}, median seed)",
        "reward (-2/-1/+2)", [-2, -1, 2])
    f.captions["seek_shipped_start_rewards"] = (
        f"QL search-target learning run from the arena's starts with the hand-written "
        f"phototactic prior on (the paper's setting; Fig. 13 below uses a start with the light "
        f"in view and the prior off), 1000 iterations, median-seed run (seed index {idx}).")
    f.data["seek_shipped_start_accumulated"] = F.accumulated_figure(
        f.fig_dir, "seek_shipped_start_accumulated", {"seek reward": run["rewards_paper_scale"]},
        f"QL search target: accumulated reward (seed index {idx}, median seed)",
        "accumulated reward")
    f.captions["seek_shipped_start_accumulated"] = (
        f"Accumulated reward of the same run (seed index {idx}), prior on.")


def _comparison_figures(f: _Figures) -> None:
    """Every agent and baseline together: accumulated OA reward, trajectories, navigation."""
    curves = {a: np.array([r["result"]["rewards_paper_scale"]
                           for r in f.g[("learn", a, "avoid")]]) for a in AVOID_AGENTS}
    f.data["cmp_avoid_accumulated"] = F.band_figure(
        f.fig_dir, "cmp_avoid_accumulated", curves,
        f"Accumulated OA reward (paper's reward) over {f.metrics['config']['seeds']} seeds",
        "accumulated reward (QL/FQL scale)")
    f.captions["cmp_avoid_accumulated"] = (
        "Accumulated obstacle-avoidance reward (the paper's) of every agent and baseline on "
        f"the QL/FQL scale: median over seeds and a band "
        f"({f.data['cmp_avoid_accumulated']['band']}). The constant pivot reaches the ceiling: "
        "this reward does not show learning.")
    for s in range(len(f.starts)):
        runs = {a: f.median_nav_run(a, s)[0] for a in NAV_AGENTS}
        name = f"cmp_trajectories_start{s}"
        f.data[name] = F.overlay_figure(f.fig_dir, name, f.scene, f.starts, runs,
                                        f"All agents from start {s} (median-seed runs)",
                                        f.optimum(s))
        f.captions[name] = (f"Trajectories of every agent from start {s}, each its median-seed "
                            f"run by steps; dotted: shortest collision-free path.")
    f.data["cmp_navigation_bars"] = F.bars_figure(
        f.fig_dir, "cmp_navigation_bars",
        {a: f.metrics["agents"][a]["navigation"] for a in NAV_AGENTS})
    f.captions["cmp_navigation_bars"] = (
        "Navigation over all starts and seeds: success rate (Wilson 95 % CI), median path "
        "length / shortest path and median turning of the runs that reached the target "
        "(bootstrap 95 % CI).")


def make_figures(
    results: list[dict[str, Any]], metrics: dict[str, Any], arena: Any, fig_dir: Path
) -> dict[str, Any]:
    """All figures of the paper's experiments into ``fig_dir``; returns the plotted numbers and
    each figure's caption, in the report's order."""
    f = _Figures(group(results), metrics, scene_from_arena(arena),
                 [tuple(s) for s in arena.starts], fig_dir, {}, {})
    for agent, (f_rew, f_traj) in PAPER_FIGURES.items():
        _avoid_figures(f, agent, f_rew)
        _trajectory_figures(f, agent, f_traj)
    _seek_paper_figures(f)
    _comparison_figures(f)
    return {"data": f.data, "captions": f.captions}


def make_benchmark_figures(metrics: dict[str, Any], fig_dir: Path,
                           captions: dict[str, str]) -> dict[str, Any]:
    """The benchmark's and the learned search target's figures; fills ``captions``."""
    from cfql.experiments import bench_figures as B

    bench, seek = metrics["benchmark"], metrics["seek_learned"]
    n = bench["config"]["seeds"]
    data: dict[str, Any] = {}
    data["bench_learning_curves"] = B.curves_figure(fig_dir, "bench_learning_curves",
                                                    bench["curves"], n)
    captions["bench_learning_curves"] = (
        "Learning curves on the progress benchmark: every 2000 training steps the frozen greedy "
        "policy is evaluated on a medium and a high density generated arena it never trained "
        "in; dashed: the baselines on the same poses.")
    data["bench_scores"] = B.scores_figure(
        fig_dir, "bench_scores", bench["scores"],
        f"Progress score of every policy, one dot per seed ({n} seeds)")
    captions["bench_scores"] = (
        "Progress score (mean over the medium and high density generated arenas of the mean "
        "over random poses, 1000 steps each) of each trained learner, its untrained policy and "
        "the baselines; bars: medians.")
    data.update(B.seek_figures(fig_dir, seek["figure"], seek["config"]["seeds"]))
    captions["fig13_ql_seek_rewards"] = (
        "Paper Fig. 13 in a setting where the light can be found (start 0.2-0.45 m from the "
        "light, in view): seek reward per iteration of a learning run, mean over seeds, for the "
        "learner trained with its phototactic prior off, the untrained learner (prior off) and "
        "the untrained learner with the hand-written prior.")
    captions["fig14_ql_seek_accumulated"] = (
        "Paper Fig. 14 in the same setting: accumulated seek reward, median over seeds.")
    return data


def make_replays(
    results: list[dict[str, Any]],
    metrics: dict[str, Any],
    arena: Any,
    fig_dir: Path,
    robot_radius_m: float,
) -> dict[str, str]:
    """One GIF replay per learner from start ``REPLAY_START``; returns file → caption."""
    from cfql.experiments.replay import write_gif

    g = group(results)
    scene = scene_from_arena(arena)
    out = {}
    for a in LEARNERS:
        per = metrics["agents"][a]["navigation"]["per_start"][f"start{REPLAY_START}"]
        idx = per["median_seed_index"]
        run = _pick(g[("navigate", a, "")], idx, REPLAY_START)["result"]
        name = f"replay_{a}_start{REPLAY_START}.gif"
        write_gif(
            fig_dir / name,
            scene,
            run,
            robot_radius_m,
            f"{F.AGENT_LABELS[a]} from start {REPLAY_START}, seed index {idx}",
        )
        out[name] = (
            f"{F.AGENT_LABELS[a]} navigating from start {REPLAY_START} "
            f"(median-seed run, seed index {idx})."
        )
    return out


def run_summaries(results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per-run scalars (no trajectories or reward lists), for ``runs.json``."""
    out = []
    for r in results:
        res = r["result"]
        row = {"key": r["key"], "seed": r["seed"], **{k: r["task"][k] for k in ("kind", "agent")}}
        for k in (
            "reached",
            "steps",
            "path_length_m",
            "turning_rad",
            "collisions",
            "accumulated_paper_scale",
            "length_m",
        ):
            if k in res:
                row[k] = res[k]
        out.append(row)
    return out


def _check_out(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {out} must be a directory (got an existing file)")
    parent = out.parent if not out.exists() else out
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"--out: {out} is not writable (checked {parent})")


def reproduce(
    cfg: ReproConfig,
    out: str | os.PathLike[str],
    executor: str = "local",
    jobs: int | None = None,
    ray_address: str | None = None,
    progress: Callable[[Task], None] | None = None,
    command: str = "cfql reproduce",
    on_total: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Run the reproduction and write every output into ``out``; return the metrics.

    Args:
        cfg: What to run.
        out: Output folder, replaced as a whole when the run has written everything (it must
            be new, empty, or hold a previous run's results).
        executor: ``"local"`` or ``"ray"``.
        jobs: Local worker processes (default: all cores; 1 runs in this process).
        ray_address: Ray cluster address (``None``: start a local Ray).
        progress: Called with each finished task.
        command: The command line, recorded in the report.
        on_total: Called once with the number of progress units (tasks + 1 for rendering).
    """
    from cfql.experiments.report import write_report
    from cfql.sim import SimParams, load_arena

    t0 = time.monotonic()
    out = Path(out)
    _check_out(out)
    if cfg.seeds < 1:
        raise InputError(f"--seeds must be >= 1 (got {cfg.seeds})")
    arena = load_arena(cfg.arena)
    if not arena.starts:
        raise InputError(f"{cfg.arena}: starts must hold at least one start (got none)")
    tasks = build_tasks(cfg, len(arena.starts))
    # Plan first, here: it takes a fraction of a second and rejects an arena whose goal no
    # start can reach before any learning runs.
    plan_tasks = [t for t in tasks if isinstance(t, Task) and t.kind == "plan"]
    plans = [run_task(t) for t in plan_tasks]
    radius = float(SimParams().robot_radius_m)
    for p in plans:
        if not p["result"]["reachable"]:
            raise InputError(
                f"{cfg.arena}: starts[{p['task']['start']}] must have a collision-free path to "
                f"the goal circle for a robot of radius {radius} m (got none)"
            )
    if on_total:
        on_total(len(tasks) + 1)  # The last unit is drawing the figures and the report.
    if progress:
        for t in plan_tasks:
            progress(t)
    existed = out.exists()
    held = contextlib.ExitStack()
    try:
        held.enter_context(out_lock(out))
        check_replaceable(out, OUTPUT_NAMES)
        rest = run_tasks(
            [t for t in tasks if t not in plan_tasks],
            executor=executor,
            jobs=jobs,
            ray_address=ray_address,
            progress=progress,
        )
        results = sorted(plans + rest, key=lambda r: r["key"])
        repo_root = Path(__file__).resolve().parents[3]
        paper_runs = [r for r in results if not r["key"].startswith(("bench/", "seek-study/"))]
        metrics = build_metrics(paper_runs, asdict(cfg), repo_root)
        metrics["benchmark"] = analyse(results, cfg.bench_config())
        metrics["seek_learned"] = analyse_seek(results, cfg.seek_config())
        metrics["targets"] = (metrics["benchmark"]["targets"]
                              + [metrics["seek_learned"]["target"]] + metrics["targets"])
        with published_dir(out, OUTPUT_NAMES) as stage:
            fig_dir = stage / "figures"
            fig_dir.mkdir()
            figs = make_figures(paper_runs, metrics, arena, fig_dir)
            figs["data"].update(make_benchmark_figures(metrics, fig_dir, figs["captions"]))
            replays = make_replays(
                paper_runs, metrics, arena, fig_dir, float(SimParams().robot_radius_m)
            )
            atomic_write_bytes(fig_dir / "data.json", dumps_json(figs["data"]))
            atomic_write_bytes(stage / "metrics.json", dumps_json(metrics))
            atomic_write_bytes(stage / "runs.json", dumps_json(run_summaries(paper_runs)))
            wall = time.monotonic() - t0
            timing = {
                "wall_time_s": round(wall, 1),
                "tasks": len(tasks),
                "executor": executor,
                "jobs": jobs if jobs is not None else os.cpu_count(),
                "command": command,
            }
            write_report(stage, metrics, figs["captions"], replays, timing)
            if progress:
                progress(Task("render", "report", cfg.arena))
            atomic_write_bytes(
                stage / "timing.json", (json.dumps(timing, indent=1) + "\n").encode()
            )
    except BaseException:
        if not existed:
            with contextlib.suppress(OSError):
                out.rmdir()  # Only succeeds if still empty: nothing of ours is left behind.
        raise
    finally:
        held.close()
    return metrics
