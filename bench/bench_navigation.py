"""Navigation on the generated navigation suite, in one engine or both.

Every learner drives the full subsumption controller (learning online) from every start of
``--arenas`` generated navigation arenas (``cfql arena generate --task navigation``: the light
behind a wall with a gap, a U-trap, a corridor or a corner), ``--seeds`` seeds each, for at most
``--max-steps`` control steps. Printed per engine and agent: the success rate, the wedged runs
(a failed run whose robot moved less than 2 cm over its last 1000 steps) and the median path
over the shortest collision-free path of the project's planner (runs that reached the light).

Usage::

    python3 bench/bench_navigation.py [--arenas 20] [--seeds 5] [--engines cfql mujoco]
        [--agents ql fql cfql] [--first-arena 0 | --arena-file reference ...]
        [--max-steps 10000] [--jobs 2] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

#: A failed run is wedged when its robot moved less than this over its last WEDGE_STEPS steps.
WEDGE_M, WEDGE_STEPS = 0.02, 1000


#: Controller overrides of each ablation (``--ablate``): every hand-written layer off in turn.
ABLATIONS: dict[str, dict[str, int]] = {
    "none": {},
    "explore": {"explore_follow_steps": 0},
    "escape": {"escape_patience": 0},
    "stuck": {"wander_stuck_steps": 0},
}


def _overrides(ablate: str) -> dict[str, int]:
    """The controller overrides of ``ablate``: an :data:`ABLATIONS` name or ``key=value,...``
    (controller parameter keywords, integers)."""
    if ablate in ABLATIONS:
        return ABLATIONS[ablate]
    return {k: int(v) for k, v in (kv.split("=") for kv in ablate.split(","))}


def _one(job: tuple[str, str, str, int, int, int, str]) -> dict[str, Any]:
    """One navigation run: ``navigate_run``'s loop with the ablation's controller overrides."""
    from cfql.benchmark.navsuite import generate_navigation
    from cfql.controller import RobotBatch
    from cfql.experiments.planner import scene_from_arena, shortest_path
    from cfql.runs import drive_to_goal, run_world
    from cfql.sim.arena import resolve_arena

    engine, agent, name, start, seed, max_steps, ablate = job
    if not name.startswith("nav-") or name.endswith(".toml"):
        arena, world = run_world(str(resolve_arena(name)), seed, engine=engine)
        name = arena.name
    else:
        text, _ = generate_navigation(int(name.rsplit("-", 1)[1]))
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"{name}.toml"
            path.write_text(text)
            arena, world = run_world(str(path), seed, engine=engine)
    world.reset_to_start(start)
    robot = RobotBatch(agent, 1, [seed], mode="navigate", **_overrides(ablate))
    xy: list[tuple[float, float]] = []

    def record(t: int, poses: np.ndarray, *_: Any) -> None:
        xy.append((float(poses[0][0]), float(poses[0][1])))

    steps_to_goal, _, steps = drive_to_goal(world, robot, max_steps, on_step=record)
    a = np.array(xy)
    path_m = float(np.sum(np.hypot(*np.diff(a, axis=0).T))) if len(a) > 1 else 0.0
    tail = a[-WEDGE_STEPS:]
    moved = float(np.max(np.hypot(*(tail - tail[-1]).T))) if len(tail) else 0.0
    reached = bool(steps_to_goal[0] >= 0)
    x, y, _ = arena.starts[start]
    plan = shortest_path(scene_from_arena(arena), (x, y), 0.0285)
    return {"engine": engine, "agent": agent, "arena": name, "start": start, "seed": seed,
            "ablate": ablate, "reached": reached, "steps": steps,
            "path_m": path_m, "shortest_m": plan.length_m if plan else None,
            "wedged": (not reached) and moved < WEDGE_M}


def main() -> None:
    from cfql.benchmark.navsuite import navigation_names
    from cfql.errors import InputError
    from cfql.sim.arena import resolve_arena
    from cfql.sim.load import load_arena

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--arenas", type=int, default=20)
    ap.add_argument("--first-arena", type=int, default=0,
                    help="generator seed of the first arena (the defaults' arenas are 0..19: "
                    "choose parameters on others, for example --first-arena 100)")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--engines", nargs="+", default=["cfql"])
    ap.add_argument("--agents", nargs="+", default=["ql", "fql", "cfql"])
    ap.add_argument("--max-steps", type=int, default=10_000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--ablate", nargs="+", default=["none"],
                    help="hand-written layers turned off in turn: " + ", ".join(ABLATIONS)
                    + " (none: the full controller), or KEY=INT,... controller overrides")
    ap.add_argument("--arena-file", nargs="+", default=[],
                    help="arena TOML files or shipped arena names (reference, ...) to run "
                    "instead of the generated suite")
    ap.add_argument("--first-seed", type=int, default=0, help="first run seed")
    ap.add_argument("--json", help="write every run's figures here")
    args = ap.parse_args()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    names = args.arena_file or navigation_names(args.arenas, args.first_arena)
    try:  # A bad --arena-file: one line, before any run.
        for name in args.arena_file:
            load_arena(resolve_arena(name))
    except InputError as e:
        print(f"bench_navigation: {e}", file=sys.stderr)
        raise SystemExit(2) from None
    jobs = [(e, a, n, k, s, args.max_steps, x) for x in args.ablate for e in args.engines
            for a in args.agents for n in names for k in range(3) for s in seeds]
    with ProcessPoolExecutor(args.jobs) as pool:
        runs = list(pool.map(_one, jobs, chunksize=4))
    for x, e, a in ((x, e, a) for x in args.ablate for e in args.engines for a in args.agents):
        rs = [r for r in runs if r["engine"] == e and r["agent"] == a and r["ablate"] == x]
        ok = [r for r in rs if r["reached"]]
        ratio = [r["path_m"] / r["shortest_m"] for r in ok if r["shortest_m"]]
        label = "full" if x == "none" else (x + " off" if x in ABLATIONS else x)
        print(f"{label:12s} {e:7s} {a:5s} success {len(ok)}/{len(rs)} "
              f"({100 * len(ok) / len(rs):.1f} %), wedged {sum(r['wedged'] for r in rs)}, "
              f"median path / shortest {np.median(ratio) if ratio else math.nan:.2f}")
        kinds: dict[str, list[bool]] = {}
        for r in rs:
            kind = r["arena"].split("-")[1] if r["arena"].startswith("nav-") else r["arena"]
            kinds.setdefault(kind, []).append(r["reached"])
        print("                     by kind: " + ", ".join(f"{k} {sum(v)}/{len(v)}"
                                                       for k, v in sorted(kinds.items())))
    if args.json:
        Path(args.json).write_text(json.dumps(runs, indent=1))


if __name__ == "__main__":
    main()
