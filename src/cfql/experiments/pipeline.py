"""The whole reproduction: tasks → results → metrics, figures, replays and report.

:func:`reproduce` is what ``cfql reproduce`` runs. It builds the task list from a
:class:`ReproConfig` and runs it on the chosen executor, which draws the figures and replays
too, as render tasks (:mod:`cfql.experiments.render`) queued as soon as the runs they draw are
in. It writes into a staging folder next to ``out`` that replaces ``out`` as a whole, in one
rename, only when everything is written (:func:`cfql.fileio.published_dir`), so an interrupted
run leaves ``out`` as it was. A lock beside ``out`` makes a second run into the same folder fail
at once. Every output except ``timing.json`` and the "Run" section of the report is a function
of the configuration alone.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from cfql.benchmark.seek import SeekTask, analyse_seek
from cfql.benchmark.study import analyse
from cfql.benchmark.study import build_tasks as bench_tasks
from cfql.benchmark.study import prepare as prepare_searches
from cfql.errors import InputError
from cfql.experiments.adapt import AdaptTask, AdaptWaves, task_count
from cfql.experiments.adapt import figure as figure_adapt
from cfql.experiments.executors import Executor, open_executor
from cfql.experiments.figure_plan import (
    benchmark_render_tasks,
    paper_render_tasks,
    render_task_count,
)
from cfql.experiments.metrics import AVOID_AGENTS, NAV_AGENTS, build_metrics
from cfql.experiments.render import RenderTask, collect_data, run_render_task, write_rendered
from cfql.experiments.tasks import Task, run_task
from cfql.fileio import (
    atomic_write_bytes,
    check_replaceable,
    dumps_json,
    out_lock,
    published_dir,
)

#: Agents whose navigation is also run in MuJoCo (the learners).
TRANSFER_AGENTS = ("ql", "fql", "cfql")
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
        transfer: Also run the learners' navigation and score the benchmark's learned
            policies in MuJoCo (the report's "Does it transfer?"); needs the mujoco package.
        robot: The robot variant of the paper's learn and navigate runs (a shipped name or a
            robot file, :mod:`cfql.sim.robot`); the benchmark and the seek study run the
            nominal robot. Recorded in ``config`` unless ``"nominal"``.
    """

    arena: str
    seeds: int = DEFAULT_SEEDS
    learn_steps: int = LEARN_STEPS
    nav_max_steps: int = NAV_MAX_STEPS
    quick: bool = False
    bench_steps: int | None = None
    transfer: bool = True
    robot: str = "nominal"

    def bench_config(self) -> Any:
        """The benchmark study's configuration (:class:`cfql.benchmark.study.BenchConfig`).

        ``bench_steps`` (a test knob) shrinks it to that many training steps, 3 poses of 100
        steps and the quick suite.
        """
        from cfql.benchmark.study import BenchConfig

        off = {} if self.transfer else {"transfer_poses": 0}
        if self.bench_steps is not None:
            return BenchConfig(seeds=self.seeds, train_steps=self.bench_steps,
                               checkpoint_every=max(1, self.bench_steps // 2), poses=3,
                               eval_steps=100, curve_poses=2, quick=True, search="tiny",
                               **({"transfer_poses": 2} | off))
        if self.quick:
            return replace(BenchConfig.quick_config(seeds=self.seeds), **off)
        return BenchConfig(seeds=self.seeds, **off)

    def seek_config(self) -> Any:
        """The learned-seek study's configuration (:class:`cfql.benchmark.seek.SeekConfig`)."""
        from cfql.benchmark.seek import SeekConfig

        if self.bench_steps is not None:
            return SeekConfig(seeds=self.seeds, episodes=2, episode_steps=50, test_poses=3,
                              eval_steps=50, figure_steps=50)
        if self.quick:
            return SeekConfig.quick_config(seeds=self.seeds)
        return SeekConfig(seeds=self.seeds)

    def adapt_config(self) -> Any:
        """The robot-variant study's configuration (:class:`cfql.experiments.adapt.AdaptConfig`,
        the report's "What learning is for"): the 20-seed run (``seeds`` >= 20, not quick)
        every variant with ``cfql adapt``'s defaults; ``--quick`` and fewer seeds a few
        variants (:data:`cfql.experiments.adapt.REPRODUCE_QUICK_VARIANTS`) with the budgets of
        ``cfql adapt --quick`` and at most 2 seed indices; ``bench_steps`` (a test knob) two
        variants and tiny budgets."""
        from cfql.experiments import adapt as A

        if self.bench_steps is not None:
            return A.AdaptConfig(
                variants=("nominal", "left-motor-reversed"), seeds=min(self.seeds, 2),
                learners=("fql", "cfql"), online=("cfql",), nominal_steps=self.bench_steps,
                online_steps=self.bench_steps, checkpoint_every=max(1, self.bench_steps // 2),
                poses=2, curve_poses=2, eval_steps=40, quick=True, search="tiny")
        if self.quick or self.seeds < DEFAULT_SEEDS:
            return replace(A.AdaptConfig.reproduce_quick_config(), seeds=min(self.seeds, 2))
        return replace(A.AdaptConfig(), seeds=min(self.seeds, A.AdaptConfig.seeds))


def build_tasks(cfg: ReproConfig, n_starts: int) -> list[Any]:
    """Every run of the reproduction, as independent tasks."""
    tasks: list[Any] = [Task("plan", "planner", cfg.arena, start=s) for s in range(n_starts)]
    tasks += bench_tasks(cfg.bench_config())
    seek = cfg.seek_config()
    tasks += [SeekTask(i, seek) for i in range(seek.seeds)]
    for i in range(cfg.seeds):
        for a in AVOID_AGENTS:
            tasks.append(Task("learn", a, cfg.arena, "avoid", seed_index=i, steps=cfg.learn_steps,
                              robot=cfg.robot))
        tasks.append(Task("learn", "ql", cfg.arena, "seek", seed_index=i, steps=cfg.learn_steps,
                          robot=cfg.robot))
        for a in NAV_AGENTS:
            for s in range(n_starts):
                tasks.append(Task("navigate", a, cfg.arena, start=s, seed_index=i,
                                  steps=cfg.nav_max_steps, robot=cfg.robot))
        for a in TRANSFER_AGENTS if cfg.transfer else ():
            for s in range(n_starts):  # The same runs in MuJoCo: does it transfer?
                tasks.append(Task("navigate", a, cfg.arena, start=s, seed_index=i,
                                  steps=cfg.nav_max_steps, engine="mujoco", robot=cfg.robot))
    return tasks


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


#: How figures are drawn: ``"parallel"`` as tasks on the executor, overlapping the runs still
#: going; ``"serial"`` one after another in this process after every run (the path of earlier
#: versions, kept for the benchmark that compares the two).
RENDER_MODES = ("parallel", "serial")


@dataclass
class _Outcome:
    """Everything the runs and the drawing produced, before it is written."""

    results: list[dict[str, Any]]
    paper_metrics: dict[str, Any] = field(default_factory=dict)
    bench_metrics: dict[str, Any] = field(default_factory=dict)
    adapt: Any = None  # The robot-variant study's waves (cfql.experiments.adapt.AdaptWaves).
    render_tasks: list[RenderTask] = field(default_factory=list)
    rendered: dict[str, dict[str, Any]] = field(default_factory=dict)
    captions: dict[str, str] = field(default_factory=dict)
    replays: dict[str, str] = field(default_factory=dict)
    runs_done_s: float = 0.0  # Monotonic clock when the last run finished (s).


def _run_and_render(
    cfg: ReproConfig,
    arena: Any,
    plans: list[dict[str, Any]],
    tasks: list[Any],
    ex: Executor,
    progress: Callable[[Any], None] | None,
    render: str,
) -> _Outcome:
    """Run ``tasks`` on ``ex`` and queue each wave of figures once the runs it draws are in.

    The paper's runs are submitted before the benchmark's, so their figures are drawn while the
    benchmark still trains; render tasks go ahead of runs still waiting. The robot-variant
    study (:class:`cfql.experiments.adapt.AdaptWaves`) runs on the same workers, its results
    kept apart from the runs; its second wave goes ahead of the runs still waiting.
    """
    from cfql.sim import SimParams

    paper = [t for t in tasks if isinstance(t, Task)]
    bench = [t for t in tasks if not isinstance(t, Task)]
    waiting = {"paper": {t.key for t in paper}, "bench": {t.key for t in bench}}
    o = _Outcome(list(plans), adapt=AdaptWaves(cfg.adapt_config()))
    bench_caps: dict[str, str] = {}

    def advance(wave: str) -> None:
        done = sorted(o.results, key=lambda r: r["key"])
        if wave == "paper":
            runs = [r for r in done if not r["key"].startswith(("bench/", "seek-study/"))]
            config = {k: v for k, v in asdict(cfg).items()
                      if not (k == "robot" and v == "nominal")}  # Unchanged without a variant.
            o.paper_metrics = build_metrics(runs, config, Path(__file__).resolve().parents[3])
            new, o.captions, o.replays = paper_render_tasks(
                runs, o.paper_metrics, arena, float(SimParams().robot_radius_m))
        else:
            o.bench_metrics = {"benchmark": analyse(done, cfg.bench_config()),
                               "seek_learned": analyse_seek(done, cfg.seek_config())}
            new, caps = benchmark_render_tasks(o.bench_metrics)
            bench_caps.update(caps)
        o.render_tasks += new
        if render == "parallel":
            ex.submit(new, first=True)

    ex.submit(paper)
    ex.submit(o.adapt.start())
    ex.submit(bench)
    for wave in ("paper", "bench"):
        if not waiting[wave]:
            advance(wave)
    for task, result in ex.completed():
        if isinstance(task, RenderTask):
            o.rendered[task.key] = result
        elif isinstance(task, AdaptTask):  # Kept apart: not a run of the paper or benchmark.
            ex.submit(o.adapt.done(result), first=True)  # Its long runs ahead of short ones.
        else:
            o.results.append(result)
            wave = "paper" if isinstance(task, Task) else "bench"
            waiting[wave].discard(task.key)
            if not waiting[wave]:
                advance(wave)
        if (not isinstance(task, RenderTask) and not waiting["paper"] and not waiting["bench"]
                and o.adapt.doc is not None):
            o.runs_done_s = time.monotonic()
        if progress:
            progress(task)
    o.captions.update(bench_caps)  # The report's order: the paper's figures, then the benchmark's.
    return o


def reproduce(
    cfg: ReproConfig,
    out: str | os.PathLike[str],
    executor: str = "local",
    jobs: int | None = None,
    ray_address: str | None = None,
    progress: Callable[[Any], None] | None = None,
    command: str = "cfql reproduce",
    on_total: Callable[[int], None] | None = None,
    render: str = "parallel",
) -> dict[str, Any]:
    """Run the reproduction and write every output into ``out``; return the metrics.

    Args:
        cfg: What to run.
        out: Output folder, replaced as a whole when the run has written everything (it must
            be new, empty, or hold a previous run's results).
        executor: ``"local"`` or ``"ray"``.
        jobs: Local worker processes (default: all cores; 1 runs in this process).
        ray_address: Ray cluster address (``None``: start a local Ray).
        progress: Called with each finished task: every run, every render task, then once
            with a ``Task("render", "report", ...)`` when the report is written.
        command: The command line, recorded in the report.
        on_total: Called once with the number of progress units (runs + render tasks + 1 for
            the report).
        render: One of :data:`RENDER_MODES`; the files written are the same bytes either way.
    """
    from cfql.experiments.report import write_report
    from cfql.sim import SimParams, load_arena

    t0 = time.monotonic()
    out = Path(out)
    _check_out(out)
    if cfg.seeds < 1:
        raise InputError(f"--seeds must be >= 1 (got {cfg.seeds})")
    if render not in RENDER_MODES:
        raise ValueError(f"render must be one of {RENDER_MODES} (got {render!r})")
    existed = out.exists()
    held = contextlib.ExitStack()
    # The lock and the folder check come first: a second writer, or an --out that
    # cannot be replaced, fails at once instead of after the planning.
    held.enter_context(out_lock(out))
    try:
        check_replaceable(out, OUTPUT_NAMES)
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
        n_render = render_task_count(len(arena.starts))
        if on_total:  # The last unit is writing the report.
            on_total(len(tasks) + task_count(cfg.adapt_config()) + n_render + 1)
        if progress:
            for t in plan_tasks:
                progress(t)
        # The exhaustive searches run once, here, into their cache: every worker loads them.
        # Nothing else runs yet, so the kernel may use a thread per local core.
        cores = os.cpu_count() or 1
        prepare_searches(cfg.bench_config(), threads=max(1, min(jobs or cores, cores)))
    except BaseException:
        held.close()
        raise
    try:
        with open_executor(executor, jobs, ray_address) as ex:
            o = _run_and_render(cfg, arena, plans, [t for t in tasks if t not in plan_tasks],
                                ex, progress, render)
        for t in o.render_tasks:
            if t.key not in o.rendered:  # The serial path: here, one after another.
                o.rendered[t.key] = run_render_task(t)
                if progress:
                    progress(t)
        if len(o.render_tasks) != n_render:
            raise AssertionError(f"{len(o.render_tasks)} render tasks, {n_render} planned")
        results = sorted(o.results, key=lambda r: r["key"])
        paper_runs = [r for r in results if not r["key"].startswith(("bench/", "seek-study/"))]
        metrics = {**o.paper_metrics, **o.bench_metrics, "adapt": o.adapt.doc}
        metrics["targets"] = (metrics["benchmark"]["targets"]
                              + [metrics["seek_learned"]["target"]] + o.paper_metrics["targets"])
        with published_dir(out, OUTPUT_NAMES) as stage:
            fig_dir = stage / "figures"
            fig_dir.mkdir()
            for t in o.render_tasks:
                write_rendered(fig_dir, o.rendered[t.key])
            figure_adapt(o.adapt.doc, fig_dir / "adapt.png")
            data = collect_data(o.render_tasks, o.rendered)
            atomic_write_bytes(fig_dir / "data.json", dumps_json(data))
            atomic_write_bytes(stage / "metrics.json", dumps_json(metrics))
            atomic_write_bytes(stage / "runs.json", dumps_json(run_summaries(paper_runs)))
            wall = time.monotonic() - t0
            timing: dict[str, Any] = {
                "wall_time_s": round(wall, 1),
                "tasks": len(tasks),
                "executor": executor,
                "jobs": jobs if jobs is not None else os.cpu_count(),
                "command": command,
            }
            write_report(stage, metrics, o.captions, o.replays, timing)
            if progress:
                progress(Task("render", "report", cfg.arena))
            end = time.monotonic()
            timing["render"] = {
                "mode": render,
                "tasks": len(o.render_tasks),
                "task_s": round(sum(r["seconds"] for r in o.rendered.values()), 2),
                "task_cpu_s": round(sum(r["cpu_s"] for r in o.rendered.values()), 2),
                "runs_done_s": round(o.runs_done_s - t0, 2),
                "tail_s": round(end - o.runs_done_s, 2),
                "total_s": round(end - t0, 2),
            }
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
