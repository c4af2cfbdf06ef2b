"""``cfql learn``: the paper's learning experiments (Figs. 11-14, 18-19, 23-24).

For ``--behaviour avoid`` the obstacle-avoidance behaviour drives the robot at every step and
learns; for ``seek`` the search-target behaviour does. Writes ``learn.json`` and the learned
policy file ``policy.json`` into ``--out``.

``--reward paper`` (the default) is the paper's reward inside the robot's avoid mode (its escape
reflex included). ``--reward progress`` is the benchmark's reward (forward travel, refused moves
penalised), learned by the bare learner with nothing else driving, in episodes from random poses,
over the action set ``--actions`` (fig8: turns on the spot, the default; fig9: the robots'
forward pivots); the policy file records both, and ``cfql evaluate --policy`` scores it.
"""

from __future__ import annotations

import argparse

from cfql.commands._common import AGENTS, arena_file, output_dir, positive_int, seed_int
from cfql.errors import InputError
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
    p.add_argument("--reward", choices=("paper", "progress"), default="paper",
                   help="reward the learner learns from (paper)")
    p.add_argument("--actions", choices=("fig8", "fig9"), default=None,
                   help="action set of --reward progress (fig8)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cfql.experiments.runs import learn_run
    from cfql.sim import load_arena

    arena_path = arena_file(args.arena)
    load_arena(arena_path)  # Validate before any work.
    out = output_dir(args.out)
    if args.reward == "progress":
        from cfql.benchmark.train import learn_progress_run

        if args.behaviour != "avoid":
            raise InputError("--reward progress: is an obstacle-avoidance reward (use "
                             "--behaviour avoid)")
        if args.agent == "random":
            raise InputError("--reward progress: --agent random does not learn (use cfql "
                             "evaluate --baseline random)")
        result = learn_progress_run(str(arena_path), args.agent, args.steps, args.seed,
                                    args.actions or "fig8")
    else:
        if args.actions is not None:
            raise InputError("--actions: only with --reward progress (the robots' avoid mode "
                             "uses their own Fig. 9 actions)")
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
