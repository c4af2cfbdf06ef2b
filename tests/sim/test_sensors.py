"""Sensor models against closed forms, symmetry and the light-table design promises."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cfql.sim import Arena, Box, Cylinder, Polygon, SimParams, World

from .helpers import free_poses

NOISELESS = SimParams.noiseless()


def _open(light=(0.8, 0.5), obstacles=(), w=1.0, h=1.0) -> Arena:
    return Arena("t", w, h, light, starts=[(0.1, 0.1, 0.0)], obstacles=list(obstacles))


def _interp(table, x: float) -> float:
    """Closed-form Webots lookup: piecewise-linear, clamped."""
    xs, ys = [r[0] for r in table], [r[1] for r in table]
    return float(np.interp(x, xs, ys))


@pytest.mark.parametrize("gap", [0.0, 0.004, 0.01, 0.02, 0.0451, 0.049, 0.06])
def test_ir_straight_at_a_wall_reads_the_table(gap: float) -> None:
    # Both IR sensors on the heading axis: the ray length is the rim-to-wall gap.
    p = replace(NOISELESS, ir_angles_deg=(0.0, 0.0))
    world = World(_open(), 1, p)
    r = p.robot_radius_m
    world.reset((r + gap, 0.5, math.pi))  # Facing the left wall x = 0.
    ir = world.sense()[0, :2]
    want = math.floor(1023.0 * max(0.0, 1 - gap / 0.05) + 0.5)
    assert ir.tolist() == [want, want]


def test_ir_threshold_100_is_about_4_5_cm() -> None:
    p = replace(NOISELESS, ir_angles_deg=(0.0, 0.0))
    world = World(_open(), 1, p)
    readings = {}
    for gap_mm in range(40, 50):
        world.reset((p.robot_radius_m + gap_mm / 1000, 0.5, math.pi))
        readings[gap_mm] = int(world.sense()[0, 0])
    assert readings[45] > 100 >= readings[46]


@pytest.mark.parametrize("x", [0.035, 0.05, 0.07, 0.2])
def test_ir_at_30_degrees_to_a_wall(x: float) -> None:
    # Sensors at +-30 degrees facing the wall: ray length (x - r cos30) / cos30.
    world = World(_open(), 1, NOISELESS)
    world.reset((x, 0.5, math.pi))
    r, c30 = NOISELESS.robot_radius_m, math.cos(math.radians(30))
    t = (x - r * c30) / c30
    want = math.floor(_interp(NOISELESS.ir_table, t) + 0.5)
    assert world.sense()[0, :2].tolist() == [want, want]


def test_ir_sees_cylinders_and_polygons() -> None:
    p = replace(NOISELESS, ir_angles_deg=(0.0, 0.0))
    cyl = _open(obstacles=[Cylinder((0.5, 0.5), 0.05)])
    world = World(cyl, 1, p)
    world.reset((0.5 - 0.05 - p.robot_radius_m - 0.02, 0.5, 0.0))
    assert world.sense()[0, 0] == math.floor(1023 * (1 - 0.02 / 0.05) + 0.5)
    tri = _open(obstacles=[Polygon(((0.5, 0.4), (0.6, 0.5), (0.5, 0.6)))])
    world = World(tri, 1, p)
    world.reset((0.5 - p.robot_radius_m - 0.01, 0.5, 0.0))
    assert world.sense()[0, 0] == math.floor(1023 * (1 - 0.01 / 0.05) + 0.5)


def test_occluded_light_reads_only_ambient() -> None:
    light = (0.85, 0.5)
    wall = Box((0.6, 0.5), (0.04, 0.4))
    blocked = World(_open(light, [wall]), 1, NOISELESS)
    free = World(_open(light), 1, NOISELESS)
    pose = (0.3, 0.5, 0.0)  # Facing the light, the wall in between.
    blocked.reset(pose)
    free.reset(pose)
    a = blocked.arena
    r = NOISELESS.robot_radius_m
    for i, ang in enumerate(NOISELESS.light_angles_deg):
        px, py = 0.3 + r * math.cos(math.radians(ang)), 0.5 + r * math.sin(math.radians(ang))
        d2 = (light[0] - px) ** 2 + (light[1] - py) ** 2
        e = a.light_ambient / (a.light_attenuation[0] + a.light_attenuation[2] * d2)
        want = math.floor(_interp(NOISELESS.light_table, e) + 0.5)
        assert blocked.sense()[0, 2 + i] == want
    assert (free.sense()[0, 2:] > blocked.sense()[0, 2:] + 50).all()


def test_light_behind_the_robot_reads_only_ambient() -> None:
    world = World(_open((0.8, 0.5)), 1, NOISELESS)
    world.reset((0.3, 0.5, math.pi))  # Both sensors face away: N.L < 0.
    s = world.sense()[0]
    assert s[2] == s[3] > 0


def _mirror(arena: Arena) -> Arena:
    w = arena.width_m
    obs = []
    for o in arena.obstacles:
        if isinstance(o, Cylinder):
            obs.append(Cylinder((w - o.center_m[0], o.center_m[1]), o.radius_m))
        else:
            obs.append(Polygon(tuple((w - x, y) for x, y in o.vertices())))
    return Arena("m", w, arena.height_m, (w - arena.light_position_m[0],
                                          arena.light_position_m[1]),
                 starts=[(w - x, y, math.pi - t) for x, y, t in arena.starts], obstacles=obs)


def test_mirror_image_swaps_left_and_right(reference_arena) -> None:
    rng = np.random.default_rng(4)
    poses = np.vstack([free_poses(reference_arena, 600, rng),
                       free_poses(reference_arena, 600, rng, near=0.04)])
    world = World(reference_arena, len(poses), NOISELESS)
    world.reset(poses)
    mirrored = poses.copy()
    mirrored[:, 0] = reference_arena.width_m - poses[:, 0]
    mirrored[:, 2] = math.pi - poses[:, 2]
    mworld = World(_mirror(reference_arena), len(poses), NOISELESS)
    mworld.reset(mirrored)
    a, b = world.sense().astype(int), mworld.sense().astype(int)[:, [1, 0, 3, 2]]
    # Mirroring rounds coordinates, so a reading may move by one ADC step at most.
    assert np.abs(a - b).max() <= 1
    assert (a == b).all(axis=1).mean() > 0.97
    assert (a[:, 0] != a[:, 1]).sum() > 100  # The sample is not trivially symmetric.


@pytest.mark.parametrize("light", [(0.5, 0.5), (0.85, 0.85), (0.2, 0.7)])
def test_both_light_above_300_only_within_the_goal_radius(light) -> None:
    arena = _open(light)
    rng = np.random.default_rng(9)
    n = 4000
    # Poses concentrated near the light, all headings.
    ang, dist = rng.uniform(0, 2 * np.pi, n), rng.uniform(0.03, 0.4, n)
    x, y = light[0] + dist * np.cos(ang), light[1] + dist * np.sin(ang)
    keep = (x > 0.03) & (x < 0.97) & (y > 0.03) & (y < 0.97)
    poses = np.column_stack([x, y, rng.uniform(-np.pi, np.pi, n)])[keep]
    world = World(arena, len(poses), NOISELESS)
    world.reset(poses)
    s = world.sense()
    at_target = (s[:, 2] > 300) & (s[:, 3] > 300)
    d = np.hypot(poses[:, 0] - light[0], poses[:, 1] - light[1])
    assert d[at_target].max() <= arena.goal_radius_m + 1e-3
    # And it does happen close in when facing the light.
    face = np.arctan2(light[1] - poses[:, 1], light[0] - poses[:, 0])
    close = (d > 0.06) & (d < 0.12) & (np.abs(np.angle(np.exp(1j * (poses[:, 2] - face)))) < 0.1)
    assert close.sum() > 10 and at_target[close].all()


def test_light_is_sensed_and_lateralised_over_the_arena(reference_arena) -> None:
    rng = np.random.default_rng(2)
    poses = free_poses(reference_arena, 3000, rng)
    world = World(reference_arena, len(poses), NOISELESS)
    world.reset(poses)
    s = world.sense().astype(int)
    assert (s[:, 2:] > 0).all()
    lx, ly = reference_arena.light_position_m
    bearing = np.arctan2(ly - poses[:, 1], lx - poses[:, 0]) - poses[:, 2]
    bearing = np.angle(np.exp(1j * bearing))
    visible = np.array([reference_arena.line_of_sight((x, y), (lx, ly)) for x, y, _ in poses])
    side = visible & (np.abs(bearing) > np.radians(20)) & (np.abs(bearing) < np.radians(120))
    # The sensor on the light's side reads more: left when the bearing is positive.
    diff = s[side, 2] - s[side, 3]
    assert side.sum() > 500
    assert (np.sign(diff) == np.sign(bearing[side])).mean() > 0.97


def test_noise_is_relative_and_seeded(reference_arena) -> None:
    pose = (0.5, 0.5 + 0.08 + 0.0285 + 0.02, -math.pi / 2)  # Facing the cylinder, 2 cm gap.
    a = World(reference_arena, 1, SimParams(), rng=np.random.default_rng(1))
    b = World(reference_arena, 1, SimParams(), rng=np.random.default_rng(1))
    a.reset(pose)
    b.reset(pose)
    ra = np.array([a.sense()[0] for _ in range(400)], dtype=float)
    rb = np.array([b.sense()[0] for _ in range(400)], dtype=float)
    np.testing.assert_array_equal(ra, rb)
    clean = World(reference_arena, 1, NOISELESS)
    clean.reset(pose)
    c = clean.sense()[0].astype(float)
    assert c[0] > 100
    # Relative Gaussian noise: mean near the clean value, spread near noise * value.
    assert abs(ra[:, 0].mean() - c[0]) < 3
    assert 0.3 < ra[:, 0].std() / (c[0] * 0.0048) < 2.0  # Interpolated noise ~0.0048 at 2.4 cm.
    assert ra[:, 2].std() > 0.5
