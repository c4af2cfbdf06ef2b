"""``cfql navigate``: the full subsumption controller from one start pose, learning online.

Runs until the stop behaviour holds the robot within the goal radius of the light
(``reached: true``) or ``--max-steps`` pass. Writes ``run.json`` (DESIGN.md §4) and
``trajectory.png`` (the path coloured by active behaviour) into ``--out``. ``run.json`` keeps the
first 100 000 trajectory rows (then ``trajectory_truncated: true``), so memory stays bounded.
"""

from __future__ import annotations

import argparse

from cfql.commands._common import (
    AGENTS,
    arena_file,
    input_file,
    non_negative_int,
    output_dir,
    positive_int,
    seed_int,
)
from cfql.errors import InputError
from cfql.fileio import atomic_write_json, staged_dir

#: Trajectory rows kept in ``run.json`` (the first ones; 100 000 steps are 53 simulated
#: minutes): memory and file size stay bounded whatever ``--max-steps``.
MAX_TRAJECTORY_ROWS = 100_000


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("navigate", help="navigate to the light from one start", description=__doc__)
    p.add_argument("--agent", required=True, choices=AGENTS)
    p.add_argument(
        "--arena", required=True, help="arena TOML file or shipped arena name (reference)"
    )
    p.add_argument("--start", required=True, type=non_negative_int, help="start index in the arena")
    p.add_argument("--seed", required=True, type=seed_int)
    p.add_argument("--max-steps", required=True, type=positive_int)
    p.add_argument("--policy", help="start from a policy file saved by `cfql learn`")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cfql.experiments.runs import navigate_run
    from cfql.policy import load_policy
    from cfql.sim import load_arena, render_arena

    arena_path = arena_file(args.arena)
    arena = load_arena(arena_path)
    if args.start >= len(arena.starts):
        raise InputError(
            f"--start {args.start}: out of range ({arena_path} has {len(arena.starts)} starts, "
            f"indices 0..{len(arena.starts) - 1})"
        )
    policy = None
    if args.policy is not None:
        policy = load_policy(input_file(args.policy, "--policy"), agent=args.agent)
    out = output_dir(args.out)
    result = navigate_run(
        str(arena_path), args.agent, args.start, args.seed, args.max_steps, policy,
        max_rows=MAX_TRAJECTORY_ROWS,
    )
    with staged_dir(out) as stage:
        atomic_write_json(stage / "run.json", result)
        traj = [row[1:3] for row in result["trajectory"]]
        behaviours = [row[4] for row in result["trajectory"]]
        render_arena(
            arena,
            stage / "trajectory.png",
            trajectories=[traj],
            behaviours=[behaviours],
            title=f"{args.agent.upper()} from start {args.start} (seed {args.seed}): "
            + ("reached" if result["reached"] else "not reached")
            + f" in {result['steps']} steps",
        )
    print(
        f"navigate: {args.agent} start {args.start}: reached={result['reached']} "
        f"steps={result['steps']} path={result['path_length_m']:.3f} m -> {out}/run.json"
    )
    return 0
