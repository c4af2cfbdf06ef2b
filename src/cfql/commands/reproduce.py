"""``cfql reproduce``: every result of the paper over N seeds, with baselines and a report.

Runs obstacle-avoidance learning (QL, FQL, CFQL, a Braitenberg avoider and a random policy),
QL search-target learning, and navigation from each start of the arena (the three learners and
the Braitenberg baseline), plus the shortest collision-free path from each start. Writes
``metrics.json``, ``runs.json``, ``report.md``, ``report.html``, ``timing.json`` and
``figures/`` (paper Figs 11-27, comparisons, GIF replays) into ``--out``. Results are identical,
byte for byte, whatever ``--jobs`` and ``--executor``; only ``timing.json`` and the report's
wall time differ between runs.
"""

from __future__ import annotations

import argparse
import os

from cfql.commands._common import (
    MAX_SEEDS,
    add_robot_option,
    command_line,
    effective_jobs,
    input_file,
    jobs_int,
    output_dir,
    progress_bar,
    require_engine,
    seeds_int,
    steps_int,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "reproduce", help="reproduce every result of the paper over N seeds", description=__doc__
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="3 seeds instead of 20, same budgets (well under 3 minutes)",
    )
    p.add_argument(
        "--seeds",
        type=seeds_int,
        default=None,
        help=f"seeds per experiment (default 20, --quick 3, at most {MAX_SEEDS})",
    )
    p.add_argument(
        "--jobs",
        type=jobs_int,
        default=None,
        help="local worker processes (default: all cores; 1 = in this process; more than "
        "the cores available is capped at them)",
    )
    p.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="where tasks run (ray needs the [ray] extra)",
    )
    p.add_argument(
        "--ray-address",
        default=None,
        help="address of a running Ray cluster (default: start a local Ray)",
    )
    p.add_argument("--out", default="results", help="output folder (default: results/)")
    p.add_argument(
        "--arena", default="reference", help="arena file or shipped arena name (default: reference)"
    )
    add_robot_option(p)
    # Test and tuning knobs, hidden from --help: the paper's budgets are the defaults.
    p.add_argument("--learn-steps", type=steps_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--max-steps", type=steps_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--bench-steps", type=steps_int, default=None, help=argparse.SUPPRESS)
    # Draws the figures one after another in this process after every run (the earlier path),
    # for the benchmark that times both side by side; the files are the same bytes.
    p.add_argument("--render", choices=("parallel", "serial"), default="parallel",
                   help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def _command_line(args: argparse.Namespace) -> str:
    """The command as given, rebuilt from the parsed options (for the report)."""
    opts = ("seeds", "jobs", "executor", "ray_address", "out", "arena", "learn_steps",
            "max_steps", "bench_steps")
    extra = ["--render", args.render] if args.render != "parallel" else []
    if args.robot != "nominal":
        extra = ["--robot", args.robot, *extra]
    return command_line("reproduce", args, opts, extra)


def _robot(value: str) -> str:
    """The tasks' ``robot``: ``"nominal"`` for the nominal robot, else the shipped name or the
    file's path (checked here, before any work; each task loads it again)."""
    from pathlib import Path

    from cfql.sim.robot import NOMINAL, load_robot

    if load_robot(value) == NOMINAL:
        return "nominal"
    return str(Path(value).resolve()) if Path(value).exists() else value


def run(args: argparse.Namespace) -> int:
    from cfql.errors import InputError
    from cfql.experiments import pipeline as P
    from cfql.sim.arena import resolve_arena

    out = output_dir(args.out)
    if args.ray_address and args.executor != "ray":
        raise InputError("--ray-address needs --executor ray")
    if args.executor == "ray" and args.jobs is not None:
        raise InputError("--jobs applies to --executor local only (Ray uses the cluster's CPUs)")
    arena = input_file(str(resolve_arena(args.arena)), "--arena")
    robot = _robot(args.robot)
    seeds = args.seeds or (P.QUICK_SEEDS if args.quick else P.DEFAULT_SEEDS)
    cfg = P.ReproConfig(
        arena=str(arena),
        seeds=seeds,
        learn_steps=args.learn_steps or P.LEARN_STEPS,
        nav_max_steps=args.max_steps or (P.QUICK_NAV_MAX_STEPS if args.quick else P.NAV_MAX_STEPS),
        quick=bool(args.quick),
        bench_steps=args.bench_steps,
        robot=robot,
    )
    if cfg.transfer:  # Its "Does it transfer?" runs need MuJoCo.
        require_engine("mujoco")
    command = _command_line(args)
    with progress_bar("reproduce") as (on_total, on_task):
        metrics = P.reproduce(
            cfg,
            out,
            executor=args.executor,
            jobs=effective_jobs(args.jobs),
            ray_address=args.ray_address,
            progress=on_task,
            command=command,
            on_total=on_total,
            render=args.render,
        )
    met = sum(t["met"] for t in metrics["targets"])
    print(
        f"reproduce: {seeds} seeds, {met}/{len(metrics['targets'])} targets met -> "
        f"{os.path.join(str(out), 'report.md')}"
    )
    return 0
