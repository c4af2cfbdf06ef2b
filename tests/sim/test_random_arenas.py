"""The kernel's per-cell lists are safe in arenas it was not tuned on: random scenes of boxes
at any angle, cylinders and star-shaped (often non-convex) polygons, a light anywhere, the
kernel agreeing exactly with the plain reference."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cfql.sim import Arena, Box, Cylinder, Polygon, SimParams, World

from .helpers import free_poses
from .reference import Reference


def _random_arena(rng: np.random.Generator) -> Arena:
    w, h = rng.uniform(0.5, 1.3), rng.uniform(0.5, 1.3)
    obstacles: list = []
    for _ in range(int(rng.integers(3, 8))):
        cx, cy = rng.uniform(0.12, w - 0.12), rng.uniform(0.12, h - 0.12)
        kind = rng.integers(3)
        if kind == 0:
            obstacles.append(Box((cx, cy), (rng.uniform(0.01, 0.2), rng.uniform(0.01, 0.2)),
                                 float(rng.uniform(-180, 180))))
        elif kind == 1:
            obstacles.append(Cylinder((cx, cy), float(rng.uniform(0.004, 0.08))))
        else:
            k = int(rng.integers(3, 8))
            angles = np.sort(rng.uniform(0, 2 * math.pi, k))
            radii = rng.uniform(0.02, 0.09, k)
            obstacles.append(Polygon(tuple((cx + r * math.cos(a), cy + r * math.sin(a))
                                           for a, r in zip(angles, radii, strict=True))))
    while True:
        light = (float(rng.uniform(0.02, w - 0.02)), float(rng.uniform(0.02, h - 0.02)))
        if not any(o.contains(*light) for o in obstacles):
            break
    return Arena("random", w, h, light, starts=[], obstacles=obstacles)


@pytest.mark.parametrize("seed", range(10))
def test_kernel_matches_reference_in_random_arenas(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    arena = _random_arena(rng)
    params = SimParams.noiseless()
    if seed % 3 == 2:
        params = replace(params, ir_rays=3, ir_aperture_rad=float(rng.uniform(0.2, 3.0)))
    poses = np.vstack([free_poses(arena, 100, rng), free_poses(arena, 250, rng, near=0.05)])
    world = World(arena, len(poses), params)
    world.reset(poses)
    ref = Reference(arena, params)
    got = world.sense()
    want = np.array([ref.sense(tuple(q)) for q in world.poses])
    np.testing.assert_array_equal(got, want)
    ref_poses = [tuple(q) for q in world.poses]
    hits = 0
    for _ in range(8):
        wheels = rng.integers(-100, 101, size=(len(poses), 2)).astype(np.int16)
        collided = world.step(wheels)
        out = [ref.step(q, tuple(wh)) for q, wh in zip(ref_poses, wheels, strict=True)]
        ref_poses = [o[0] for o in out]
        np.testing.assert_array_equal(collided, [o[1] for o in out])
        np.testing.assert_allclose(world.poses, np.array(ref_poses), rtol=0, atol=1e-12)
        hits += int(collided.sum())
    got = world.sense()
    want = np.array([ref.sense(tuple(q)) for q in world.poses])
    np.testing.assert_array_equal(got, want)
    assert hits > 0 and (got[:, :2] > 0).sum() > 50
    # Light readings are not all equal, so occluded and lit sensors both occur.
    assert len(np.unique(got[:, 2:])) > 20
