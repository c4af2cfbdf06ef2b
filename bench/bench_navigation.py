"""Navigation on the generated navigation suite, in one engine or both.

Every learner drives the full subsumption controller (learning online) from every start of
``--arenas`` generated navigation arenas (``cfql arena generate --task navigation``: the light
behind a wall with a gap, a U-trap, a corridor or a corner), ``--seeds`` seeds each, for at most
``--max-steps`` control steps. Printed per engine and agent: the success rate, the wedged runs
(a failed run whose robot moved less than 2 cm over its last 1000 steps) and the median path
over the shortest collision-free path of the project's planner (runs that reached the light).

Usage::

    python3 bench/bench_navigation.py [--arenas 20] [--seeds 5] [--engines cfql mujoco]
        [--agents ql fql cfql] [--max-steps 10000] [--jobs 2] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

#: A failed run is wedged when its robot moved less than this over its last WEDGE_STEPS steps.
WEDGE_M, WEDGE_STEPS = 0.02, 1000


def _one(job: tuple[str, str, str, int, int, int]) -> dict[str, Any]:
    from cfql.benchmark.navsuite import generate_navigation
    from cfql.experiments.planner import scene_from_arena, shortest_path
    from cfql.runs import navigate_run

    engine, agent, name, start, seed, max_steps = job
    text, arena = generate_navigation(int(name.rsplit("-", 1)[1]))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.toml"
        path.write_text(text)
        run = navigate_run(str(path), agent, start, seed, max_steps, engine=engine)
    xy = np.array([row[1:3] for row in run["trajectory"]])
    tail = xy[-WEDGE_STEPS:]
    moved = float(np.max(np.hypot(*(tail - tail[-1]).T))) if len(tail) else 0.0
    x, y, _ = arena.starts[start]
    plan = shortest_path(scene_from_arena(arena), (x, y), 0.0285)
    return {"engine": engine, "agent": agent, "arena": name, "start": start, "seed": seed,
            "reached": run["reached"], "steps": run["steps"],
            "path_m": run["path_length_m"], "shortest_m": plan.length_m if plan else None,
            "wedged": (not run["reached"]) and moved < WEDGE_M}


def main() -> None:
    from cfql.benchmark.navsuite import navigation_names

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--arenas", type=int, default=20)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--engines", nargs="+", default=["cfql"])
    ap.add_argument("--agents", nargs="+", default=["ql", "fql", "cfql"])
    ap.add_argument("--max-steps", type=int, default=10_000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", help="write every run's figures here")
    args = ap.parse_args()
    jobs = [(e, a, n, k, s, args.max_steps) for e in args.engines for a in args.agents
            for n in navigation_names(args.arenas) for k in range(3) for s in range(args.seeds)]
    with ProcessPoolExecutor(args.jobs) as pool:
        runs = list(pool.map(_one, jobs, chunksize=4))
    for e in args.engines:
        for a in args.agents:
            rs = [r for r in runs if r["engine"] == e and r["agent"] == a]
            ok = [r for r in rs if r["reached"]]
            ratio = [r["path_m"] / r["shortest_m"] for r in ok if r["shortest_m"]]
            print(f"{e:7s} {a:5s} success {len(ok)}/{len(rs)} "
                  f"({100 * len(ok) / len(rs):.1f} %), wedged {sum(r['wedged'] for r in rs)}, "
                  f"median path / shortest {np.median(ratio) if ratio else math.nan:.2f}")
            kinds: dict[str, list[bool]] = {}
            for r in rs:
                kinds.setdefault(r["arena"].split("-")[1], []).append(r["reached"])
            print("        by kind: " + ", ".join(f"{k} {sum(v)}/{len(v)}"
                                                 for k, v in sorted(kinds.items())))
    if args.json:
        Path(args.json).write_text(json.dumps(runs, indent=1))


if __name__ == "__main__":
    main()
