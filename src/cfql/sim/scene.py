"""Per-scene data for the compiled kernel: primitives, per-cell lists, constants.

An arena's walls and obstacle edges become segments, its cylinders circles.
A uniform grid of 2.5 cm cells carries three lists per cell, each a superset
(with a small safety margin) of the primitives the plain reference could
find for a robot centred in the cell, so the kernel tests fewer primitives
and gets the reference's answers:

* collision lists: the primitives within the body radius;
* ray lists, one per IR ray, cell and direction octant: the primitives the
  ray, pointing into that octant, can reach within the IR range;
* shadow lists: the obstacle primitives that can cut a line from a light
  sensor to the light (empty: the cell is always lit), usual occluders first.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from cfql.sim.arena import Arena, Cylinder
from cfql.sim.params import SimParams

#: Grid cell edge in metres: half the IR range, so most lists are short or empty.
GRID_CELL_M = 0.025
#: Largest number of grid cells (a larger arena gets larger cells).
MAX_CELLS = 1 << 16
#: The first segments are the four arena walls, which never occlude the light.
N_WALLS = 4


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


def grid_shape(arena: Arena, cell_m: float = GRID_CELL_M) -> tuple[int, int, float]:
    """(nx, ny, cell edge in m) of the arena's grid; the cell grows so that there are at most
    ``MAX_CELLS`` cells."""
    while True:
        nx = max(1, math.ceil(arena.width_m / cell_m))
        ny = max(1, math.ceil(arena.height_m / cell_m))
        if nx * ny <= MAX_CELLS:
            return nx, ny, cell_m
        cell_m *= 1.25


def _cell_boxes(nx: int, ny: int, cell_m: float, outward: float = 0.0) -> np.ndarray:
    """(nx*ny, 4) boxes (x0, y0, x1, y1) of the cells, cell k = iy * nx + ix; border cells
    reach ``outward`` metres beyond the grid (robot centres outside it use them)."""
    iy, ix = np.divmod(np.arange(nx * ny), nx)
    box = np.stack([ix * cell_m, iy * cell_m, (ix + 1) * cell_m, (iy + 1) * cell_m], axis=1)
    box = box.astype(np.float64)
    box[ix == 0, 0] -= outward
    box[iy == 0, 1] -= outward
    box[ix == nx - 1, 2] += outward
    box[iy == ny - 1, 3] += outward
    return box


def _seg_meets_boxes(ax: float, ay: float, ex: float, ey: float, box: np.ndarray,
                     grow: float) -> np.ndarray:
    """(K,) bool: does segment a -> a + e meet each box grown by ``grow`` (separating axes:
    x, y and the segment's normal, which decide exactly for a segment and a box)?"""
    bx, by = ax + ex, ay + ey
    x0, y0, x1, y1 = (box[:, i] for i in range(4))
    hit = ((min(ax, bx) <= x1 + grow) & (max(ax, bx) >= x0 - grow)
           & (min(ay, by) <= y1 + grow) & (max(ay, by) >= y0 - grow))
    nx_, ny_ = -ey, ex
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    hx, hy = 0.5 * (x1 - x0) + grow, 0.5 * (y1 - y0) + grow
    reach = hx * abs(nx_) + hy * abs(ny_)
    off = np.abs(nx_ * (ax - cx) + ny_ * (ay - cy))
    return hit & (off <= reach * (1 + 1e-9) + 1e-12)


def _circle_meets_boxes(cx: float, cy: float, r: float, box: np.ndarray,
                        grow: float) -> np.ndarray:
    """(K,) bool: does the disc come within ``grow`` of each box?"""
    dx = np.maximum(np.maximum(box[:, 0] - cx, cx - box[:, 2]), 0.0)
    dy = np.maximum(np.maximum(box[:, 1] - cy, cy - box[:, 3]), 0.0)
    return np.hypot(dx, dy) <= (r + grow) * (1 + 1e-9) + 1e-12


def _items(prim: Primitives, walls: bool = True) -> list[tuple[int, tuple]]:
    """(item, geometry) of every primitive: segments (item = index) then circles (-1 - j),
    the reference's order."""
    out: list[tuple[int, tuple]] = []
    for i, row in enumerate(prim.seg):
        if walls or i >= N_WALLS:
            out.append((i, ("seg", *row[:4])))
    for j, (cx, cy, r) in enumerate(prim.circ):
        out.append((-1 - j, ("circ", cx, cy, r)))
    return out


def _meets(geom: tuple, box: np.ndarray, grow: float) -> np.ndarray:
    if geom[0] == "seg":
        return _seg_meets_boxes(*geom[1:5], box, grow)
    return _circle_meets_boxes(*geom[1:4], box, grow)


def _csr(masks: list[tuple[int, np.ndarray]], n_lists: int,
         order: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """CSR lists from (item, (n_lists,) bool) pairs, items in the given order per list
    (``order``: (n_lists, n_items) sort keys, ascending; default: the pairs' order)."""
    if not masks:
        return np.zeros(n_lists + 1, dtype=np.int32), np.zeros(0, dtype=np.int32)
    member = np.stack([m for _, m in masks], axis=1)  # (n_lists, n_items)
    items = np.array([it for it, _ in masks], dtype=np.int32)
    keys = np.broadcast_to(np.arange(len(items)), member.shape) if order is None else order
    idx = np.argsort(np.where(member, keys, np.inf), axis=1, kind="stable")
    counts = member.sum(axis=1)
    start = np.zeros(n_lists + 1, dtype=np.int32)
    start[1:] = np.cumsum(counts)
    cols = np.arange(member.shape[1])
    flat = idx[cols[None, :] < counts[:, None]]
    return start, np.ascontiguousarray(items[flat], dtype=np.int32)


def build_collision_lists(prim: Primitives, radius_m: float, nx: int, ny: int,
                          cell_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, every primitive within ``radius_m`` of a centre in the cell (border cells
    reach 0.2 m outwards), segments by index then circles, as the reference tests them."""
    box = _cell_boxes(nx, ny, cell_m, outward=0.2)
    grow = radius_m * (1 + 1e-6) + 1e-9
    masks = [(it, _meets(g, box, grow)) for it, g in _items(prim)]
    return _csr(masks, nx * ny)


def _arc_box(a0: float, a1: float, s0: float, s1: float) -> tuple[float, float, float, float]:
    """Bounding box of the points s (cos a, sin a), a in [a0, a1] (rad), s in [s0, s1]."""
    angles = [a0, a1] + [k * math.pi / 2 for k in range(math.floor(a0 / (math.pi / 2)) - 1,
                                                         math.ceil(a1 / (math.pi / 2)) + 2)
                         if a0 <= k * math.pi / 2 <= a1]
    pts = [(rr * math.cos(a), rr * math.sin(a)) for rr in (s0, s1) for a in angles]
    return (min(x for x, _ in pts), min(y for _, y in pts),
            max(x for x, _ in pts), max(y for _, y in pts))


#: Angle range in rad of each direction octant (bit 2: ux < 0, bit 1: uy < 0,
#: bit 0: |ux| < |uy|, as the kernel's ``octant``).
OCTANT_RANGES = {
    0b000: (0.0, 0.25), 0b001: (0.25, 0.5), 0b101: (0.5, 0.75), 0b100: (0.75, 1.0),
    0b110: (1.0, 1.25), 0b111: (1.25, 1.5), 0b011: (1.5, 1.75), 0b010: (1.75, 2.0),
}


def _octant_box(o: int, radius_m: float, range_m: float,
                offset_rad: float) -> tuple[float, float, float, float]:
    """Bounding box, relative to the robot centre, of the points of a ray pointing into octant
    o: it starts on the rim on its sensor's axis, which lies ``offset_rad`` clockwise of the
    ray (the ray's angle from the axis), and runs ``range_m``. With no offset (the sensor's
    axis ray) the points form an annular sector."""
    a0, a1 = (f * math.pi for f in OCTANT_RANGES[o])
    if offset_rad == 0:
        return _arc_box(a0, a1, radius_m, radius_m + range_m)
    start = _arc_box(a0 - offset_rad, a1 - offset_rad, radius_m, radius_m)
    run = _arc_box(a0, a1, 0.0, range_m)
    return (start[0] + run[0], start[1] + run[1], start[2] + run[2], start[3] + run[3])


def build_ray_lists(prim: Primitives, radius_m: float, range_m: float, nx: int, ny: int,
                    cell_m: float, offsets_rad: tuple[float, ...] = (0.0,)
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Per ray r, cell k and octant o (list 8 (r nx ny + k) + o), every primitive that ray r of
    a sensor of a robot centred in the cell, pointing into the octant, can reach within
    ``range_m``. Rays start on the rim on their sensor's axis; ray r is ``offsets_rad[r]``
    from that axis."""
    cells = _cell_boxes(nx, ny, cell_m)
    box = np.empty((len(offsets_rad), nx * ny, 8, 4))
    for r, off in enumerate(offsets_rad):
        for o in range(8):
            box[r, :, o] = cells + np.array(_octant_box(o, radius_m, range_m, off))
    box = box.reshape(-1, 4)
    grow = (radius_m + range_m) * 1e-6 + 1e-9
    masks = [(it, _meets(g, box, grow)) for it, g in _items(prim)]
    return _csr(masks, len(box))


def _occluder_masks(prim: Primitives, light: tuple[float, float], cells: np.ndarray,
                    grow: float) -> list[tuple[int, np.ndarray]]:
    """(item, (K,) bool) for obstacle primitives that meet the convex hull of each grown cell
    and the light, by separating axes (the hull's edges lie along x, y or a line from the
    light to a cell corner; the primitive adds its own normal or, for a disc, the
    directions to the hull's points)."""
    lx, ly = light
    x0, y0 = cells[:, 0] - grow, cells[:, 1] - grow
    x1, y1 = cells[:, 2] + grow, cells[:, 3] + grow
    hull = np.stack([np.stack([x0, y0], 1), np.stack([x1, y0], 1), np.stack([x1, y1], 1),
                     np.stack([x0, y1], 1), np.broadcast_to([lx, ly], (len(cells), 2))], 1)
    axes = [np.broadcast_to([1.0, 0.0], (len(cells), 2)),
            np.broadcast_to([0.0, 1.0], (len(cells), 2))]
    for c in range(4):
        d = hull[:, c] - hull[:, 4]
        axes.append(np.stack([-d[:, 1], d[:, 0]], 1))
    tol = 1e-9

    def separated(axis: np.ndarray, pts: np.ndarray, radius: float) -> np.ndarray:
        # pts: (K, m, 2) points of the primitive (a segment's two ends, or a disc centre).
        norm = np.hypot(axis[:, 0], axis[:, 1])
        ok = norm > 0
        u = axis / np.where(ok, norm, 1.0)[:, None]
        ph = np.einsum("kmi,ki->km", hull, u)
        pp = np.einsum("kmi,ki->km", pts, u)
        gap = np.maximum(pp.min(1) - radius - ph.max(1), ph.min(1) - pp.max(1) - radius)
        return ok & (gap > tol)

    out = []
    for it, g in _items(prim, walls=False):
        if g[0] == "seg":
            ax_, ay_, ex, ey = g[1:5]
            pts = np.broadcast_to([[ax_, ay_], [ax_ + ex, ay_ + ey]], (len(cells), 2, 2))
            extra = [np.broadcast_to([-ey, ex], (len(cells), 2))]
            r = 0.0
        else:
            cx, cy, r = g[1:4]
            pts = np.broadcast_to([[cx, cy]], (len(cells), 1, 2))
            extra = [hull[:, m] - pts[:, 0] for m in range(5)]
        sep = np.zeros(len(cells), dtype=bool)
        for axis in axes + extra:
            sep |= separated(axis, pts, r)
        out.append((it, ~sep))
    return out


def _crosses_light(geom: tuple, light: tuple[float, float], px: np.ndarray,
                   py: np.ndarray) -> np.ndarray:
    """Does the primitive cut the segment from each point (px, py) to the light?"""
    lx, ly = light
    ex, ey = lx - px, ly - py
    if geom[0] == "circ":
        cx, cy, r = geom[1:4]
        t = np.clip(((cx - px) * ex + (cy - py) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
        return np.hypot(px + t * ex - cx, py + t * ey - cy) < r
    ax_, ay_, sx, sy = geom[1:5]
    denom = ex * sy - ey * sx
    wx, wy = ax_ - px, ay_ - py
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (wx * sy - wy * sx) / denom
        q = (wx * ey - wy * ex) / denom
    return (u >= 0) & (u <= 1) & (q >= 0) & (q <= 1)


def build_shadow_lists(arena: Arena | Any, prim: Primitives, reach_m: float, nx: int, ny: int,
                       cell_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, the obstacle primitives that can cut a line from the light to a point within
    ``reach_m`` of the cell (a light sensor on the rim of a robot centred in it).

    Such lines lie in the convex hull of the grown cell and the light, so a primitive that
    misses that hull can never occlude the light there; a cell with an empty list is always
    lit. Each list puts first the primitives that occlude the light from most of nine points
    of the cell, so in a shadowed cell the first test mostly decides.

    Returns:
        (occ_start (nx*ny+1,), occ_items) in CSR form.
    """
    cells = _cell_boxes(nx, ny, cell_m)
    light = arena.light_position_m
    masks = _occluder_masks(prim, light, cells, reach_m * (1 + 1e-6) + 1e-9)
    f = np.array([0.1, 0.5, 0.9])
    px = (cells[:, 0:1] + np.repeat(f, 3)[None, :] * cell_m)
    py = (cells[:, 1:2] + np.tile(f, 3)[None, :] * cell_m)
    geoms = dict(_items(prim, walls=False))
    order = np.stack([-_crosses_light(geoms[it], light, px, py).sum(1) for it, _ in masks], 1) \
        if masks else None
    return _csr(masks, nx * ny, order)


def exponent_bins(table: np.ndarray) -> np.ndarray:
    """(2048,) int16: per binary exponent field e of a positive double, the number of interior
    rows whose input is <= the smallest positive double with that exponent (where the
    kernel's interval search starts)."""
    interior = table[1:-1, 0]
    lowest = np.array([math.ldexp(1.0, -1074)] + [math.ldexp(1.0, e - 1023)
                                                   for e in range(1, 2047)] + [math.inf])
    return np.ascontiguousarray((interior[None, :] <= lowest[:, None]).sum(1), dtype=np.int16)


def inverse_widths(table: np.ndarray) -> np.ndarray:
    """1 / (x[i+1] - x[i]) for each interval of a lookup table (the kernel multiplies)."""
    return np.ascontiguousarray(1.0 / np.diff(table[:, 0]))


# 256: an experiment's worker meets the 24 test, 4 validation and several training arenas, in
# up to three geometries (robot radius, IR ray angles) of the robot variants; with fewer entries
# than that, an LRU cache fed in cycles misses every time. An entry is about 120 kB.
@functools.lru_cache(maxsize=256)
def _cell_lists(seg: bytes, circ: bytes, light: tuple[float, float], radius_m: float,
                range_m: float, offsets_rad: tuple[float, ...], nx: int, ny: int,
                cell_m: float) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """The collision, ray and shadow lists of a scene, memoised: building them takes tens of
    milliseconds, and experiments make many Worlds of the same arena. The arrays are
    read-only, since Worlds share them."""
    prim = Primitives(seg=np.frombuffer(seg).reshape(-1, 5),
                      circ=np.frombuffer(circ).reshape(-1, 3),
                      obs_bound=np.zeros((0, 3)), obs_prims=np.zeros((0, 3), dtype=np.int32))
    light_arena = _LightOnly(light)
    out = (build_collision_lists(prim, radius_m, nx, ny, cell_m),
           build_ray_lists(prim, radius_m, range_m, nx, ny, cell_m, offsets_rad),
           build_shadow_lists(light_arena, prim, radius_m, nx, ny, cell_m))
    for pair in out:
        for arr in pair:
            arr.setflags(write=False)
    return out


@dataclass(frozen=True)
class _LightOnly:
    """The one arena attribute the shadow lists need."""

    light_position_m: tuple[float, float]


class Scene:
    """The kernel's ``cfql_sim_scene_t`` for one arena and parameter set, with its arrays."""

    def __init__(self, arena: Arena, params: SimParams, threads: int = 1) -> None:
        from cfql.sim._kernel import ffi  # Compiled by `pip install`.

        self.arena, self.params = arena, params
        p = params
        self.prim = primitives(arena)
        nx, ny, cell = grid_shape(arena)
        lists = _cell_lists(self.prim.seg.tobytes(), self.prim.circ.tobytes(),
                            tuple(arena.light_position_m), p.robot_radius_m, p.ir_range_m,
                            tuple(p.ir_ray_angles_rad), nx, ny, cell)
        (col_start, col_items), (ray_start, ray_items), (occ_start, occ_items) = lists
        self.ir_table = np.ascontiguousarray(p.ir_table, dtype=np.float64)
        self.light_table = np.ascontiguousarray(p.light_table, dtype=np.float64)
        self._keep: list[Any] = []
        s = ffi.new("cfql_sim_scene_t *")

        def ptr(ctype: str, arr: np.ndarray) -> Any:
            if arr.size == 0:
                arr = np.zeros(1, dtype=arr.dtype)  # A valid pointer that is never read.
            arr = np.ascontiguousarray(arr)
            self._keep.append(arr)
            return ffi.cast(ctype, ffi.from_buffer(arr))

        s.n_seg, s.seg = len(self.prim.seg), ptr("double *", self.prim.seg)
        s.n_circ, s.circ = len(self.prim.circ), ptr("double *", self.prim.circ)
        s.grid_nx, s.grid_ny, s.grid_inv_cell = nx, ny, 1.0 / cell
        s.col_start, s.col_items = ptr("int32_t *", col_start), ptr("int32_t *", col_items)
        s.ray_start, s.ray_items = ptr("int32_t *", ray_start), ptr("int32_t *", ray_items)
        s.occ_start, s.occ_items = ptr("int32_t *", occ_start), ptr("int32_t *", occ_items)
        s.radius, s.wheel_radius, s.axle = p.robot_radius_m, p.wheel_radius_m, p.axle_length_m
        s.dt, s.speed_unit, s.speed_limit = p.dt_s, p.speed_unit_rad_s, p.speed_limit
        s.slip_noise = p.slip_noise
        s.ir_axis = ptr("double *", np.array([direction(a) for a in p.ir_angles_deg]))
        s.ir_rays, s.ir_dir = len(p.ir_ray_angles_rad), ptr("double *", ir_directions(p))
        s.ir_weight = ptr("double *", np.array(p.ir_ray_weights, dtype=np.float64))
        for i in range(2):
            s.light_cos[i], s.light_sin[i] = direction(p.light_angles_deg[i])
        s.ir_rows, s.ir_table = len(self.ir_table), ptr("double *", self.ir_table)
        s.ir_in = ptr("double *", self.ir_table[:, 0].copy())
        s.ir_inv_width = ptr("double *", inverse_widths(self.ir_table))
        s.ir_bin = ptr("int16_t *", exponent_bins(self.ir_table))
        s.light_rows, s.light_table = len(self.light_table), ptr("double *", self.light_table)
        s.light_in = ptr("double *", self.light_table[:, 0].copy())
        s.light_inv_width = ptr("double *", inverse_widths(self.light_table))
        s.light_bin = ptr("int16_t *", exponent_bins(self.light_table))
        s.light_x, s.light_y = arena.light_position_m
        s.light_intensity, s.light_ambient = arena.light_intensity, arena.light_ambient
        for i in range(3):
            s.att[i] = arena.light_attenuation[i]
        s.adc_max = float(p.adc_max)
        s.threads = int(threads)
        self.lists = {"col": (col_start, col_items), "ray": (ray_start, ray_items),
                      "occ": (occ_start, occ_items)}
        self.grid_shape, self.cell_m = (nx, ny), cell
        self.cdata = s


def ir_directions(params: SimParams) -> np.ndarray:
    """(2 * rays, 2) (cos, sin) of every IR ray's direction from the heading, left sensor's
    rays first. One ray: the sensor axis, ``direction(angle)``; several: axis + offset."""
    rows = []
    for ang in params.ir_angles_deg:
        if len(params.ir_ray_angles_rad) == 1:
            rows.append(direction(ang))
        else:
            for t in params.ir_ray_angles_rad:
                a = math.radians(ang) + t
                rows.append((math.cos(a), math.sin(a)))
    return np.array(rows, dtype=np.float64)


def direction(angle_deg: float) -> tuple[float, float]:
    """(cos, sin) of a sensor direction given in degrees (the kernel's constants)."""
    a = math.radians(angle_deg)
    return math.cos(a), math.sin(a)
