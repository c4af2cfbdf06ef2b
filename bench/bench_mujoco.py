"""The MuJoCo engine: its speed on the benchmark's evaluation load, and the scripted manoeuvres
in both engines side by side.

Speed: ``--poses`` robots (default 20) from random free poses of ``--arena``, each driven
``--steps`` control steps (default 1000) by the Braitenberg baseline through the benchmark's own
rollout (``cfql.benchmark.evaluate.rollout``: ``sense`` and ``step`` per control step, noise
on), once in ``MujocoWorld`` and once in the kernel's ``World``. The target is the MuJoCo run
in at most 60 s. Printed: wall-clock and process CPU seconds, and microseconds per robot-step.

Manoeuvres: every manoeuvre of ``cfql.sim.manoeuvres`` (noise off) in both engines, with the
total turn (rad), path (m) and collided steps of each, and their differences against the
comparison's targets (0.3 rad, 2 cm).

Contact sweep (``--sweep``): the manoeuvres in MuJoCo again with the physical values that decide
a contact changed (the chassis' friction against walls, the wheels' friction on the floor and the
motors' torque limit; none is given by the paper), each setting's three contact manoeuvres and
how many of the nine meet the targets. Written to ``--sweep-out``
(``bench/results/contact_sweep.json``) and printed as markdown.

Usage::

    python bench/bench_mujoco.py [--arena reference] [--poses 20] [--steps 1000] [--seed 0]
                                 [--skip-speed] [--skip-manoeuvres] [--sweep]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import time
from typing import Any

import numpy as np

from cfql.benchmark.evaluate import random_poses, rollout
from cfql.benchmark.policies import BraitenbergPolicy
from cfql.fileio import atomic_write_json
from cfql.sim import SimParams, load_arena, make_world, resolve_arena
from cfql.sim.manoeuvres import MANOEUVRES, run_manoeuvre
from cfql.sim.mujoco import MujocoParams, MujocoWorld

#: The comparison's targets: |turn difference| in rad and |path difference| in m.
TURN_TARGET_RAD, PATH_TARGET_M = 0.3, 0.02
#: The speed target for the default load, seconds.
SPEED_TARGET_S = 60.0
#: The contact sweep's grid: chassis friction against walls, motor torque limit (N m) and tyre
#: friction on the floor; the defaults (0.3, 0.005, 1.0) are among them.
SWEEP = {"body_friction": (0.3, 0.6, 1.0, 1.5),
         "motor_torque_limit_nm": (0.0025, 0.005, 0.01),
         "wheel_friction": (0.7, 1.0)}
#: The manoeuvres with a contact, the sweep's columns.
CONTACT_MANOEUVRES = ("wall_pivot", "wall_forward_45", "corner_pivot")


def time_rollout(engine: str, arena_name: str, poses: int, steps: int, seed: int
                 ) -> dict[str, float]:
    """Seconds (wall, CPU) of one rollout of ``poses`` robots for ``steps`` steps."""
    arena = load_arena(resolve_arena(arena_name))
    seqs = np.random.SeedSequence(seed).spawn(3)
    pose_rng, sim_rng, policy_rng = (np.random.default_rng(s) for s in seqs)
    world = make_world(engine, arena, poses, SimParams(), sim_rng)
    world.reset(random_poses(world, poses, pose_rng))
    wall, cpu = time.perf_counter(), time.process_time()
    totals = rollout(BraitenbergPolicy(), world, steps, policy_rng)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return {"wall_s": wall, "cpu_s": cpu, "us_per_robot_step": 1e6 * wall / (poses * steps),
            "collisions": float(np.sum(totals["collisions"]))}


def print_speed(args: argparse.Namespace) -> None:
    print(f"speed: {args.poses} poses x {args.steps} steps, Braitenberg policy, arena "
          f"{args.arena}, noise on, {os.cpu_count()} CPUs, load average "
          f"{os.getloadavg()[0]:.2f}")
    for engine in ("mujoco", "cfql"):
        r = time_rollout(engine, args.arena, args.poses, args.steps, args.seed)
        note = ""
        if engine == "mujoco":
            met = "met" if r["wall_s"] <= SPEED_TARGET_S else "MISSED"
            note = f"  (target <= {SPEED_TARGET_S:g} s: {met})"
        print(f"  {engine:7s} wall {r['wall_s']:8.3f} s  cpu {r['cpu_s']:8.3f} s  "
              f"{r['us_per_robot_step']:9.2f} us/robot-step  collision steps "
              f"{int(r['collisions'])}{note}")


def print_manoeuvres() -> None:
    def mujoco_world(arena, params, rng):  # noqa: ANN001, ANN202 - the runner's factory
        return MujocoWorld(arena, 1, params, rng)

    print("manoeuvres (noise off, 64 steps): turn rad, path m, collided steps")
    print(f"  {'manoeuvre':16s} {'turn cfql':>9s} {'turn mj':>8s} {'path cfql':>9s} "
          f"{'path mj':>8s} {'coll cfql':>9s} {'coll mj':>7s} {'|dturn|':>8s} {'|dpath|':>8s}  "
          "target")
    met = 0
    for name, build in MANOEUVRES.items():
        m = build()
        a, b = run_manoeuvre(m), run_manoeuvre(m, make_world=mujoco_world)
        dt, dp = abs(a.turn_rad - b.turn_rad), abs(a.path_m - b.path_m)
        ok = dt <= TURN_TARGET_RAD and dp <= PATH_TARGET_M
        met += ok
        print(f"  {name:16s} {a.turn_rad:9.4f} {b.turn_rad:8.4f} {a.path_m:9.4f} "
              f"{b.path_m:8.4f} {a.collided_steps:9d} {b.collided_steps:7d} {dt:8.4f} "
              f"{dp:8.4f}  {'met' if ok else 'MISSED'}")
    print(f"  {met} of {len(MANOEUVRES)} within {TURN_TARGET_RAD} rad and "
          f"{PATH_TARGET_M * 100:g} cm")


def _outcome(o: Any) -> dict[str, float]:
    return {"turn_rad": round(o.turn_rad, 4), "path_m": round(o.path_m, 5)}


def contact_sweep(grid: dict[str, tuple[float, ...]] = SWEEP) -> dict[str, Any]:
    """Every manoeuvre in MuJoCo at each point of ``grid`` (fields of :class:`MujocoParams`),
    against the kernel's outcome: the contact manoeuvres' figures and the count within target."""
    kernel = {name: run_manoeuvre(build()) for name, build in MANOEUVRES.items()}
    rows = []
    for values in itertools.product(*grid.values()):
        setting = dict(zip(grid, values, strict=True))
        mp = dataclasses.replace(MujocoParams(), **setting)

        def world(arena, params, rng, mp=mp):  # noqa: ANN001, ANN202 - the runner's factory
            return MujocoWorld(arena, 1, params, rng, mujoco_params=mp)

        met, contact = 0, {}
        for name, build in MANOEUVRES.items():
            o = run_manoeuvre(build(), make_world=world)
            met += (abs(o.turn_rad - kernel[name].turn_rad) <= TURN_TARGET_RAD
                    and abs(o.path_m - kernel[name].path_m) <= PATH_TARGET_M)
            if name in CONTACT_MANOEUVRES:
                contact[name] = _outcome(o)
        rows.append({**setting, "manoeuvres": contact, "within_target": met})
    return {"command": "python bench/bench_mujoco.py --skip-speed --skip-manoeuvres --sweep",
            "targets": {"turn_rad": TURN_TARGET_RAD, "path_m": PATH_TARGET_M},
            "manoeuvres": len(MANOEUVRES),
            "kernel": {name: _outcome(kernel[name]) for name in CONTACT_MANOEUVRES},
            "rows": rows}


def print_sweep(path: str) -> None:
    out = contact_sweep()
    atomic_write_json(path, out)
    cols = " | ".join(CONTACT_MANOEUVRES)
    print("contact sweep (turn rad / path cm; the kernel: " + ", ".join(
        f"{n} {k['turn_rad']:.2f} / {100 * k['path_m']:.2f}" for n, k in out["kernel"].items())
        + ")")
    print(f"| body friction | torque limit N m | tyre friction | {cols} | within target |")
    print("|---|---|---|" + "---|" * len(CONTACT_MANOEUVRES) + "---|")
    for r in out["rows"]:
        cells = " | ".join(f"{m['turn_rad']:.2f} / {100 * m['path_m']:.2f}"
                           for m in r["manoeuvres"].values())
        print(f"| {r['body_friction']} | {r['motor_torque_limit_nm']} | {r['wheel_friction']} | "
              f"{cells} | {r['within_target']} of {out['manoeuvres']} |")
    print(f"-> {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arena", default="reference")
    ap.add_argument("--poses", type=int, default=20)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skip-speed", action="store_true")
    ap.add_argument("--skip-manoeuvres", action="store_true")
    ap.add_argument("--sweep", action="store_true",
                    help="also run the contact sweep over the physical values")
    ap.add_argument("--sweep-out", default="bench/results/contact_sweep.json")
    args = ap.parse_args()
    if not args.skip_speed:
        print_speed(args)
    if not args.skip_manoeuvres:
        print_manoeuvres()
    if args.sweep:
        print_sweep(args.sweep_out)


if __name__ == "__main__":
    main()
