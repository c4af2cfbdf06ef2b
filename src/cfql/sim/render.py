"""Headless PNG rendering of an arena and of trajectories coloured by behaviour."""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from cfql.errors import InputError
from cfql.fileio import atomic_write_bytes
from cfql.sim.arena import Arena, Cylinder

# The raster renderer's colours and trajectory check, so both draw and refuse alike.
from cfql.sim.raster import _PLAIN, BEHAVIOUR_COLOURS, trajectory_xy


def render_arena(arena: Arena, out_png: str | os.PathLike[str],
                 trajectories: Sequence[Any] | None = None,
                 behaviours: Sequence[Any] | None = None,
                 title: str | None = None, robot_radius_m: float = 0.0285) -> None:
    """Draw the arena (walls, obstacles, light, goal circle, starts) and trajectories to a PNG.

    Args:
        arena: The arena to draw.
        out_png: Output file; written atomically (never half-written).
        trajectories, behaviours, title, robot_radius_m: As in :func:`render_png`.

    Raises:
        InputError: Inconsistent trajectories/behaviours or an unwritable output folder.
    """
    out = os.fspath(out_png)
    parent = os.path.dirname(out) or "."
    if not os.path.isdir(parent):
        raise InputError(f"{out}: output folder {parent} does not exist")
    atomic_write_bytes(out, render_png(arena, trajectories, behaviours, title, robot_radius_m))


def render_png(arena: Arena, trajectories: Sequence[Any] | None = None,
               behaviours: Sequence[Any] | None = None,
               title: str | None = None, robot_radius_m: float = 0.0285) -> bytes:
    """The picture of :func:`render_arena` as PNG bytes.

    Args:
        arena: The arena to draw.
        trajectories: Optional list of (T, 2) or (T, 3) arrays of [x_m, y_m(, heading_rad)].
        behaviours: Optional list (one per trajectory) of (T,) arrays of behaviour names in
            ``{"avoid", "stop", "seek", "wander"}``; segment t..t+1 takes the colour of t.
        title: Figure title (default: the arena name).
        robot_radius_m: Radius in metres of the start-pose markers.

    Raises:
        InputError: Inconsistent trajectories/behaviours.
    """
    from cfql._optional import require

    require("matplotlib", "arena and trajectory pictures").use("Agg")
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Rectangle
    from matplotlib.patches import Polygon as MplPolygon

    trajectories = list(trajectories or [])
    if behaviours is not None and len(behaviours) != len(trajectories):
        raise InputError(f"render: {len(behaviours)} behaviour lists for "
                         f"{len(trajectories)} trajectories")

    w, h = arena.width_m, arena.height_m
    size = 6.0
    fig = Figure(figsize=(size * min(1.6, max(0.6, w / h)) + 1.5, size), dpi=110)
    ax = fig.add_subplot(1, 1, 1)
    ax.add_patch(Rectangle((0, 0), w, h, fill=False, lw=3, ec="#444444"))
    for obs in arena.obstacles:
        if isinstance(obs, Cylinder):
            patch: Any = Circle(obs.center_m, obs.radius_m)
        else:
            patch = MplPolygon(obs.vertices(), closed=True)
        patch.set(fc="#9e9e9e", ec="#333333", lw=1.2, zorder=2)
        ax.add_patch(patch)
    lx, ly = arena.light_position_m
    ax.add_patch(Circle((lx, ly), arena.goal_radius_m, fill=False, ls="--", ec="#e6a100",
                        lw=1.5, zorder=3))
    ax.plot([lx], [ly], marker="*", ms=18, color="#ffcc00", mec="#996600", zorder=6)
    for i, (sx, sy, th) in enumerate(arena.starts):
        ax.add_patch(Circle((sx, sy), robot_radius_m, fc="white", ec="#2b5797", lw=1.5,
                            zorder=5))
        ax.plot([sx, sx + 2 * robot_radius_m * math.cos(th)],
                [sy, sy + 2 * robot_radius_m * math.sin(th)], color="#2b5797", lw=2, zorder=5)
        ax.annotate(f"S{i}", (sx, sy), xytext=(-10, -20), textcoords="offset points",
                    fontsize=10, color="#2b5797", weight="bold", zorder=7)

    used: set[str] = set()
    for k, tr in enumerate(trajectories):
        xy = trajectory_xy(tr, k)
        segs = np.stack([xy[:-1], xy[1:]], axis=1)
        if behaviours is not None:
            names = np.asarray(behaviours[k]).astype(str)
            if names.shape != (len(xy),):
                raise InputError(f"render: behaviours[{k}] must have {len(xy)} entries "
                                 f"(got {names.shape})")
            unknown = set(names.tolist()) - set(BEHAVIOUR_COLOURS)
            if unknown:
                raise InputError(f"render: behaviours[{k}] has unknown names "
                                 f"{sorted(unknown)} (known: {sorted(BEHAVIOUR_COLOURS)})")
            colours = [BEHAVIOUR_COLOURS[b] for b in names[:-1]]
            used.update(names.tolist())
        else:
            colours = [_PLAIN] * len(segs)
        if len(segs):
            ax.add_collection(LineCollection(segs, colors=colours, lw=2.0, zorder=4))
        ax.plot([xy[-1, 0]], [xy[-1, 1]], "o", ms=5, color="black", zorder=6)

    handles = [Line2D([], [], marker="*", ls="", ms=12, color="#ffcc00", mec="#996600",
                      label="light"),
               Line2D([], [], ls="--", color="#e6a100", label="goal radius"),
               Line2D([], [], marker="o", ls="", mfc="white", mec="#2b5797", label="start")]
    for name in ("avoid", "stop", "seek", "wander"):
        if name in used:
            handles.append(Line2D([], [], color=BEHAVIOUR_COLOURS[name], lw=3, label=name))
    if trajectories and behaviours is None:
        handles.append(Line2D([], [], color=_PLAIN, lw=3, label="trajectory"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
              frameon=False)
    ax.set_xlim(-0.02 * w, 1.02 * w)
    ax.set_ylim(-0.02 * h, 1.02 * h)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title if title is not None else arena.name)
    ax.grid(True, alpha=0.25)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
