"""Per-scene data for the compiled kernel: primitives, uniform grid, constants.

An arena's walls and obstacle edges become segments, its cylinders circles.
A uniform grid lists, for each cell, every primitive that could matter to a
robot whose centre is in the cell: anything within the body radius (for the
collision test) or the body radius plus the IR range (for the rays, which
start on the rim). One grid lookup per robot then replaces a scan of the
whole scene.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from cfql.sim.arena import Arena, Cylinder
from cfql.sim.params import SimParams

#: Grid cell edge in metres; about the IR range, so few primitives share a cell.
GRID_CELL_M = 0.05


@dataclass
class Primitives:
    """The scene as plain arrays (metres).

    Attributes:
        seg: (S, 5) rows (ax, ay, ex, ey, 1/|e|^2) for walls then obstacle edges.
        circ: (C, 3) rows (cx, cy, r) of cylinders.
        obs_bound: (O, 3) bounding circles of the obstacles (walls excluded).
        obs_prims: (O, 3) rows (kind 0 = segments / 1 = circle, first index, count).
    """

    seg: np.ndarray
    circ: np.ndarray
    obs_bound: np.ndarray
    obs_prims: np.ndarray


def _seg_row(a: tuple[float, float], b: tuple[float, float]) -> list[float]:
    ex, ey = b[0] - a[0], b[1] - a[1]
    return [a[0], a[1], ex, ey, 1.0 / (ex * ex + ey * ey)]


def primitives(arena: Arena) -> Primitives:
    """Break the arena into segments and circles (walls first, then obstacles in file order)."""
    w, h = arena.width_m, arena.height_m
    corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
    seg = [_seg_row(corners[i], corners[(i + 1) % 4]) for i in range(4)]
    circ: list[list[float]] = []
    bound, prims = [], []
    for obs in arena.obstacles:
        bound.append(list(obs.bounding_circle()))
        if isinstance(obs, Cylinder):
            prims.append([1, len(circ), 1])
            circ.append([obs.center_m[0], obs.center_m[1], obs.radius_m])
        else:
            edges = obs.edges()
            prims.append([0, len(seg), len(edges)])
            seg.extend(_seg_row(a, b) for a, b in edges)
    # A small margin on the bounding radius keeps the rejection test conservative.
    ob = np.array(bound, dtype=np.float64).reshape(-1, 3)
    ob[:, 2] *= 1.0 + 1e-9
    ob[:, 2] += 1e-12
    return Primitives(
        seg=np.ascontiguousarray(seg, dtype=np.float64).reshape(-1, 5),
        circ=np.ascontiguousarray(circ, dtype=np.float64).reshape(-1, 3),
        obs_bound=np.ascontiguousarray(ob),
        obs_prims=np.ascontiguousarray(prims, dtype=np.int32).reshape(-1, 3),
    )


def build_grid(arena: Arena, prim: Primitives, margin_m: float,
               cell_m: float = GRID_CELL_M) -> tuple[int, int, np.ndarray, np.ndarray]:
    """CSR lists of the primitives whose bounding box comes within ``margin_m`` of each cell.

    Returns:
        (nx, ny, cell_start (nx*ny+1,), cell_items): items >= 0 are segments, < 0 circles.
    """
    nx = max(1, math.ceil(arena.width_m / cell_m))
    ny = max(1, math.ceil(arena.height_m / cell_m))
    boxes = []  # (xmin, ymin, xmax, ymax, item)
    for i, (ax, ay, ex, ey, _) in enumerate(prim.seg):
        boxes.append((min(ax, ax + ex), min(ay, ay + ey), max(ax, ax + ex), max(ay, ay + ey), i))
    for j, (cx, cy, r) in enumerate(prim.circ):
        boxes.append((cx - r, cy - r, cx + r, cy + r, -1 - j))
    m = margin_m * (1 + 1e-6) + 1e-9
    lists: list[list[int]] = [[] for _ in range(nx * ny)]
    for x0, y0, x1, y1, item in boxes:
        # Robot centres are clamped into the grid, so border cells extend outwards.
        i0 = max(0, math.floor((x0 - m) / cell_m))
        i1 = min(nx - 1, math.floor((x1 + m) / cell_m))
        j0 = max(0, math.floor((y0 - m) / cell_m))
        j1 = min(ny - 1, math.floor((y1 + m) / cell_m))
        for jy in range(j0, j1 + 1):
            for ix in range(i0, i1 + 1):
                lists[jy * nx + ix].append(item)
    start = np.zeros(nx * ny + 1, dtype=np.int32)
    start[1:] = np.cumsum([len(c) for c in lists])
    items = np.array([it for c in lists for it in c], dtype=np.int32)
    return nx, ny, start, np.ascontiguousarray(items)


def _hull(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Convex hull, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return pts

    def cross(o: tuple, a: tuple, b: tuple) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _dist_to_convex(poly: list[tuple[float, float]], x: float, y: float) -> float:
    """Distance in metres from (x, y) to a counter-clockwise convex polygon (0 inside)."""
    n = len(poly)
    edges = [(poly[i], poly[(i + 1) % n]) for i in range(n)]
    if n >= 3 and all((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) >= 0
                      for a, b in edges):
        return 0.0
    best = math.inf
    for a, b in edges:
        ex, ey = b[0] - a[0], b[1] - a[1]
        len2 = ex * ex + ey * ey
        t = 0.0 if len2 == 0 else max(0.0, min(1.0, ((x - a[0]) * ex + (y - a[1]) * ey) / len2))
        best = min(best, math.hypot(a[0] + t * ex - x, a[1] + t * ey - y))
    return best


def build_shadow_map(arena: Arena, prim: Primitives, reach_m: float, nx: int, ny: int,
                     cell_m: float = GRID_CELL_M) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, the obstacles that can cut a line from the light to a point within
    ``reach_m`` of the cell (a light sensor on the rim of a robot centred in it).

    Such lines lie in the convex hull of the expanded cell and the light, so an
    obstacle whose bounding circle misses that hull can never occlude the light there.

    Returns:
        (occ_start (nx*ny+1,), occ_items) in CSR form.
    """
    m = reach_m * (1 + 1e-6) + 1e-9
    lx, ly = arena.light_position_m
    lists: list[list[int]] = []
    for jy in range(ny):
        for ix in range(nx):
            x0, y0 = ix * cell_m - m, jy * cell_m - m
            x1, y1 = (ix + 1) * cell_m + m, (jy + 1) * cell_m + m
            hull = _hull([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (lx, ly)])
            lists.append([o for o, (cx, cy, r) in enumerate(prim.obs_bound)
                          if _dist_to_convex(hull, cx, cy) <= r + 1e-9])
    start = np.zeros(nx * ny + 1, dtype=np.int32)
    start[1:] = np.cumsum([len(c) for c in lists])
    items = np.array([it for c in lists for it in c], dtype=np.int32)
    return start, np.ascontiguousarray(items)


def inverse_widths(table: np.ndarray) -> np.ndarray:
    """1 / (x[i+1] - x[i]) for each interval of a lookup table (the kernel multiplies)."""
    return np.ascontiguousarray(1.0 / np.diff(table[:, 0]))


class Scene:
    """The kernel's ``cfql_sim_scene_t`` for one arena and parameter set, with its arrays."""

    def __init__(self, arena: Arena, params: SimParams, threads: int = 1) -> None:
        from cfql.sim._kernel import ffi  # Compiled by `pip install`.

        self.arena, self.params = arena, params
        self.prim = primitives(arena)
        margin = params.robot_radius_m + params.ir_range_m
        nx, ny, start, items = build_grid(arena, self.prim, margin)
        self.ir_table = np.ascontiguousarray(params.ir_table, dtype=np.float64)
        self.light_table = np.ascontiguousarray(params.light_table, dtype=np.float64)
        occ_start, occ_items = build_shadow_map(arena, self.prim, params.robot_radius_m, nx, ny)
        self._keep: list[Any] = [start, items]
        s = ffi.new("cfql_sim_scene_t *")

        def ptr(ctype: str, arr: np.ndarray) -> Any:
            if arr.size == 0:
                arr = np.zeros(1, dtype=arr.dtype)  # A valid pointer that is never read.
            self._keep.append(arr)
            return ffi.cast(ctype, ffi.from_buffer(arr))

        s.n_seg, s.seg = len(self.prim.seg), ptr("double *", self.prim.seg)
        s.n_circ, s.circ = len(self.prim.circ), ptr("double *", self.prim.circ)
        s.grid_nx, s.grid_ny, s.grid_inv_cell = nx, ny, 1.0 / GRID_CELL_M
        s.cell_start, s.cell_items = ptr("int32_t *", start), ptr("int32_t *", items)
        s.n_obs = len(self.prim.obs_bound)
        s.obs_bound = ptr("double *", self.prim.obs_bound)
        s.obs_prims = ptr("int32_t *", self.prim.obs_prims)
        s.occ_start, s.occ_items = ptr("int32_t *", occ_start), ptr("int32_t *", occ_items)
        p = params
        s.radius, s.wheel_radius, s.axle = p.robot_radius_m, p.wheel_radius_m, p.axle_length_m
        s.dt, s.speed_unit, s.speed_limit = p.dt_s, p.speed_unit_rad_s, p.speed_limit
        s.slip_noise = p.slip_noise
        for i in range(2):
            s.ir_cos[i], s.ir_sin[i] = direction(p.ir_angles_deg[i])
            s.light_cos[i], s.light_sin[i] = direction(p.light_angles_deg[i])
        s.ir_rows, s.ir_table = len(self.ir_table), ptr("double *", self.ir_table)
        s.ir_inv_width = ptr("double *", inverse_widths(self.ir_table))
        s.light_rows, s.light_table = len(self.light_table), ptr("double *", self.light_table)
        s.light_inv_width = ptr("double *", inverse_widths(self.light_table))
        s.light_x, s.light_y = arena.light_position_m
        s.light_intensity, s.light_ambient = arena.light_intensity, arena.light_ambient
        for i in range(3):
            s.att[i] = arena.light_attenuation[i]
        s.adc_max = float(p.adc_max)
        s.threads = int(threads)
        self.occ_start = occ_start
        self.grid_shape = (nx, ny)
        self.cdata = s


def direction(angle_deg: float) -> tuple[float, float]:
    """(cos, sin) of a sensor direction given in degrees (the kernel's constants)."""
    a = math.radians(angle_deg)
    return math.cos(a), math.sin(a)
