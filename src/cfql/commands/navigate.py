"""``cfql navigate``: the full subsumption controller from a start pose, learning online.

Runs until the stop behaviour holds the robot within the goal radius of the light
(``reached: true``) or ``--max-steps`` pass. With ``--start K`` it writes ``run.json`` and
``trajectory.png`` (the path coloured by active behaviour) into ``--out``; without it, it runs
every start of the arena and writes ``startK/run.json`` and ``startK/trajectory.png`` for each,
plus ``trajectories.png`` with all paths. Formats: docs/formats.md, ``cfql schema run``.

With no options, CFQL navigates the shipped ``reference`` arena from all three starts with
seed 0, into ``runs/navigate-cfql-reference-seed0``.

``--mcu atmega328p`` or ``--mcu attiny85`` runs the controller as firmware: the Navigation sketch,
built with arduino-builder for that MCU, in libsimavr, closed loop with the simulator (agent cfql
only; ``run.json`` gains the ``mcu`` block, docs/firmware.md).

``run.json`` keeps the first 100 000 trajectory rows (then ``trajectory_truncated: true``), so
memory stays bounded.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from cfql import bounds
from cfql.commands._common import (
    AGENTS,
    add_engine_option,
    add_robot_option,
    arena_file,
    default_out,
    input_file,
    non_negative_int,
    output_dir,
    positive_int,
    robot_option,
    robot_part,
    seed_int,
)
from cfql.errors import InputError
from cfql.fileio import atomic_write_bytes, atomic_write_json, staged_dir
from cfql.mcu.targets import MCUS, PIL_MCUS

#: Default step budget: the one ``cfql reproduce`` gives each navigation run.
DEFAULT_MAX_STEPS = 10000

#: ``--mcu`` choices (cfql.mcu.pil.MCU_CHOICES; from cfql.mcu.targets, which is import-light).
MCU_CHOICES = ("host", *PIL_MCUS)

#: Trajectory rows kept in ``run.json`` (the first ones; 100 000 steps are 53 simulated
#: minutes): memory and file size stay bounded whatever ``--max-steps``.
MAX_TRAJECTORY_ROWS = bounds.MAX_TRAJECTORY_ROWS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("navigate", help="navigate to the light from the arena's starts",
                       description=__doc__)
    p.add_argument("--agent", default="cfql", choices=AGENTS, help="learner (default: cfql)")
    p.add_argument("--arena", default="reference", metavar="NAME|FILE",
                   help="arena TOML file or shipped arena name (default: reference)")
    p.add_argument("--start", type=non_negative_int, metavar="K",
                   help="0-based start index in the arena (default: every start)")
    p.add_argument("--seed", default=0, type=seed_int, metavar="S", help="run seed (default: 0)")
    p.add_argument("--max-steps", default=DEFAULT_MAX_STEPS, type=positive_int, metavar="N",
                   help=f"control steps before giving up (default: {DEFAULT_MAX_STEPS})")
    p.add_argument("--policy", metavar="FILE",
                   help="start from a policy file saved by `cfql learn`")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default: runs/navigate-AGENT-ARENA-seedS[-startK])")
    add_engine_option(p)
    add_robot_option(p)
    p.add_argument("--mcu", choices=MCU_CHOICES, default="host",
                   help="where the controller runs: host (default) or the firmware on an "
                   "emulated MCU (processor in the loop, agent cfql)")
    p.add_argument("--mcu-clock-hz", type=positive_int, metavar="HZ",
                   help="MCU clock, Hz (default " + ", ".join(
                       f"{MCUS[m].board.clock_hz // 1_000_000} MHz {m}" for m in PIL_MCUS
                       if MCUS[m].board) + ")")
    p.set_defaults(func=run)


def _title(args: argparse.Namespace, start: int, result: dict[str, Any]) -> str:
    return (f"{args.agent.upper()} from start {start} (seed {args.seed}): "
            + ("reached" if result["reached"] else "not reached")
            + f" in {result['steps']} steps")


def run(args: argparse.Namespace) -> int:
    from cfql.policy import load_policy
    from cfql.runs import navigate_run
    from cfql.sim import load_arena
    from cfql.sim.raster import ArenaRaster

    arena_path = arena_file(args.arena)
    arena = load_arena(arena_path)
    if args.start is not None and args.start >= len(arena.starts):
        raise InputError(
            f"--start {args.start}: out of range ({arena_path} has {len(arena.starts)} starts, "
            f"indices 0..{len(arena.starts) - 1})"
        )
    if args.mcu == "host" and args.mcu_clock_hz is not None:
        raise InputError("--mcu-clock-hz: needs " + " or ".join(f"--mcu {m}" for m in PIL_MCUS))
    if args.mcu != "host" and args.engine != "cfql":
        raise InputError(f"--engine {args.engine}: the processor in the loop runs with the cfql "
                         "engine only (omit --engine)")
    robot = robot_option(args.robot)
    if args.mcu != "host" and (args.agent != "cfql" or args.policy is not None):
        raise InputError(f"--mcu {args.mcu}: only the integer-only CFQL robot runs as firmware, "
                         "learning from scratch (use --agent cfql, without --policy)")
    policy = None
    if args.policy is not None:
        policy = load_policy(input_file(args.policy, "--policy"), agent=args.agent)
    out = output_dir(args.out or default_out(
        "navigate", args.agent, arena_path.stem, f"seed{args.seed}",
        None if args.start is None else f"start{args.start}",
        None if args.engine == "cfql" else args.engine, robot_part(robot)))
    starts = range(len(arena.starts)) if args.start is None else [args.start]
    _check_fit(arena, arena_path, robot, args.robot, starts)
    raster = ArenaRaster(arena, axes=True)
    paths, names, lines = [], [], []
    with staged_dir(out) as stage:
        for k in starts:
            if args.mcu != "host":
                result = _navigate_mcu(args, str(arena_path), k, robot)
            else:
                result = navigate_run(str(arena_path), args.agent, k, args.seed,
                                      args.max_steps, policy, max_rows=MAX_TRAJECTORY_ROWS,
                                      engine=args.engine, robot=robot)
            folder = stage if args.start is not None else stage / f"start{k}"
            folder.mkdir(exist_ok=True)
            atomic_write_json(folder / "run.json", result)
            paths.append([row[1:3] for row in result["trajectory"]])
            names.append([row[4] for row in result["trajectory"]])
            atomic_write_bytes(folder / "trajectory.png",
                               raster.png(paths[-1:], names[-1:], _title(args, k, result)))
            rel = Path(folder.relative_to(stage)) / "run.json"
            lines.append(f"navigate: {args.agent} start {k}: reached={result['reached']} "
                         f"steps={result['steps']} path={result['path_length_m']:.3f} m "
                         f"-> {out / rel}")
            if "mcu" in result:
                m = result["mcu"]
                lines.append(f"navigate: {m['name']} at {m['clock_hz']} Hz: cycles/step median "
                             f"{m['cycles']['median']:.0f} max {m['cycles']['max']}, busy "
                             f"{100 * m['busy_share']:.2f} % of {1000 * m['period_s']:.0f} ms, "
                             f"equals host: {m['host_equal']}")
        if args.start is None:
            atomic_write_bytes(stage / "trajectories.png", raster.png(
                paths, names, f"{args.agent.upper()} from every start (seed {args.seed})"))
    print("\n".join(lines))
    return 0


def _check_fit(arena: Any, arena_path: Any, robot: Any, name: str, starts: Any) -> None:
    """Exit 2 before any work when the robot's body does not fit at a start it would run
    from (a robot file's ``body_scale`` too big for the arena)."""
    from cfql.sim import SimParams, World

    why = World(arena, 1, robot.sim_params(SimParams.noiseless())).misfit(starts)
    if why is not None:
        raise InputError(f"--robot {name}: {why} of {arena_path}")


def _navigate_mcu(args: argparse.Namespace, arena_path: str, start: int, robot: Any) -> dict:
    """The processor-in-the-loop run; a missing tool or failed build is one line, exit 2."""
    from cfql.mcu.navigate import navigate_mcu
    from cfql.mcu.pil import PilError

    try:
        return navigate_mcu(arena_path, start, args.seed, args.max_steps, args.mcu,
                            args.mcu_clock_hz, max_rows=MAX_TRAJECTORY_ROWS, robot=robot)
    except PilError as exc:
        raise InputError(f"--mcu {args.mcu}: {exc}") from None
