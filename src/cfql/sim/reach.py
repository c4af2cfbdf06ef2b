"""Reachability of the goal: can a robot body get from each start to the goal circle at all?

An arena whose light is walled in, or whose start is boxed in, is a bad input: every navigation
run on it would fail. The check floods a grid of body-centre positions (5 mm pitch) over the free
space of the body disc, so a route narrower than the body plus about one grid pitch counts as
closed; the message says so.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cfql.sim.params import SimParams
from cfql.sim.world import World

if TYPE_CHECKING:
    from cfql.sim.arena import Arena

#: Grid pitch of the flood fill, metres.
PITCH_M = 0.005
#: Grid points tested for overlap per call, so the pose buffer stays a few megabytes.
_CHUNK = 1 << 18


def _free_grid(arena: Arena, radius_m: float,
               pitch: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    xs = np.arange(radius_m, arena.width_m - radius_m + 1e-12, pitch)
    ys = np.arange(radius_m, arena.height_m - radius_m + 1e-12, pitch)
    world = World(arena, 1, SimParams.noiseless())
    free = np.empty((len(xs), len(ys)), dtype=bool)
    rows = max(1, _CHUNK // max(1, len(ys)))
    for i0 in range(0, len(xs), rows):
        gx, gy = np.meshgrid(xs[i0 : i0 + rows], ys, indexing="ij")
        poses = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
        free[i0 : i0 + rows] = ~world.overlapping(poses, inside=False).reshape(gx.shape)
    return free, xs, ys


def _spread_rows(free: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """Every run of free cells along axis 1 that holds a reached cell becomes reached."""
    h, w = free.shape
    f = np.zeros((h, w + 1), dtype=bool)  # A blocked column ends every row's last run.
    f[:, :w] = free
    r = np.zeros_like(f)
    r[:, :w] = reach
    fl, rl = f.ravel(), r.ravel()
    run_start = fl & ~np.concatenate(([False], fl[:-1]))
    ids = np.cumsum(run_start) * fl  # Run number of each free cell, 0 for blocked cells.
    hit = np.zeros(int(ids.max()) + 1, dtype=bool)
    hit[ids[rl & fl]] = True
    hit[0] = False
    return hit[ids].reshape(h, w + 1)[:, :w]


def _flood(free: np.ndarray, seed: tuple[int, int]) -> np.ndarray:
    """The 4-connected free region holding ``seed``: alternate row and column run fills,
    which converge in about as many rounds as the region's paths have turns."""
    reach = np.zeros_like(free)
    reach[seed] = free[seed]
    while True:
        grown = _spread_rows(free, reach)
        grown = _spread_rows(free.T, grown.T).T
        if np.array_equal(grown, reach):
            return reach
        reach = grown


def unreachable_starts(arena: Arena, radius_m: float, first_only: bool = False) -> list[int]:
    """Indices of the starts from which no body-centre path reaches the goal circle
    (only the first such start with ``first_only``, which bounds the work to one failed
    flood)."""
    free, xs, ys = _free_grid(arena, radius_m, PITCH_M)
    lx, ly = arena.light_position_m
    goal = (xs[:, None] - lx) ** 2 + (ys[None, :] - ly) ** 2 <= arena.goal_radius_m**2
    reached_from: list[np.ndarray] = []
    bad = []
    for k, (x, y, _) in enumerate(arena.starts):
        i = int(np.clip(np.rint((x - xs[0]) / PITCH_M), 0, len(xs) - 1))
        j = int(np.clip(np.rint((y - ys[0]) / PITCH_M), 0, len(ys) - 1))
        if any(r[i, j] for r in reached_from):
            continue  # Same free region as an earlier start that reaches the goal.
        if not free[i, j]:
            # The nearest grid point is blocked: take a free one within two pitches.
            win = free[max(i - 2, 0) : i + 3, max(j - 2, 0) : j + 3]
            if not win.any():
                bad.append(k)
                if first_only:
                    return bad
                continue
            di, dj = np.argwhere(win)[0]
            i, j = max(i - 2, 0) + int(di), max(j - 2, 0) + int(dj)
        region = _flood(free, (i, j))
        if (region & goal).any():
            reached_from.append(region)
        else:
            bad.append(k)
            if first_only:
                return bad
    return bad
