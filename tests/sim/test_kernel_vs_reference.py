"""The compiled kernel agrees exactly with the plain-Python reference."""

from __future__ import annotations

import numpy as np
import pytest
from cfql.sim._kernel import ffi, lib

from cfql.sim import SimParams, World, load_arena

from .helpers import ARENAS, free_poses
from .reference import Reference, normal


@pytest.mark.parametrize("name", ["reference", "cluttered", "open"])
def test_sense_matches_reference_noise_off(name: str) -> None:
    arena = load_arena(ARENAS / f"{name}.toml")
    rng = np.random.default_rng(11)
    poses = np.vstack([free_poses(arena, 1500, rng), free_poses(arena, 1500, rng, near=0.05)])
    params = SimParams.noiseless()
    world = World(arena, len(poses), params)
    world.reset(poses)
    got = world.sense()
    ref = Reference(arena, params)
    want = np.array([ref.sense(tuple(p)) for p in world.poses])
    assert got.dtype == np.uint16
    np.testing.assert_array_equal(got, want)
    # The sample really exercises the sensors: many IR hits and light readings.
    assert (got[:, :2] > 0).sum() > 600
    assert (got[:, 2:] > 0).all()


def test_sense_matches_reference_with_noise(reference_arena) -> None:
    rng = np.random.default_rng(5)
    poses = free_poses(reference_arena, 2000, rng, near=0.05)
    params = SimParams()
    world = World(reference_arena, len(poses), params, rng=np.random.default_rng(3))
    world.reset(poses)
    got = world.sense()
    words = world._noise.buf[world._noise.pos - 1]  # The words this call used.
    ref = Reference(reference_arena, params)
    want = np.array([ref.sense(tuple(p), tuple(int(w) for w in wd))
                     for p, wd in zip(world.poses, words, strict=True)])
    np.testing.assert_array_equal(got, want)
    clean = World(reference_arena, len(poses), params.without_noise())
    clean.reset(poses)
    assert (clean.sense() != got).any()  # Noise did change some readings.


@pytest.mark.parametrize("noisy", [False, True])
def test_steps_match_reference(cluttered_arena, noisy: bool) -> None:
    arena = cluttered_arena
    rng = np.random.default_rng(21)
    n, steps = 1000, 25
    poses = np.vstack([free_poses(arena, n // 2, rng), free_poses(arena, n // 2, rng,
                                                                   near=0.01)])
    params = SimParams() if noisy else SimParams.noiseless()
    world = World(arena, n, params, rng=np.random.default_rng(8))
    world.reset(poses)
    ref = Reference(arena, params)
    ref_poses = [tuple(p) for p in world.poses]
    total = 0
    for _ in range(steps):
        wheels = rng.integers(-130, 131, size=(n, 2)).astype(np.int16)
        collided = world.step(wheels)
        words = world._slip.buf[world._slip.pos - 1] if noisy else [None] * n
        out = [ref.step(p, tuple(w), None if wd is None else tuple(int(x) for x in wd))
               for p, w, wd in zip(ref_poses, wheels, words, strict=True)]
        ref_poses = [o[0] for o in out]
        np.testing.assert_array_equal(collided, [o[1] for o in out])
        np.testing.assert_allclose(world.poses, np.array(ref_poses), rtol=0, atol=1e-12)
        total += int(collided.sum())
    assert total > 50  # Robots near obstacles did bump into them.
    assert world.collisions.sum() == total


def test_normals_are_standard_normal() -> None:
    from statistics import NormalDist

    rng = np.random.default_rng(0)
    words = rng.integers(0, 2**32, size=200_000, dtype=np.uint32)
    out = np.zeros(len(words))
    lib.cfql_sim_normals(len(words), ffi.cast("uint32_t *", ffi.from_buffer(words)),
                         ffi.cast("double *", ffi.from_buffer(out)))
    assert abs(out.mean()) < 0.01 and abs(out.std() - 1) < 0.01
    nd = NormalDist()
    for w, z in zip(words[:2000], out[:2000], strict=True):
        exact = nd.inv_cdf((float(w) + 0.5) / 2**32)
        assert abs(z - exact) <= 1.2e-9 * max(1.0, abs(exact))
        assert z == normal(int(w))


@pytest.mark.parametrize("noisy", [False, True])
def test_fast_turns_match_reference(reference_arena, noisy: bool) -> None:
    # A short axle makes half-turns of up to 0.26 rad per step, beyond the kernel's Taylor
    # series (|h| < 0.1), so its sin/cos path is checked too.
    from dataclasses import replace

    base = SimParams() if noisy else SimParams.noiseless()
    params = replace(base, axle_length_m=0.01)
    rng = np.random.default_rng(4)
    n = 400
    poses = free_poses(reference_arena, n, rng, near=0.02)
    world = World(reference_arena, n, params, rng=np.random.default_rng(6))
    world.reset(poses)
    ref = Reference(reference_arena, params)
    ref_poses = [tuple(p) for p in world.poses]
    big = 0
    for _ in range(15):
        wheels = rng.integers(-100, 101, size=(n, 2)).astype(np.int16)
        collided = world.step(wheels)
        words = world._slip.buf[world._slip.pos - 1] if noisy else [None] * n
        out = [ref.step(p, tuple(w), None if wd is None else tuple(int(x) for x in wd))
               for p, w, wd in zip(ref_poses, wheels, words, strict=True)]
        ref_poses = [o[0] for o in out]
        np.testing.assert_array_equal(collided, [o[1] for o in out])
        # Same operations in the same order: the poses are equal, not just close.
        np.testing.assert_array_equal(world.poses, np.array(ref_poses))
        omega = params.wheel_radius_m * (wheels[:, 1] - wheels[:, 0]) * params.speed_unit_rad_s
        big += int((np.abs(omega / params.axle_length_m * params.dt_s / 2) >= 0.1).sum())
    assert big > 100  # Many steps took the large-turn path.
