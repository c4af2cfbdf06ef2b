"""Arena loading, validation and the shipped arenas' design promises."""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest

from cfql.errors import InputError
from cfql.sim import Box, Cylinder, Polygon, load_arena
from cfql.sim.arena import parse_arena

from .helpers import ARENAS

ROBOT_RADIUS = 0.0285


def test_reference_arena_contents(reference_arena) -> None:
    a = reference_arena
    assert (a.name, a.width_m, a.height_m) == ("reference", 1.0, 1.0)
    assert a.light_position_m == (0.85, 0.85) and a.goal_radius_m == 0.15
    assert len(a.starts) == 3 and len(a.obstacles) >= 4
    assert {o.shape for o in a.obstacles} == {"box", "cylinder", "polygon"}
    # Headings are converted from degrees to radians.
    assert a.starts[0] == pytest.approx((0.1, 0.1, math.radians(45)))
    assert a.path is not None and a.path.name == "reference.toml"


def test_reference_starts_do_not_see_the_light(reference_arena) -> None:
    a = reference_arena
    for x, y, _ in a.starts:
        assert not a.line_of_sight((x, y), a.light_position_m)
    # Line of sight does work: from next to the light it is clear.
    assert a.line_of_sight((0.75, 0.8), a.light_position_m)


def _reachable(arena, clearance: float, step: float = 0.01) -> list[bool]:
    """For each start: is there a grid path of centres with >= clearance to the goal circle?"""
    nx, ny = int(arena.width_m / step) + 1, int(arena.height_m / step) + 1
    free = np.zeros((nx, ny), dtype=bool)
    for i in range(nx):
        for j in range(ny):
            free[i, j] = arena.clearance(i * step, j * step) >= clearance
    lx, ly = arena.light_position_m
    out = []
    for sx, sy, _ in arena.starts:
        start = (round(sx / step), round(sy / step))
        seen, todo, ok = {start}, deque([start] if free[start] else []), False
        while todo:
            i, j = todo.popleft()
            if math.hypot(i * step - lx, j * step - ly) <= arena.goal_radius_m:
                ok = True
                break
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                n = (i + di, j + dj)
                if 0 <= n[0] < nx and 0 <= n[1] < ny and free[n] and n not in seen:
                    seen.add(n)
                    todo.append(n)
        out.append(ok)
    return out


@pytest.mark.parametrize("name", ["reference", "open", "cluttered"])
def test_every_start_has_a_wide_route_to_the_goal(name: str) -> None:
    # A centre 0.06 m from everything means every gap on the route is >= 0.12 m wide.
    arena = load_arena(ARENAS / f"{name}.toml")
    assert all(_reachable(arena, 0.06))


def test_route_check_can_fail(reference_arena) -> None:
    # The reference arena's narrowest gaps (cylinder to walls) are about 0.14 m: asking
    # for 0.15 m gaps blocks every route while the starts themselves stay free.
    a = reference_arena
    assert all(a.clearance(x, y) >= 0.075 for x, y, _ in a.starts)
    assert not any(_reachable(a, 0.075))


def test_shapes_geometry() -> None:
    box = Box((0.5, 0.5), (0.2, 0.1), 90.0)
    xs = sorted(round(v[0], 9) for v in box.vertices())
    assert xs == [0.45, 0.45, 0.55, 0.55]  # Rotated by 90 degrees: 0.1 wide in x.
    assert box.contains(0.5, 0.58) and not box.contains(0.58, 0.5)
    assert box.distance(0.7, 0.5) == pytest.approx(0.15)
    cyl = Cylinder((0.2, 0.2), 0.05)
    assert cyl.distance(0.3, 0.2) == pytest.approx(0.05) and cyl.contains(0.21, 0.2)
    tri = Polygon(((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)))
    assert tri.contains(0.2, 0.2) and not tri.contains(0.6, 0.6)
    assert tri.distance(0.5, 0.5) == 0.0 or tri.distance(0.6, 0.6) == pytest.approx(
        math.hypot(0.1, 0.1))


def _doc(**over):
    doc = {"arena": {"width_m": 1.0, "height_m": 1.0}, "light": {"position_m": [0.8, 0.8]},
           "starts": [{"position_m": [0.1, 0.1]}]}
    doc.update(over)
    return doc


@pytest.mark.parametrize("over, field", [
    ({"arena": {"width_m": 0, "height_m": 1.0}}, "arena.width_m must be > 0"),
    ({"arena": {"width_m": True, "height_m": 1.0}}, "arena.width_m must be a number"),
    ({"goal": {"radius_m": float("inf")}}, "goal.radius_m must be finite"),
    ({"obstacles": [{"shape": "cylinder", "center_m": [0.5, 0.5], "radius_m": 0.1},
                    {"shape": "cylinder", "center_m": [0.5, 0.5], "radius_m": -0.1}]},
     "obstacles[1].radius_m must be > 0 (got -0.1)"),
    ({"obstacles": [{"shape": "polygon",
                     "vertices_m": [[0.2, 0.2], [0.4, 0.4], [0.4, 0.2], [0.2, 0.4]]}]},
     "obstacles[0].vertices_m must be a simple polygon"),
    ({"starts": [{"position_m": [0.1, 0.1], "heading": 3}]}, "starts[0].heading is not a known"),
    ({"light": {"position_m": [0.8, 0.8], "attenuation": [0, 0, 1]}},
     "light.attenuation[0] must be > 0"),
])
def test_parse_errors_name_the_field(over, field) -> None:
    with pytest.raises(InputError) as exc:
        parse_arena(_doc(**over), "x.toml", "x")
    msg = str(exc.value)
    assert msg.startswith("x.toml: ") and field in msg and "\n" not in msg


def test_defaults_and_optional_keys() -> None:
    a = parse_arena(_doc(), "x.toml", "x")
    assert a.name == "x" and a.goal_radius_m == 0.15 and a.obstacles == []
    assert a.light_intensity == 1.0 and a.light_attenuation == (0.001, 0.0, 1.0)
    assert a.starts == [(0.1, 0.1, 0.0)]
