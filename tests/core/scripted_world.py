"""A small scripted world for the learner tests: a Khepera-like robot in a walled square room.

Deliberately simple and self-contained (the real simulator lives in ``cfql.sim``): a disc
robot (radius 2.85 cm, wheel radius 0.8 cm, axle 5.3 cm) in a 0.5 m x 0.5 m room with one
cylinder; two IR rays at +-30 degrees from the heading, starting on the body, read
``1023 * (1 - d / 5 cm)`` (0 beyond 5 cm, the Khepera-like table of docs/simulator.md);
differential-drive kinematics with a 32 ms step; a move that would overlap a wall or the
cylinder is not applied. Wheel commands are speed units (0.1 rad/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ROOM_M = 0.5
CYLINDER = (0.30, 0.25, 0.06)  # centre x, y and radius, metres
BODY_M = 0.0285
WHEEL_M = 0.008
AXLE_M = 0.053
DT_S = 0.032
IR_RANGE_M = 0.05
IR_ANGLE_RAD = math.radians(30.0)


def _ray_distance(x: float, y: float, angle: float) -> float:
    """Distance (m) from (x, y) along ``angle`` to the first wall or cylinder surface."""
    dx, dy = math.cos(angle), math.sin(angle)
    best = math.inf
    for pos, d, lo, hi in ((x, dx, 0.0, ROOM_M), (y, dy, 0.0, ROOM_M)):
        if d > 1e-12:
            best = min(best, (hi - pos) / d)
        elif d < -1e-12:
            best = min(best, (lo - pos) / d)
    cx, cy, r = CYLINDER
    fx, fy = x - cx, y - cy
    b = fx * dx + fy * dy
    c = fx * fx + fy * fy - r * r
    disc = b * b - c
    if disc >= 0.0:
        t = -b - math.sqrt(disc)
        if t >= 0.0:
            best = min(best, t)
    return best


def _clear(x: float, y: float) -> bool:
    cx, cy, r = CYLINDER
    inside = BODY_M <= x <= ROOM_M - BODY_M and BODY_M <= y <= ROOM_M - BODY_M
    return inside and math.hypot(x - cx, y - cy) >= r + BODY_M


@dataclass
class ScriptedWorld:
    """The room and the robot's pose (metres, radians)."""

    x: float = 0.1
    y: float = 0.1
    heading: float = 0.0
    collisions: int = 0

    def sense(self) -> tuple[int, int]:
        """(ir0, ir1): left (+30 degrees) and right (-30 degrees) IR values, 0..1023."""
        out = []
        for side in (1.0, -1.0):
            a = self.heading + side * IR_ANGLE_RAD
            sx, sy = self.x + BODY_M * math.cos(a), self.y + BODY_M * math.sin(a)
            d = _ray_distance(sx, sy, a)
            out.append(int(round(1023.0 * max(0.0, 1.0 - d / IR_RANGE_M))))
        return out[0], out[1]

    def step(self, left: int, right: int) -> None:
        """Applies one control step of wheel speeds (speed units)."""
        wl, wr = 0.1 * left, 0.1 * right
        v = WHEEL_M * (wl + wr) / 2.0
        w = WHEEL_M * (wr - wl) / AXLE_M
        heading = self.heading + w * DT_S
        x = self.x + v * DT_S * math.cos(heading)
        y = self.y + v * DT_S * math.sin(heading)
        self.heading = math.atan2(math.sin(heading), math.cos(heading))
        if _clear(x, y):
            self.x, self.y = x, y
        else:
            self.collisions += 1


def random_start(rng: np.random.Generator) -> ScriptedWorld:
    """A collision-free pose drawn from ``rng``."""
    while True:
        x, y = rng.uniform(BODY_M, ROOM_M - BODY_M, size=2)
        if _clear(float(x), float(y)):
            return ScriptedWorld(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
