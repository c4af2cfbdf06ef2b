"""``cfql adapt``: what learning is for, on robots that differ from their designer's assumptions.

For every robot variant (docs/robots.md: a motor wired backwards, swapped cables, other sensor
angles or gains, a dead sensor, a weak motor, a bigger body) it measures:

- the variant's ceiling: the best of the 3^9 crisp tables over Table 1's states, found by
  exhaustive search on the variant's training arenas (cached, like best-table);
- fixed policies made for the nominal robot: the best table found on the nominal robot, the best
  reflex, the hand-written table, Braitenberg, and QL, FQL and CFQL trained on the nominal robot,
  frozen;
- online learning on the variant, from scratch and from the nominal-trained tables: learning
  curves on the validation arenas, final scores on the test arenas, steps to 90 % of the
  variant's ceiling.

Scores are the benchmark's (progress reward, its training / validation / test arenas,
hierarchical intervals over seeds and arenas). Writes adapt.json (schema: cfql schema adapt),
adapt.md (the report section "What learning is for"), adapt.png (variants x policies, the
fraction of each variant's ceiling) and timing.json into --out. The same arguments give the
same adapt.json, adapt.md and adapt.png bytes, whatever --jobs. It supersedes cfql faults for
robots whose sensors or motors differ from the nominal ones (docs/migration.md).
"""

from __future__ import annotations

import argparse
import json
import time

from cfql.commands._common import (
    command_line,
    effective_jobs,
    jobs_int,
    output_dir,
    positive_int,
    progress_bar,
    require_engine,
    seeds_int,
    steps_int,
)
from cfql.errors import InputError

#: Files ``cfql adapt`` writes into ``--out`` (it may replace a folder holding only these).
OUTPUT_NAMES = frozenset({"adapt.json", "adapt.md", "adapt.png", "timing.json"})
#: Upper bound of --poses and --curve-poses (each evaluation holds one robot per pose).
MAX_POSES = 1000


def register(sub: argparse._SubParsersAction) -> None:
    from cfql.benchmark.policies import LEARNERS
    from cfql.benchmark.schedules import DEFAULT_SCHEDULE, SCHEDULES
    from cfql.experiments.adapt import SEARCHES
    from cfql.sim.engines import ENGINES

    p = sub.add_parser("adapt", help="fixed policies and online learning on robot variants",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="2 seeds, FQL and CFQL online, the quick arena suite, shorter "
                   "evaluations (a few minutes on 2 cores)")
    p.add_argument("--seeds", type=seeds_int, default=None,
                   help="seed indices (default 5, --quick 2)")
    p.add_argument("--variants", default=None, metavar="NAME,NAME",
                   help="robot variants, shipped names or robot files (default: the ten "
                   "shipped; nominal is always run)")
    p.add_argument("--engine", choices=ENGINES, default="cfql",
                   help="engine of every evaluation and training run (the ceiling search runs "
                   "in the cfql kernel): cfql (default) or mujoco")
    p.add_argument("--schedule", choices=tuple(SCHEDULES), default=None,
                   help="the learners' exploration and learning-rate schedule in every "
                   f"training run, nominal and online (default: {DEFAULT_SCHEDULE}, the "
                   "benchmark's)")
    p.add_argument("--jobs", type=jobs_int, default=None,
                   help="local worker processes (default: all cores; 1 = in this process)")
    p.add_argument("--out", default="runs/adapt", help="output folder (default: runs/adapt)")
    # Test and tuning knobs, hidden from --help.
    p.add_argument("--learners", default=None, help=argparse.SUPPRESS)
    p.add_argument("--online", default=None, help=argparse.SUPPRESS)
    p.add_argument("--nominal-steps", type=steps_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--online-steps", type=steps_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--checkpoint-every", type=steps_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--poses", type=positive_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--curve-poses", type=positive_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--eval-steps", type=steps_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--search", choices=tuple(SEARCHES), default=None, help=argparse.SUPPRESS)
    p.set_defaults(func=run, learner_names=LEARNERS)


def _names(text: str | None, option: str, known: tuple[str, ...] | None) -> list[str] | None:
    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise InputError(f"{option}: give at least one name")
    if len(set(names)) != len(names):
        raise InputError(f"{option}: a name is given twice ({text})")
    if known is not None:
        bad = [n for n in names if n not in known]
        if bad:
            raise InputError(f"{option}: unknown {', '.join(bad)} (known: {', '.join(known)})")
    return names


def _variants(text: str | None) -> tuple[str, ...] | None:
    """The --variants list, every robot loaded and checked (one line naming file and field)."""
    from cfql.sim.robot import load_robot

    names = _names(text, "--variants", None)
    if names is None:
        return None
    for n in names:
        try:
            load_robot(n)
        except InputError as exc:
            raise InputError(f"--variants {exc}") from None
    if "nominal" not in names:
        names.insert(0, "nominal")  # The best table found on the nominal robot needs it.
    return tuple(names)


def config_of(args: argparse.Namespace):  # noqa: ANN201 - AdaptConfig, imported lazily
    """The :class:`~cfql.experiments.adapt.AdaptConfig` of the parsed options (checked)."""
    from dataclasses import replace

    from cfql.experiments.adapt import AdaptConfig

    cfg = AdaptConfig.quick_config() if args.quick else AdaptConfig()
    learners = _names(args.learners, "--learners", args.learner_names)
    online = _names(args.online, "--online", args.learner_names)
    changes = {k: v for k, v in (
        ("variants", _variants(args.variants)), ("seeds", args.seeds),
        ("learners", tuple(learners) if learners else None),
        ("online", tuple(online) if online else None),
        ("nominal_steps", args.nominal_steps), ("online_steps", args.online_steps),
        ("checkpoint_every", args.checkpoint_every), ("poses", args.poses),
        ("curve_poses", args.curve_poses), ("eval_steps", args.eval_steps),
        ("search", args.search), ("engine", args.engine),
        ("schedule", args.schedule)) if v is not None}
    if learners and online is None:
        changes["online"] = tuple(a for a in cfg.online if a in learners) or tuple(learners)
    cfg = replace(cfg, **changes)
    for opt, v in (("--poses", cfg.poses), ("--curve-poses", cfg.curve_poses)):
        if v > MAX_POSES:
            raise InputError(f"{opt} {v}: must be <= {MAX_POSES}")
    if cfg.checkpoint_every > cfg.online_steps:
        raise InputError(f"--checkpoint-every {cfg.checkpoint_every}: must be <= the online "
                         f"steps ({cfg.online_steps})")
    bad = [a for a in cfg.online if a not in cfg.learners]
    if bad:
        raise InputError(f"--online: {', '.join(bad)} not among the learners "
                         f"({', '.join(cfg.learners)})")
    try:
        cfg.check()
    except ValueError as exc:
        raise InputError(f"adapt: {exc}") from None
    return cfg


def _command_line(args: argparse.Namespace) -> str:
    return command_line("adapt", args, ("seeds", "variants", "engine", "learners", "online",
                                        "nominal_steps", "online_steps", "checkpoint_every",
                                        "poses", "curve_poses", "eval_steps", "search",
                                        "schedule"))


def run(args: argparse.Namespace) -> int:
    from cfql.experiments import adapt as A
    from cfql.experiments.executors import run_tasks
    from cfql.fileio import atomic_write_bytes, dumps_json, out_lock, published_dir

    cfg = config_of(args)
    out = output_dir(args.out)
    require_engine(cfg.engine)
    jobs = effective_jobs(args.jobs)
    command = _command_line(args)
    t0 = time.monotonic()
    with out_lock(out), progress_bar("adapt") as (on_total, on_task):
        with published_dir(out, OUTPUT_NAMES) as stage:
            def runner(tasks: list) -> list:
                if on_total:
                    on_total(len(tasks))
                return run_tasks(tasks, "local", jobs, progress=on_task,
                                 runner=A.run_adapt_task)

            doc = A.run_adapt(cfg, runner)
            atomic_write_bytes(stage / "adapt.json", dumps_json(doc))
            atomic_write_bytes(stage / "adapt.md", A.markdown(doc, command).encode())
            A.figure(doc, stage / "adapt.png")
            timing = {"wall_time_s": round(time.monotonic() - t0, 1), "command": command,
                      "jobs": jobs}
            atomic_write_bytes(stage / "timing.json",
                               (json.dumps(timing, indent=1) + "\n").encode())
    met = sum(t["met"] for t in doc["targets"])
    print(f"adapt: {len(cfg.variants)} variants x {cfg.seeds} seeds, {met} of "
          f"{len(doc['targets'])} targets met -> {out}/adapt.md")
    return 0
