"""Long run: 10^6 control steps of batched navigation, with memory measured.

A batch of robots runs the full subsumption controller with online learning in the reference
arena for ``--steps`` control steps (one step = sense, controller step, world step for every
robot). Robots that reach the goal stay stopped there (the stop behaviour holds them), and a
robot that has been at the goal for ``--restart-after`` steps is put back at a start, so the
whole run keeps navigating. Resident memory (RSS, from /proc/self/statm) is sampled at the
start (after setup), after a warm-up of 1 % of the steps, every 10 % and at the end.

Usage::

    python bench/long_run.py                      # 10^6 steps x 8 robots, prints a summary
    python bench/long_run.py --steps 100000 --json out.json

Prints the steps, robot-steps per second, RSS at start / after warm-up / at end (MiB) and the
growth after warm-up, and the goal arrivals. Exit status 1 when the controller produced an
illegal command or behaviour (it must keep running whatever the sensors say).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def rss_mib() -> float:
    """Resident set size of this process in MiB (Linux /proc/self/statm)."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def long_run(
    steps: int = 1_000_000,
    robots: int = 8,
    agent: str = "cfql",
    seed: int = 0,
    arena_path: str | None = None,
    restart_after: int = 50,
) -> dict[str, Any]:
    """Run the batch and return the figures (see the module docstring)."""
    from cfql.controller import BEHAVIOURS, RobotBatch
    from cfql.sim import SimParams, World, load_arena

    arena = load_arena(arena_path or REPO / "arenas" / "reference.toml")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,)))
    world = World(arena, n_robots=robots, params=SimParams(), rng=rng)
    n_starts = len(arena.starts)
    starts = np.asarray(arena.starts, dtype=np.float64)
    world.reset_to_start(np.arange(robots) % n_starts)
    batch = RobotBatch(agent, robots, list(range(seed, seed + robots)), mode="navigate")
    stop = BEHAVIOURS.index("stop")
    lx, ly = arena.light_position_m
    goal2 = arena.goal_radius_m**2
    limit = world.params.speed_limit
    at_goal_for = np.zeros(robots, dtype=np.int64)
    arrivals = 0
    bad_steps = 0
    samples: list[tuple[int, float]] = [(0, rss_mib())]
    warm = max(1, steps // 100)
    every = max(1, steps // 10)
    t0 = time.perf_counter()
    for t in range(1, steps + 1):
        wheels, behaviours, _ = batch.step(world.sense())
        if np.abs(wheels.astype(np.int32)).max() > limit or behaviours.max() >= len(BEHAVIOURS):
            bad_steps += 1
        pose = world.poses
        here = (behaviours == stop) & ((pose[:, 0] - lx) ** 2 + (pose[:, 1] - ly) ** 2 <= goal2)
        arrivals += int(np.count_nonzero(here & (at_goal_for == 0)))
        at_goal_for = np.where(here, at_goal_for + 1, 0)
        world.step(wheels)
        done = at_goal_for >= restart_after
        if done.any():
            # Put arrived robots back at a start; World.reset places every robot, so keep the
            # others where they are.
            poses = world.poses.copy()
            idx = np.flatnonzero(done)
            poses[idx] = starts[(idx + t) % n_starts]
            world.reset(poses)
            at_goal_for[idx] = 0
        if t == warm or t % every == 0:
            samples.append((t, rss_mib()))
    wall = time.perf_counter() - t0
    rss_warm = next(r for s, r in samples if s == warm)
    return {
        "agent": agent,
        "robots": robots,
        "steps": steps,
        "robot_steps": steps * robots,
        "wall_s": round(wall, 3),
        "robot_steps_per_s": round(steps * robots / wall, 1),
        "rss_start_mib": round(samples[0][1], 2),
        "rss_after_warmup_mib": round(rss_warm, 2),
        "rss_end_mib": round(samples[-1][1], 2),
        "rss_growth_after_warmup_mib": round(samples[-1][1] - rss_warm, 2),
        "rss_samples": [[s, round(r, 2)] for s, r in samples],
        "goal_arrivals": arrivals,
        "illegal_steps": bad_steps,
        "q_finite": bool(all(np.all(np.isfinite(batch.get_q_all(w))) for w in ("avoid", "seek"))),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=1_000_000, help="control steps (default 10^6)")
    ap.add_argument("--robots", type=int, default=8, help="robots in the batch (default 8)")
    ap.add_argument("--agent", choices=("ql", "fql", "cfql"), default="cfql")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    res = long_run(args.steps, args.robots, args.agent, args.seed)
    print(
        f"long_run: {res['agent']} x {res['robots']} robots, {res['steps']} steps "
        f"({res['robot_steps']} robot-steps) in {res['wall_s']} s = "
        f"{res['robot_steps_per_s']:.0f} robot-steps/s"
    )
    print(
        f"long_run: RSS start {res['rss_start_mib']} MiB, after warm-up "
        f"{res['rss_after_warmup_mib']} MiB, end {res['rss_end_mib']} MiB "
        f"(growth after warm-up {res['rss_growth_after_warmup_mib']} MiB)"
    )
    print(
        f"long_run: {res['goal_arrivals']} goal arrivals, {res['illegal_steps']} illegal steps, "
        f"q-values finite: {res['q_finite']}"
    )
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1) + "\n")
    return 0 if res["illegal_steps"] == 0 and res["q_finite"] else 1


if __name__ == "__main__":
    sys.exit(main())
