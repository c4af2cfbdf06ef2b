"""The full arena loader: field checks (:mod:`cfql.sim.arena`), then the checks that need the
simulated world.

:func:`load_arena` is what every command and environment uses. Above the parser it checks that
the simulator's scene stays within :data:`SCENE_BUDGET` and that the reachability grid stays
within :data:`MAX_REACH_CELLS`, both before building anything, then that every start can reach
the goal (:mod:`cfql.sim.reach`). The parser knows nothing of the world, the world knows nothing
of loading, and this module sits above both.
"""

from __future__ import annotations

import math
import os

from cfql.errors import InputError
from cfql.sim.arena import Arena, Cylinder, read_arena
from cfql.sim.params import SimParams
from cfql.sim.reach import PITCH_M, unreachable_starts
from cfql.sim.scene import grid_shape

#: Most body-centre positions of the reachability grid (5 mm pitch): 4 M is a 10 m x 10 m arena.
MAX_REACH_CELLS = 4_000_000
#: Most (scene grid cell, obstacle edge) pairs the simulator's scene may hold. Building its
#: collision, ray and light-occlusion lists costs 3 to 5 us per pair (measured on 45 m x 1 m and
#: 1 m x 1 m arenas), so this bounds it to about 2 s; a 1 m arena may hold 250 edges, a 10 m one
#: (whose grid has the most cells, 65 536) 6.
SCENE_BUDGET = 400_000


def scene_pairs(arena: Arena) -> int:
    """(scene grid cells) x (obstacle edges, a cylinder counting 1) of ``arena``."""
    nx, ny, _ = grid_shape(arena)
    edges = sum(1 if isinstance(o, Cylinder) else len(o.vertices()) for o in arena.obstacles)
    return nx * ny * edges


def check_budget(arena: Arena, src: str) -> None:
    """Refuse an arena whose simulation or reachability check would need unbounded work."""
    radius = SimParams().robot_radius_m
    cells = (math.floor(max(0.0, arena.width_m - 2 * radius) / PITCH_M) + 1) * (
        math.floor(max(0.0, arena.height_m - 2 * radius) / PITCH_M) + 1)
    if cells > MAX_REACH_CELLS:
        raise InputError(
            f"{src}: arena: {arena.width_m:g} x {arena.height_m:g} m needs {cells} reachability "
            f"grid points at {PITCH_M} m, over the limit of {MAX_REACH_CELLS} (about 100 m^2)")
    pairs = scene_pairs(arena)
    if pairs > SCENE_BUDGET:
        raise InputError(
            f"{src}: obstacles: {pairs} (scene cell, edge) pairs, over the limit of "
            f"{SCENE_BUDGET}; use fewer or simpler obstacles, or a smaller arena")


def check_reachable(arena: Arena, src: str) -> None:
    """Every start must have a route for the default robot body to the goal circle."""
    radius = SimParams().robot_radius_m
    bad = unreachable_starts(arena, radius, first_only=True)
    if bad:
        raise InputError(
            f"{src}: goal: the goal circle (radius_m = {arena.goal_radius_m}) around the light is "
            f"not reachable from starts[{bad[0]}] by a robot body of radius {radius} m (routes "
            f"narrower than the body plus {PITCH_M} m count as closed)"
        )


def validate_arena(arena: Arena, src: str | None = None) -> Arena:
    """Run the world-level checks on a parsed (or built in code) arena; return it."""
    where = src if src is not None else str(arena.path or arena.name)
    check_budget(arena, where)
    check_reachable(arena, where)
    return arena


def load_arena(path: str | os.PathLike[str]) -> Arena:
    """Load and fully validate an arena TOML file (docs/formats.md).

    Args:
        path: The ``.toml`` file (a regular file of at most 1 MiB).

    Returns:
        The validated :class:`~cfql.sim.arena.Arena` (headings converted to radians).

    Raises:
        InputError: One line ``"FILE: field must ... (got ...)"`` for any problem, including a
            resource limit (docs/reliability.md) and an unreachable goal.
    """
    p = str(path)
    return validate_arena(read_arena(p), p)
