"""What the stuck watch sees of a pinned robot: how much its watched sum changes over a window.

The stuck watch (``cfql_wander_watch()``) compares, at the end of every window of
``stuck_steps`` (64) driving steps, the sum ``light_l + light_r + (ir_l + ir_r) / 2`` with the
previous window end's; within ``stuck_band`` for two windows in a row, the robot is stuck. This
benchmark pins a robot (noise on, driving straight on at speed 80 for 700 steps) in the poses
below and prints, per engine and pose, the distribution of the change of that sum over 64 steps
(steps 200 onwards) and the share of windows within each band of ``--bands``: the share a band
catches of a pinned robot.

Poses (a 1 m arena, the light at its centre, a 30 cm wall 20 cm below it): the nose on a side
wall, in a corner, and on the wall's lower face, 4 seeds each.

Usage::

    python3 bench/bench_stuck.py [--engines cfql mujoco] [--bands 2 4 8 16] [--seeds 4]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

#: (name, x m, y m, heading deg): nose on a wall, in a corner, on the inner wall's face.
POSES = (("side wall", 0.5, 0.03, 270), ("corner", 0.04, 0.04, 225),
         ("inner wall", 0.5, 0.25, 90))

ARENA = """name = "pinned"

[arena]
width_m = 1
height_m = 1

[light]
position_m = [0.5, 0.5]

[goal]
radius_m = 0.05

[[obstacles]]
shape = "box"
center_m = [0.5, 0.3]
size_m = [0.3, 0.04]
angle_deg = 0
""" + "".join(f"""
[[starts]]
position_m = [{x}, {y}]
heading_deg = {h}
""" for _, x, y, h in POSES)

#: Window of the watch (``CFQL_WANDER_STUCK_STEPS_DEFAULT``), settling steps, run length.
WINDOW, SETTLE, STEPS = 64, 200, 700


def changes(arena: Path, engine: str, start: int, seed: int) -> np.ndarray:
    """The watched sum's change over every WINDOW-step span of one pinned run."""
    from cfql.runs import run_world

    _, world = run_world(str(arena), seed, engine=engine)
    world.reset_to_start(start)
    sums = []
    for _ in range(STEPS):
        r = world.sense()[0].astype(np.int64)
        sums.append(r[2] + r[3] + ((r[0] + r[1]) >> 1))
        world.step(np.array([[80, 80]]))
    s = np.array(sums[SETTLE:])
    return np.abs(s[WINDOW:] - s[:-WINDOW])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--engines", nargs="+", default=["cfql", "mujoco"])
    ap.add_argument("--bands", nargs="+", type=int, default=[2, 4, 8, 16])
    ap.add_argument("--seeds", type=int, default=4)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        arena = Path(tmp) / "pinned.toml"
        arena.write_text(ARENA)
        print(f"{'engine':7s} {'pose':11s} {'mean':>5s} {'p95':>5s} {'max':>5s}  "
              + "  ".join(f"<= {b:<3d}" for b in args.bands))
        for engine in args.engines:
            for k, (name, *_) in enumerate(POSES):
                d = np.concatenate([changes(arena, engine, k, s) for s in range(args.seeds)])
                shares = "  ".join(f"{np.mean(d <= b):6.2f}" for b in args.bands)
                print(f"{engine:7s} {name:11s} {d.mean():5.1f} {np.percentile(d, 95):5.1f} "
                      f"{d.max():5d}  {shares}")


if __name__ == "__main__":
    main()
