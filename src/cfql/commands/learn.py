"""``cfql learn``: the paper's learning experiments (Figs. 11-14, 18-19, 23-24).

For ``--behaviour avoid`` the obstacle-avoidance behaviour drives the robot at every step and
learns; for ``seek`` the search-target behaviour does. Writes ``learn.json`` (DESIGN.md §4) and the
learned policy file ``policy.json`` into ``--out``.
"""

from __future__ import annotations

import argparse

from cfql.commands._common import AGENTS, arena_file, output_dir, positive_int, seed_int
from cfql.fileio import atomic_write_json, staged_dir
from cfql.policy import save_policy


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "learn", help="run one learning experiment (avoid or seek)", description=__doc__
    )
    p.add_argument("--behaviour", required=True, choices=("avoid", "seek"))
    p.add_argument("--agent", required=True, choices=AGENTS)
    p.add_argument(
        "--arena", required=True, help="arena TOML file or shipped arena name (reference)"
    )
    p.add_argument("--steps", required=True, type=positive_int, help="iterations (control steps)")
    p.add_argument("--seed", required=True, type=seed_int)
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cfql.experiments.runs import learn_run
    from cfql.sim import load_arena

    arena_path = arena_file(args.arena)
    load_arena(arena_path)  # Validate before any work.
    out = output_dir(args.out)
    result = learn_run(str(arena_path), args.agent, args.behaviour, args.steps, args.seed)
    policy = result.pop("policy")
    with staged_dir(out) as stage:
        atomic_write_json(stage / "learn.json", result)
        save_policy(stage / "policy.json", policy)
    print(
        f"learn: {args.agent} {args.behaviour} {args.steps} steps, accumulated reward "
        f"{result['accumulated_paper_scale']} (paper scale), {result['collisions']} collisions "
        f"-> {out}/learn.json"
    )
    return 0
