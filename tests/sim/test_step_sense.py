"""``World.step_sense`` equals ``step`` then ``sense``, draws included; pickling keeps it."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from cfql.sim import SimParams, World

from .helpers import free_poses


@pytest.mark.parametrize("noisy", [True, False])
@pytest.mark.parametrize("threads", [1, 2])
def test_step_sense_equals_step_then_sense(reference_arena, noisy: bool, threads: int) -> None:
    n = 300
    params = SimParams() if noisy else SimParams.noiseless()
    a = World(reference_arena, n, params, rng=np.random.default_rng(5))
    b = World(reference_arena, n, params, rng=np.random.default_rng(5), threads=threads)
    start = free_poses(reference_arena, n, np.random.default_rng(0), near=0.01)
    a.reset(start)
    b.reset(start)
    cmd_rng = np.random.default_rng(1)
    np.testing.assert_array_equal(a.sense(), b.sense())
    hits = 0
    for _ in range(150):
        wheels = (55 + cmd_rng.integers(-50, 51, size=(n, 2))).astype(np.int16)
        ca = a.step(wheels)
        sa = a.sense()
        cb, sb = b.step_sense(wheels)
        np.testing.assert_array_equal(ca, cb)
        np.testing.assert_array_equal(sa, sb)
        np.testing.assert_array_equal(a.poses, b.poses)
        hits += int(cb.sum())
    assert hits > 50 and (sb[:, :2] > 0).any()  # Robots did touch and see things.
    assert cb.dtype == np.bool_ and sb.dtype == np.uint16


def test_pickled_world_continues_with_step_sense(reference_arena) -> None:
    world = World(reference_arena, 64, SimParams(), rng=np.random.default_rng(2))
    wheels = np.full((64, 2), 60, np.int16)
    for _ in range(10):
        world.step_sense(wheels)
    copy = pickle.loads(pickle.dumps(world))
    for _ in range(80):  # Past the end of the buffered block of draws.
        c1, s1 = world.step_sense(wheels)
        c2, s2 = copy.step_sense(wheels)
        np.testing.assert_array_equal(s1, s2)
        np.testing.assert_array_equal(c1, c2)
    np.testing.assert_array_equal(world.poses, copy.poses)
