"""Lookup tables of every length read exactly as the plain-Python reference reads them.

The kernel looks tables up in bulk by three routes, chosen by the number of interior rows:
two rows (no search), up to 16 (compare-and-select over the rows, one loop for up to 9 and one
for up to 16), and longer tables (a search per input). Each route must give the reference's
readings bit for bit, noise on, including inputs exactly on a row and beyond both ends.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cfql.sim import SimParams, World

from .helpers import free_poses
from .reference import Reference


def _table(rng: np.random.Generator, rows: int, lo: float, hi: float) -> tuple:
    """A rising table of ``rows`` rows with inputs spread over [lo, hi] (log-spaced for the
    light, so the readings of an arena fall in many intervals), outputs in [0, 1023] and
    noise in [0, 0.05]."""
    if lo > 0:
        inputs = np.exp(np.sort(rng.uniform(np.log(lo), np.log(hi), size=rows)))
    else:
        inputs = np.sort(rng.uniform(lo, hi, size=rows))
    inputs = np.unique(inputs)
    while len(inputs) < rows:  # Equal draws are practically impossible; pad if they occur.
        inputs = np.append(inputs, inputs[-1] * 1.5)
    outputs = np.sort(rng.uniform(0.0, 1023.0, size=rows))
    noise = rng.uniform(0.0, 0.05, size=rows)
    return tuple((float(x), float(y), float(z)) for x, y, z in zip(inputs, outputs, noise,
                                                                   strict=True))


# Interior rows 0, 1, 5, 9 (the short loop's limit), 10, 16 (the long loop's limit), 17, 30.
@pytest.mark.parametrize("rows", [2, 3, 7, 11, 12, 18, 19, 32])
def test_light_tables_of_every_length_match_reference(reference_arena, rows: int) -> None:
    rng = np.random.default_rng(100 + rows)
    light = _table(rng, rows, 0.01, 300.0)
    params = replace(SimParams(), light_table=light)
    poses = free_poses(reference_arena, 600, rng, near=0.05)
    world = World(reference_arena, len(poses), params, rng=np.random.default_rng(rows))
    world.reset(poses)
    got = world.sense()
    words = world._noise.buf[world._noise.pos - 1]  # The words this call used.
    ref = Reference(reference_arena, params)
    want = np.array([ref.sense(tuple(p), tuple(int(w) for w in wd))
                     for p, wd in zip(world.poses, words, strict=True)])
    np.testing.assert_array_equal(got, want)
    # The poses reach many intervals of the table, not just one.
    assert len(np.unique(got[:, 2:])) > min(rows, 8)


@pytest.mark.parametrize("rows", [3, 12, 20])
def test_ir_tables_of_every_length_match_reference(cluttered_arena, rows: int) -> None:
    rng = np.random.default_rng(200 + rows)
    ir = _table(rng, rows, 0.0, 0.05)
    ir = ((0.0, ir[0][1], ir[0][2]),) + ir[1:] if ir[0][0] > 0.0 else ir
    params = replace(SimParams(), ir_table=ir)
    poses = free_poses(cluttered_arena, 600, rng, near=0.03)
    world = World(cluttered_arena, len(poses), params, rng=np.random.default_rng(rows))
    world.reset(poses)
    got = world.sense()
    words = world._noise.buf[world._noise.pos - 1]
    ref = Reference(cluttered_arena, params)
    want = np.array([ref.sense(tuple(p), tuple(int(w) for w in wd))
                     for p, wd in zip(world.poses, words, strict=True)])
    np.testing.assert_array_equal(got, want)
    assert (got[:, :2] > 0).sum() > 100  # Many IR hits, so the table is really read.


def _irradiances(ref: Reference, params: SimParams, pose: np.ndarray) -> list[float]:
    """The irradiances of both light sensors at pose, as the reference's sense() makes them."""
    x, y, th = (float(v) for v in pose)
    c, s, r = math.cos(th), math.sin(th), params.robot_radius_m
    out = []
    for ang in params.light_angles_deg:
        ca, sa = math.cos(math.radians(ang)), math.sin(math.radians(ang))
        nx, ny = c * ca - s * sa, s * ca + c * sa
        out.append(ref.irradiance(x + r * nx, y + r * ny, nx, ny))
    return out


@pytest.mark.parametrize("rows", [8, 14])
def test_inputs_on_rows_and_beyond_both_ends_match_reference(reference_arena, rows: int) -> None:
    """Irradiances exactly on a row's input and outside the table: the light table is made of
    the irradiances the poses give, so many fall exactly on a row, a quarter below the first
    row and a quarter above the last."""
    rng = np.random.default_rng(7)
    base = SimParams.noiseless()
    world = World(reference_arena, 200, base)
    world.reset(free_poses(reference_arena, 200, rng))
    poses = world.poses
    ref = Reference(reference_arena, base)
    irr = sorted({e for p in poses for e in _irradiances(ref, base, p)})
    q = len(irr) // 4
    picks = np.linspace(q, 3 * q, rows).astype(int)
    light = tuple((irr[k], 40.0 + 60.0 * n, 0.0) for n, k in enumerate(picks))
    params = replace(base, light_table=light)
    world = World(reference_arena, len(poses), params)
    world.reset(poses)
    ref = Reference(reference_arena, params)
    want = np.array([ref.sense(tuple(p)) for p in poses])
    got = world.sense()
    np.testing.assert_array_equal(got, want)
    on_row = {irr[k] for k in picks}
    assert sum(e in on_row for p in poses for e in _irradiances(ref, params, p)) >= rows
    assert (got[:, 2:] == 40).any() and (got[:, 2:] == 40 + 60 * (rows - 1)).any()
