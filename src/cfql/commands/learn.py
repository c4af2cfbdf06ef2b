"""``cfql learn``: one learning run, by default the benchmark's (the paper's Figs. 11-14 too).

With no options, CFQL learns obstacle avoidance as the benchmark trains it: the ``progress``
reward, 20 000 steps (the benchmark's budget), in the shipped ``reference`` arena with seed 0,
into ``runs/learn-avoid-cfql-reference-seed0-20000steps-progress``. Writes ``learn.json`` and the
learned policy file ``policy.json`` into ``--out`` (formats: docs/formats.md, ``cfql schema
learn``), and prints the reward and the scale it reports.

``--reward progress`` (the default for ``--behaviour avoid``) is the benchmark's reward (forward
travel, refused moves penalised), learned by the bare learner with nothing else driving, in
episodes from random poses, over the action set ``--actions`` (fig8: turns on the spot, the
default; fig9: the robots' forward pivots); the policy file records both, and ``cfql evaluate
--policy`` scores it. ``--reward paper`` (the only reward of ``--behaviour seek``, and its
default) is the paper's reward inside the robot's own mode (its escape reflex included), for the
paper's experiments (Figs. 11-14, 18-19, 23-24: ``--steps 1000``, the default with this reward).
"""

from __future__ import annotations

import argparse

from cfql.benchmark import TRAIN_STEPS as BENCH_STEPS
from cfql.benchmark.schedules import DEFAULT_SCHEDULE, SCHEDULES
from cfql.commands._common import (
    AGENTS,
    add_engine_option,
    add_robot_option,
    arena_file,
    default_out,
    output_dir,
    positive_int,
    robot_option,
    robot_part,
    seed_int,
)
from cfql.errors import InputError
from cfql.fileio import atomic_write_json, staged_dir
from cfql.policy import save_policy

#: The paper's iterations (Figs. 11-12): the default with ``--reward paper``.
PAPER_STEPS = 1000


def default_folder(behaviour: str = "avoid", agent: str = "cfql", arena: str = "reference",
                   seed: int = 0, steps: int = BENCH_STEPS, reward: str = "progress",
                   engine: str = "cfql", robot: str | None = None) -> str:
    """The default ``--out`` of a learning run (with no arguments: a bare ``cfql learn``'s);
    ``robot``: the :func:`~cfql.commands._common.robot_part` of a variant."""
    return default_out("learn", behaviour, agent, arena, f"seed{seed}", f"{steps}steps",
                       "progress" if reward == "progress" else None,
                       None if engine == "cfql" else engine, robot)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "learn", help="run one learning experiment (avoid or seek)", description=__doc__
    )
    p.add_argument("--behaviour", default="avoid", choices=("avoid", "seek"),
                   help="behaviour that learns (default: avoid)")
    p.add_argument("--agent", default="cfql", choices=AGENTS, help="learner (default: cfql)")
    p.add_argument("--arena", default="reference", metavar="NAME|FILE",
                   help="arena TOML file or shipped arena name (default: reference)")
    p.add_argument("--steps", default=None, type=positive_int, metavar="N",
                   help=f"iterations, i.e. control steps of 32 ms (default: {BENCH_STEPS} with "
                        f"--reward progress, the benchmark's budget; {PAPER_STEPS} with "
                        "--reward paper, as the paper)")
    p.add_argument("--seed", default=0, type=seed_int, metavar="S", help="run seed (default: 0)")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default: runs/learn-BEHAVIOUR-AGENT-ARENA-seedS-Nsteps)")
    p.add_argument("--reward", choices=("paper", "progress"), default=None,
                   help="reward the learner learns from (default: progress for avoid, as the "
                        "benchmark trains; paper for seek)")
    add_engine_option(p)
    add_robot_option(p)
    p.add_argument("--actions", choices=("fig8", "fig9"), default=None,
                   help="action set of --reward progress (default: fig8)")
    p.add_argument("--schedule", choices=tuple(SCHEDULES), default=None,
                   help="exploration and learning-rate schedule of --reward progress "
                        f"(default: {DEFAULT_SCHEDULE}, the benchmark's; decay: epsilon and "
                        "the rate halve every 2500 updates down to floors, tuned: decay with "
                        "each learner's initial rate or epsilon chosen on the validation "
                        "arenas; constant: the paper's fixed rates)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cfql.runs import learn_run
    from cfql.sim import load_arena

    if args.reward is None:
        args.reward = "progress" if args.behaviour == "avoid" else "paper"
    if args.steps is None:
        args.steps = BENCH_STEPS if args.reward == "progress" else PAPER_STEPS
    arena_path = arena_file(args.arena)
    load_arena(arena_path)  # Validate before any work.
    robot = robot_option(args.robot)
    out = output_dir(args.out or default_folder(args.behaviour, args.agent, arena_path.stem,
                                                args.seed, args.steps, args.reward,
                                                args.engine, robot_part(robot)))
    if args.reward == "progress":
        from cfql.benchmark.train import learn_progress_run

        if args.behaviour != "avoid":
            raise InputError("--reward progress: is an obstacle-avoidance reward (use "
                             "--behaviour avoid)")
        result = learn_progress_run(str(arena_path), args.agent, args.steps, args.seed,
                                    args.actions or "fig8", engine=args.engine, robot=robot,
                                    schedule=args.schedule or DEFAULT_SCHEDULE)
    else:
        if args.actions is not None:
            raise InputError("--actions: only with --reward progress (the robots' avoid mode "
                             "uses their own Fig. 9 actions)")
        if args.schedule is not None:
            raise InputError("--schedule: only with --reward progress (the robots' own mode "
                             "keeps the paper's fixed rates)")
        result = learn_run(str(arena_path), args.agent, args.behaviour, args.steps, args.seed,
                           engine=args.engine, robot=robot)
    policy = result.pop("policy")
    with staged_dir(out) as stage:
        atomic_write_json(stage / "learn.json", result)
        save_policy(stage / "policy.json", policy)
    scale = "progress levels mapped to -1..+1 per step" if args.reward == "progress" \
        else "the paper's -1/0/+1 (QL/FQL) scale"
    schedule = f"{result['schedule']} schedule, " if "schedule" in result else ""
    print(
        f"learn: {args.agent} {args.behaviour}, {args.reward} reward, {schedule}"
        f"{args.steps} steps, "
        f"{args.engine} engine, robot {robot.name}, "
        f"accumulated reward {result['accumulated_paper_scale']} ({scale}), "
        f"{result['collisions']} collisions -> {out}/learn.json"
    )
    return 0
