"""The Pillow raster pictures: geometry, behaviour colours, frames and bad input."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from cfql.errors import InputError
from cfql.sim.raster import BEHAVIOUR_COLOURS, ArenaRaster, raster_png, write_raster_png


def _rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)])


def _count(img: np.ndarray, hex_colour: str) -> int:
    return int((np.abs(img.astype(int) - _rgb(hex_colour)).sum(axis=2) < 30).sum())


def test_behaviour_segments_take_their_colours(reference_arena) -> None:
    t = np.linspace(0, 1, 120)
    traj = np.column_stack([0.1 + 0.6 * t, 0.1 + 0.2 * np.sin(3 * t)])
    names = ["wander"] * 40 + ["avoid"] * 30 + ["seek"] * 50
    img = np.asarray(Image.open(io.BytesIO(raster_png(reference_arena, [traj], [names], "x"))))
    for name in ("wander", "avoid", "seek"):
        assert _count(img, BEHAVIOUR_COLOURS[name]) > 50, name
    plain = np.asarray(Image.open(io.BytesIO(raster_png(reference_arena))).convert("RGB"))
    assert plain.shape == img.shape[:2] + (3,)
    assert _count(plain, BEHAVIOUR_COLOURS["avoid"]) < _count(img, BEHAVIOUR_COLOURS["avoid"])


def test_pixels_map_to_metres(reference_arena) -> None:
    r = ArenaRaster(reference_arena, px_per_m=400)
    (c0, r0), (c1, r1) = r.to_px([[0.0, 0.0], [1.0, 1.0]])
    assert c1 - c0 == pytest.approx(400) and r0 - r1 == pytest.approx(400)  # y points up.
    # A cylinder obstacle is grey at its centre.
    from cfql.sim.arena import Cylinder

    cyl = next(o for o in reference_arena.obstacles if isinstance(o, Cylinder))
    col, row = r.to_px(cyl.center_m).round().astype(int)
    assert tuple(np.asarray(r.background)[row, col]) == (158, 158, 158)


def test_frames_keep_their_shape_and_show_the_robot(cluttered_arena) -> None:
    r = ArenaRaster(cluttered_arena)
    assert r.width > r.height - 30  # The cluttered arena is wider than high, plus the legend.
    empty = r.frame()
    moved = r.frame(np.array([[0.2, 0.2], [0.3, 0.25]]), robot=(0.3, 0.25, 0.5))
    assert empty.shape == moved.shape and empty.dtype == np.uint8
    assert (moved != empty).any(axis=2).sum() > 100


def test_bad_input_is_one_clear_error(reference_arena, tmp_path: Path) -> None:
    traj = np.zeros((5, 2)) + 0.5
    with pytest.raises(InputError, match="unknown names"):
        raster_png(reference_arena, [traj], [["fly"] * 5])
    with pytest.raises(InputError, match="5 entries"):
        raster_png(reference_arena, [traj], [["seek"] * 4])
    with pytest.raises(InputError, match=r"\(T, 2\|3\)"):
        raster_png(reference_arena, [np.zeros((4, 5))])
    with pytest.raises(InputError, match="does not exist"):
        write_raster_png(reference_arena, tmp_path / "no" / "x.png")
    out = tmp_path / "ok.png"
    write_raster_png(reference_arena, out, [traj])
    assert Image.open(out).format == "PNG"
    assert not list(tmp_path.glob(".*"))  # No temporary file left behind.
