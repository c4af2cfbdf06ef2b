"""Several rays per IR sensor (Webots DistanceSensor numberOfRays / aperture / gaussianWidth)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cfql.sim import Arena, Cylinder, SimParams, World, load_arena

from .helpers import ARENAS, free_poses
from .reference import Reference, lookup

NOISELESS = SimParams.noiseless()


def _open(obstacles=(), w=1.0, h=1.0) -> Arena:
    return Arena("t", w, h, (0.8, 0.5), starts=[(0.1, 0.1, 0.0)], obstacles=list(obstacles))


def _reading(table, dist: float) -> int:
    v, _ = lookup(table, dist)
    return math.floor(v + 0.5)


def test_defaults_keep_one_ray_and_webots_fields() -> None:
    p = SimParams()
    assert p.ir_rays == 1 and p.ir_ray_angles_rad == (0.0,) and p.ir_ray_weights == (1.0,)
    # Webots' DistanceSensor field defaults: aperture 1.5708 rad, gaussianWidth 1.
    assert p.ir_aperture_rad == 1.5708 and p.ir_gaussian_width == 1.0


@pytest.mark.parametrize("rays", [2, 3, 5, 8])
def test_rays_spread_over_the_aperture_with_gaussian_weights(rays: int) -> None:
    p = replace(SimParams(), ir_rays=rays, ir_aperture_rad=0.6, ir_gaussian_width=0.5)
    t, w = np.array(p.ir_ray_angles_rad), np.array(p.ir_ray_weights)
    np.testing.assert_allclose(t, np.linspace(-0.3, 0.3, rays), atol=1e-15)
    raw = np.exp(-((np.abs(t) / (0.6 * 0.5)) ** 2))
    np.testing.assert_allclose(w, raw / raw.sum(), rtol=1e-15)
    assert abs(w.sum() - 1) < 1e-12
    np.testing.assert_allclose(w, w[::-1], rtol=1e-15)  # Left/right symmetric.
    assert w.argmax() in {(rays - 1) // 2, rays // 2}  # Heaviest on the axis.
    # A wide Gaussian makes the weights almost flat (Webots: "a sufficiently large number").
    flat = np.array(replace(p, ir_gaussian_width=1e6).ir_ray_weights)
    np.testing.assert_allclose(flat, 1 / rays, rtol=1e-9)


def test_zero_aperture_casts_one_ray() -> None:
    p = replace(NOISELESS, ir_rays=5, ir_aperture_rad=0.0)
    assert p.ir_ray_angles_rad == (0.0,)
    world = World(_open(), 1, p)
    world.reset((0.05, 0.5, math.pi))
    single = World(_open(), 1, NOISELESS)
    single.reset((0.05, 0.5, math.pi))
    np.testing.assert_array_equal(world.sense(), single.sense())


@pytest.mark.parametrize("gap", [0.0, 0.005, 0.02, 0.04])
def test_facing_a_wall_reads_the_weighted_mean_of_the_ray_lengths(gap: float) -> None:
    # Sensors on the heading axis, robot facing the wall x = 0 head on: a ray at angle t
    # from the axis runs gap / cos(t) to the wall (while that is within the range).
    aperture, rays = 0.8, 3
    p = replace(NOISELESS, ir_angles_deg=(0.0, 0.0), ir_rays=rays, ir_aperture_rad=aperture)
    world = World(_open(), 1, p)
    world.reset((p.robot_radius_m + gap, 0.5, math.pi))
    rng = p.ir_range_m
    dist = sum(w * min(gap / math.cos(t), rng)
               for t, w in zip(p.ir_ray_angles_rad, p.ir_ray_weights, strict=True))
    want = _reading(p.ir_table, dist)
    got = world.sense()[0, :2].tolist()
    assert abs(got[0] - want) <= 1 and got[0] == got[1]
    # More rays, more of them slanted: never a larger reading than the single axis ray.
    one = World(_open(), 1, replace(p, ir_rays=1))
    one.reset((p.robot_radius_m + gap, 0.5, math.pi))
    assert got[0] <= one.sense()[0, 0]


def test_rays_that_miss_count_as_the_range() -> None:
    # Only the left outer ray reaches the wall: dist = w_hit * d + (1 - w_hit) * range.
    p = replace(NOISELESS, ir_angles_deg=(0.0, 0.0), ir_rays=3, ir_aperture_rad=2.4)
    rng = p.ir_range_m
    y = 1.0 - 0.03  # The top wall y = 1 is 3 cm above the centre (and the sensor).
    world = World(_open(), 1, p)
    world.reset((0.5, y, 0.0))  # Heading +x, along the wall.
    t_left, w_left = p.ir_ray_angles_rad[-1], p.ir_ray_weights[-1]
    # All rays start at the sensor (0.5 + r, y); the left one climbs at t_left to y = 1.
    d_left = (1.0 - y) / math.sin(t_left)
    assert d_left < rng  # It hits; the axis and right rays see nothing within range.
    want = _reading(p.ir_table, w_left * d_left + (1 - w_left) * rng)
    assert abs(int(world.sense()[0, 0]) - want) <= 1 and want > 0
    assert world.sense()[0, 1] == world.sense()[0, 0]  # Both sensors sit on the axis.
    single = World(_open(), 1, replace(p, ir_rays=1))
    single.reset((0.5, y, 0.0))
    assert single.sense()[0, 0] == 0  # A single ray along the wall sees nothing.


def test_a_small_post_off_the_axis_is_seen_only_with_several_rays() -> None:
    post = Cylinder((0.5 + 0.0285 + 0.02, 0.5 + 0.012), 0.004)
    arena = _open([post])
    p1 = replace(NOISELESS, ir_angles_deg=(0.0, 0.0))
    p3 = replace(p1, ir_rays=3, ir_aperture_rad=1.0)
    one, three = World(arena, 1, p1), World(arena, 1, p3)
    for w in (one, three):
        w.reset((0.5, 0.5, 0.0))
    assert one.sense()[0, 0] == 0
    assert three.sense()[0, 0] > 0


@pytest.mark.parametrize("rays", [3, 5])
@pytest.mark.parametrize("name", ["reference", "cluttered"])
def test_kernel_matches_reference_with_several_rays(name: str, rays: int) -> None:
    arena = load_arena(ARENAS / f"{name}.toml")
    rng = np.random.default_rng(rays)
    poses = np.vstack([free_poses(arena, 300, rng), free_poses(arena, 900, rng, near=0.05)])
    params = replace(NOISELESS, ir_rays=rays, ir_aperture_rad=0.9, ir_gaussian_width=0.7)
    world = World(arena, len(poses), params)
    world.reset(poses)
    got = world.sense()
    ref = Reference(arena, params)
    want = np.array([ref.sense(tuple(q)) for q in world.poses])
    np.testing.assert_array_equal(got, want)
    assert (got[:, :2] > 0).sum() > 400


def test_kernel_matches_reference_with_several_rays_and_noise(reference_arena) -> None:
    rng = np.random.default_rng(9)
    poses = free_poses(reference_arena, 800, rng, near=0.05)
    params = replace(SimParams(), ir_rays=3)
    world = World(reference_arena, len(poses), params, rng=np.random.default_rng(4))
    world.reset(poses)
    got = world.sense()
    words = world._noise.buf[world._noise.pos - 1]
    ref = Reference(reference_arena, params)
    want = np.array([ref.sense(tuple(q), tuple(int(x) for x in wd))
                     for q, wd in zip(world.poses, words, strict=True)])
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("field,value", [
    ("ir_rays", 0), ("ir_rays", 65), ("ir_rays", True), ("ir_rays", 2.0),
    ("ir_aperture_rad", -0.1), ("ir_aperture_rad", 7.0), ("ir_aperture_rad", math.nan),
    ("ir_gaussian_width", 0.0), ("ir_gaussian_width", math.inf),
])
def test_bad_ray_parameters_are_refused(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=f"SimParams.{field}"):
        replace(SimParams(), **{field: value})
