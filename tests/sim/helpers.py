"""Helpers shared by the simulator tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cfql.sim import Arena

ARENAS = Path(__file__).resolve().parents[2] / "arenas"


def free_poses(arena: Arena, n: int, rng: np.random.Generator, radius: float = 0.0285,
               near: float | None = None) -> np.ndarray:
    """n random poses whose body is clear of everything; with ``near``, within that
    distance (m) of a wall or obstacle so the IR sensors see something."""
    out: list[tuple[float, float, float]] = []
    while len(out) < n:
        x = rng.uniform(radius, arena.width_m - radius)
        y = rng.uniform(radius, arena.height_m - radius)
        c = arena.clearance(x, y)
        if c < radius + 1e-9 or (near is not None and c > radius + near):
            continue
        out.append((x, y, rng.uniform(-np.pi, np.pi)))
    return np.array(out)
