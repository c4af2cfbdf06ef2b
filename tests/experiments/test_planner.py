"""The shortest-path planner against closed-form cases."""

from __future__ import annotations

import math

import pytest

from cfql.experiments.planner import Circle, Polygon, Scene, scene_from_arena, shortest_path

R = 0.0285  # SimParams' default body radius (m).


def test_open_arena_is_straight_line_minus_goal_radius() -> None:
    scene = Scene(1.0, 1.0, (), (0.85, 0.85), 0.15)
    plan = shortest_path(scene, (0.1, 0.1), R)
    assert plan is not None
    assert plan.length_m == pytest.approx(math.dist((0.1, 0.1), (0.85, 0.85)) - 0.15, abs=1e-12)
    assert len(plan.waypoints) == 2


def test_start_inside_goal_is_zero() -> None:
    scene = Scene(1.0, 1.0, (), (0.5, 0.5), 0.15)
    plan = shortest_path(scene, (0.55, 0.5), R)
    assert plan is not None and plan.length_m == 0.0


def test_cylinder_in_the_way_matches_tangent_arc_tangent() -> None:
    # Start and goal on a line through the centre of a cylinder: the optimum is a tangent, an
    # arc of the grown circle (radius rho = r + R) and a tangent, then the goal radius off.
    a, g, c, r, rg = (0.1, 0.5), (0.9, 0.5), (0.5, 0.5), 0.1, 0.02
    rho = r + R
    d = math.dist(a, c)
    exact_to_centre = 2 * math.sqrt(d * d - rho * rho) + rho * (math.pi - 2 * math.acos(rho / d))
    scene = Scene(1.0, 1.0, (Circle(*c, r),), g, rg)
    plan = shortest_path(scene, a, R, arc_points=256)
    assert plan is not None
    # Circumscribed sampling only lengthens arcs, by at most 1/cos(pi/n).
    assert exact_to_centre - rg - 1e-9 <= plan.length_m
    assert plan.length_m <= exact_to_centre - rg + rho * math.pi * (1 / math.cos(math.pi / 256) - 1)
    assert plan.length_m > math.dist(a, g) - rg + 0.01  # A real detour.


def test_wall_in_the_way_forces_a_detour_over_its_end() -> None:
    # A wall from the floor up to y = 0.7 between start and goal: every path must pass above
    # the wall's top corners; polylines through the bare corners (lower bound) and through
    # corners offset by the robot's radius (feasible, upper bound) bracket the optimum.
    wall = Polygon(((0.45, 0.0), (0.55, 0.0), (0.55, 0.7), (0.45, 0.7)))
    start, goal, rg = (0.15, 0.15), (0.85, 0.15), 0.05
    scene = Scene(1.0, 1.0, (wall,), goal, rg)
    plan = shortest_path(scene, start, R)
    assert plan is not None
    lower = math.dist(start, (0.45, 0.7)) + 0.1 + math.dist((0.55, 0.7), goal) - rg
    c1, c2 = (0.45 - R, 0.7 + R), (0.55 + R, 0.7 + R)
    upper = math.dist(start, c1) + math.dist(c1, c2) + math.dist(c2, goal) - rg
    assert lower < plan.length_m < upper
    assert max(y for _, y in plan.waypoints) >= 0.7 + R - 1e-9
    assert plan.length_m > math.dist(start, goal) - rg + 0.6  # Far longer than straight.


def test_gap_narrower_than_robot_is_closed() -> None:
    # Two walls leave a 0.05 m gap (< 2 R = 0.057 m): the robot must go around them.
    w1 = Polygon(((0.45, 0.0), (0.55, 0.0), (0.55, 0.45), (0.45, 0.45)))
    w2 = Polygon(((0.45, 0.5), (0.55, 0.5), (0.55, 1.0), (0.45, 1.0)))
    scene = Scene(1.0, 1.0, (w1, w2), (0.85, 0.475), 0.05)
    assert shortest_path(scene, (0.15, 0.475), R) is None
    wide = Polygon(((0.45, 0.55), (0.55, 0.55), (0.55, 1.0), (0.45, 1.0)))
    plan = shortest_path(Scene(1.0, 1.0, (w1, wide), (0.85, 0.475), 0.05), (0.15, 0.475), R)
    assert plan is not None


def test_start_in_collision_has_no_plan() -> None:
    scene = Scene(1.0, 1.0, (Circle(0.5, 0.5, 0.1),), (0.9, 0.9), 0.05)
    assert shortest_path(scene, (0.5, 0.62), R) is None
    assert shortest_path(scene, (0.01, 0.5), R) is None  # Body through the wall.


def test_reference_arena_paths_are_detours() -> None:
    from cfql.sim import load_arena

    arena = load_arena("arenas/reference.toml")
    scene = scene_from_arena(arena)
    for x, y, _ in arena.starts:
        plan = shortest_path(scene, (x, y), R)
        assert plan is not None
        straight = math.dist((x, y), scene.goal_m) - scene.goal_radius_m
        assert plan.length_m > straight + 1e-3  # Each start's straight line is blocked.
        assert plan.length_m < 3 * straight
