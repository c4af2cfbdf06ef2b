"""``cfql faults``: success, collisions and OA reward of each learner under sensor faults.

Conditions: sensor noise x1 (default), x2 and x5, the left IR sensor stuck at 0, the left IR
sensor stuck at its maximum (1023) and the left light sensor dead (0). Writes ``faults.json``,
``faults.md`` (the table, and which learner degrades least) and ``faults.png`` into ``--out``.
The protocol is in docs/reliability.md, section 4 "Sensor faults".

Deprecated: ``cfql adapt`` measures robots whose sensors or motors differ from the nominal ones
(robot files, docs/robots.md); docs/migration.md says which robot file replaces each
condition. It still runs, with a deprecation line on stderr once its outputs are written.
"""

from __future__ import annotations

import argparse
import sys

from cfql.commands._common import output_dir, positive_int, seed_int
from cfql.fileio import atomic_write_bytes, atomic_write_json, staged_dir

#: The line printed on stderr on every run.
DEPRECATION = ("cfql faults: deprecated, use cfql adapt with robot files (docs/migration.md, "
               "'cfql faults'); sensor-noise scaling has no robot file yet, so it still runs")

#: Seeds and budgets of a full run and of ``--quick``.
FULL = {"seeds": 20, "nav_steps": 6000, "avoid_steps": 1000}
QUICK = {"seeds": 3, "nav_steps": 3000, "avoid_steps": 1000}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "faults", help="(deprecated: cfql adapt) learner robustness under sensor noise and "
        "sensor faults", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--seeds", type=positive_int, default=None, help="seeds per learner and condition "
        f"(default {FULL['seeds']}, --quick {QUICK['seeds']})"
    )
    p.add_argument(
        "--quick", action="store_true",
        help=f"{QUICK['seeds']} seeds and a {QUICK['nav_steps']}-step navigation budget",
    )
    p.add_argument("--out", default="results/faults", help="output folder (default results/faults)")
    p.add_argument(
        "--arena", default="reference", help="arena file or shipped arena name (default: reference)"
    )
    p.add_argument(
        "--base-seed", type=seed_int, default=0, help="root seed of the simulator noise (default 0)"
    )
    # Test knobs, hidden from --help.
    p.add_argument("--nav-steps", type=positive_int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--avoid-steps", type=positive_int, default=None, help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cfql.experiments import faults as F
    from cfql.sim import load_arena
    from cfql.sim.arena import resolve_arena

    arena = resolve_arena(args.arena)
    load_arena(arena)  # Validate before any work.
    out = output_dir(args.out)
    budget = QUICK if args.quick else FULL
    cfg = F.FaultsConfig(
        arena=str(arena),
        seeds=args.seeds or budget["seeds"],
        nav_steps=args.nav_steps or budget["nav_steps"],
        avoid_steps=args.avoid_steps or budget["avoid_steps"],
        base_seed=args.base_seed,
        quick=bool(args.quick),
    )
    tty = sys.stderr.isatty()

    def progress(what: str) -> None:
        if tty:
            print(f"faults: {what} ...", file=sys.stderr)

    doc = F.run_faults(cfg, progress=progress)
    with staged_dir(out) as stage:
        atomic_write_json(stage / "faults.json", doc)
        atomic_write_bytes(stage / "faults.md", F.faults_markdown(doc).encode())
        F.faults_figure(doc, stage / "faults.png")
    least = doc["degradation"]["degrades_least"]
    print(DEPRECATION, file=sys.stderr)  # Once the outputs are written: a refusal stays one line.
    print(f"faults: {least.upper() if least else '?'} degrades least -> {out}/faults.md")
    return 0
