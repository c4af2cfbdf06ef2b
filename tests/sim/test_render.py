"""PNG rendering of arenas and behaviour-coloured trajectories."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cfql.errors import InputError
from cfql.sim import render_arena


def _pixels(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"))


def test_render_trajectory_by_behaviour(reference_arena, tmp_path: Path) -> None:
    t = np.linspace(0, 1, 120)
    traj = np.column_stack([0.1 + 0.6 * t, 0.1 + 0.2 * np.sin(3 * t), t])
    names = np.array(["wander"] * 40 + ["avoid"] * 30 + ["seek"] * 45 + ["stop"] * 5)
    out = tmp_path / "t.png"
    render_arena(reference_arena, out, trajectories=[traj], behaviours=[names], title="run")
    img = _pixels(out)
    assert img.shape[0] > 500 and img.shape[1] > 500
    # Each behaviour's colour appears on the canvas.
    for rgb in ((0xD6, 0x27, 0x28), (0xFF, 0x9F, 0x1C), (0x1F, 0x77, 0xB4)):
        assert (np.abs(img.astype(int) - rgb).sum(axis=2) < 30).sum() > 50
    plain = tmp_path / "plain.png"
    render_arena(reference_arena, plain)
    assert not np.array_equal(_pixels(plain), img)


def test_render_rejects_bad_input(reference_arena, tmp_path: Path) -> None:
    traj = np.zeros((5, 2)) + 0.5
    with pytest.raises(InputError, match="unknown names"):
        render_arena(reference_arena, tmp_path / "a.png", [traj], [["fly"] * 5])
    with pytest.raises(InputError, match="5 entries"):
        render_arena(reference_arena, tmp_path / "a.png", [traj], [["stop"] * 4])
    with pytest.raises(InputError, match="does not exist"):
        render_arena(reference_arena, tmp_path / "no" / "a.png")
    assert list(tmp_path.iterdir()) == []
