"""``cfql navigate``: the full subsumption controller from one start pose, learning online.

Runs until the stop behaviour holds the robot within the goal radius of the light
(``reached: true``) or ``--max-steps`` pass. Writes ``run.json`` (DESIGN.md §4) and
``trajectory.png`` (the path coloured by active behaviour) into ``--out``.

``--mcu atmega328p`` or ``--mcu attiny85`` runs the controller as firmware: the Navigation sketch,
built with arduino-builder for that MCU, in libsimavr, closed loop with the simulator (agent cfql
only; ``run.json`` gains the ``mcu`` block, docs/firmware.md).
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

#: ``--mcu`` choices (cfql.mcu.pil.MCU_CHOICES, repeated to keep ``--help`` import-light).
MCU_CHOICES = ("host", "atmega328p", "attiny85")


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
    p.add_argument("--mcu", choices=MCU_CHOICES, default="host",
                   help="where the controller runs: host (default) or the firmware on an "
                   "emulated MCU (processor in the loop, agent cfql)")
    p.add_argument("--mcu-clock-hz", type=positive_int,
                   help="MCU clock, Hz (default 16 MHz atmega328p, 8 MHz attiny85)")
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
    if args.mcu == "host" and args.mcu_clock_hz is not None:
        raise InputError("--mcu-clock-hz: needs --mcu atmega328p or --mcu attiny85")
    if args.mcu != "host" and (args.agent != "cfql" or args.policy is not None):
        raise InputError(f"--mcu {args.mcu}: only the integer-only CFQL robot runs as firmware, "
                         "learning from scratch (use --agent cfql, without --policy)")
    policy = None
    if args.policy is not None:
        policy = load_policy(input_file(args.policy, "--policy"), agent=args.agent)
    out = output_dir(args.out)
    if args.mcu != "host":
        result = _navigate_mcu(args, str(arena_path))
    else:
        result = navigate_run(
            str(arena_path), args.agent, args.start, args.seed, args.max_steps, policy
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
    if "mcu" in result:
        m = result["mcu"]
        print(f"navigate: {m['name']} at {m['clock_hz']} Hz: cycles/step median "
              f"{m['cycles']['median']:.0f} max {m['cycles']['max']}, busy "
              f"{100 * m['busy_share']:.2f} % of {1000 * m['period_s']:.0f} ms, equals host: "
              f"{m['host_equal']}")
    return 0


def _navigate_mcu(args: argparse.Namespace, arena_path: str) -> dict:
    """The processor-in-the-loop run; a missing tool or failed build is one line, exit 2."""
    from cfql.mcu.navigate import navigate_mcu
    from cfql.mcu.pil import PilError

    try:
        return navigate_mcu(arena_path, args.start, args.seed, args.max_steps, args.mcu,
                            args.mcu_clock_hz)
    except PilError as exc:
        raise InputError(f"--mcu {args.mcu}: {exc}") from None
