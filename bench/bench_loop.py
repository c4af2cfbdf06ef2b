"""Throughput of the whole control loop: simulator + controllers, in robot-steps per second.

One loop step is ``world.sense()`` -> one ``RobotBatch.step()`` call for all robots (the C
subsumption controllers with online learning) -> ``world.step(wheels)``. Robots are spread over
the arena's starts, in navigation mode, with the default sensor and slip noise on.

Usage::

    python bench/bench_loop.py                    # 1024 robots, 400 steps, every agent
    python bench/bench_loop.py --robots 1 --steps 3000 --agents cfql

Prints, per agent, the whole-loop figure and the split between the controller call and the
simulator calls (sense + step). Timings are wall-clock (time.perf_counter), best of --repeat runs.

With ``--success`` it instead measures navigation: robots 0..N-1 (seeds 0..N-1, online learning
from empty tables) from each start, and the share that reached the goal (stop behaviour active
within ``arena.goal_radius_m`` of the light) within ``--steps`` steps::

    python bench/bench_loop.py --success --robots 20 --steps 5000
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cfql.controller import AGENTS, BEHAVIOURS, RobotBatch
from cfql.sim import SimParams, World, load_arena


def run(agent: str, arena_path: str, n: int, steps: int, seed: int) -> tuple[float, float, float]:
    """One timed run; returns (total_s, controller_s, simulator_s) for ``steps`` loop steps."""
    arena = load_arena(arena_path)
    world = World(arena, n, SimParams(), rng=np.random.default_rng(seed))
    world.reset_to_start(np.arange(n) % len(arena.starts))
    robots = RobotBatch(agent, n, list(range(seed, seed + n)))
    t_ctrl = t_sim = 0.0
    t0 = time.perf_counter()
    for _ in range(steps):
        a = time.perf_counter()
        sensors = world.sense()
        b = time.perf_counter()
        wheels, _, _ = robots.step(sensors)
        c = time.perf_counter()
        world.step(wheels)
        d = time.perf_counter()
        t_sim += (b - a) + (d - c)
        t_ctrl += c - b
    return time.perf_counter() - t0, t_ctrl, t_sim


def success(agent: str, arena_path: str, n: int,
            steps: int) -> tuple[list[tuple[float, float, float]], np.ndarray, int, int]:
    """Navigation from every start.

    Returns:
        Per start (share reached, median steps to reach, mean refused moves per robot); refused
        moves (collisions) counted by the behaviour that commanded them, (4,) in
        :data:`cfql.controller.BEHAVIOURS` order; contact onsets (a refused move after a free
        one); onsets with both IR values <= 50, i.e. an obstacle the avoid layer did not see.
    """
    arena = load_arena(arena_path)
    lx, ly = arena.light_position_m
    out = []
    by_behaviour = np.zeros(4, dtype=np.int64)
    onsets = blind = 0
    for k in range(len(arena.starts)):
        world = World(arena, n, SimParams(), rng=np.random.default_rng(k))
        world.reset_to_start(k)
        robots = RobotBatch(agent, n, list(range(n)))
        reached = np.zeros(n, dtype=bool)
        t_reach = np.zeros(n)
        was_blocked = np.zeros(n, dtype=bool)
        for t in range(steps):
            sensors = world.sense()
            wheels, behaviours, _ = robots.step(sensors)
            blocked = world.step(wheels)
            by_behaviour += np.bincount(behaviours[blocked], minlength=4)
            onset = blocked & ~was_blocked
            onsets += int(onset.sum())
            blind += int((onset & (sensors[:, 0] <= 50) & (sensors[:, 1] <= 50)).sum())
            was_blocked = blocked
            pose = world.poses
            near = np.hypot(pose[:, 0] - lx, pose[:, 1] - ly) <= arena.goal_radius_m
            hit = (behaviours == 2) & near & ~reached
            t_reach[hit] = t + 1
            reached |= hit
        med = float(np.median(t_reach[reached])) if reached.any() else float("nan")
        out.append((float(reached.mean()), med, float(world.collisions.mean())))
    return out, by_behaviour, onsets, blind


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--arena", default="arenas/reference.toml")
    ap.add_argument("--agents", nargs="+", default=list(AGENTS), choices=AGENTS)
    ap.add_argument("--success", action="store_true",
                    help="measure navigation success per start instead of speed")
    args = ap.parse_args()
    if args.success:
        print(f"navigation from every start, {args.robots} seeds, budget {args.steps} steps")
        for agent in args.agents:
            rows, by_behaviour, onsets, blind = success(agent, args.arena, args.robots,
                                                        args.steps)
            cells = "  ".join(f"start {k}: {r:4.0%} (median {m:.0f} steps, {c:.0f} collisions)"
                              for k, (r, m, c) in enumerate(rows))
            print(f"{agent:5s} {cells}")
            share = by_behaviour / max(1, int(by_behaviour.sum()))
            split = ", ".join(f"{name} {x:.0%}" for name, x in zip(BEHAVIOURS, share, strict=True))
            print(f"      refused moves by behaviour: {split}; contact onsets {onsets}, "
                  f"{blind} of them with both IR <= 50 (unseen obstacle)")
        return
    print(f"whole loop, {args.robots} robots x {args.steps} steps, best of {args.repeat}")
    print(f"{'agent':6s} {'robot-steps/s':>14s} {'controller':>14s} {'simulator':>14s}"
          f" {'ctrl share':>10s}")
    for agent in args.agents:
        best = min((run(agent, args.arena, args.robots, args.steps, 1000 * r)
                    for r in range(args.repeat)), key=lambda t: t[0])
        total, ctrl, sim = best
        rs = args.robots * args.steps
        print(f"{agent:6s} {rs / total:14.3e} {rs / ctrl:14.3e} {rs / sim:14.3e}"
              f" {ctrl / total:10.1%}")


if __name__ == "__main__":
    main()
