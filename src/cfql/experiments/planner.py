"""Shortest collision-free path for a disc robot: a visibility graph over inflated obstacles.

Every path length a learner drives is also reported as a ratio to the optimum, the length of
the shortest path along which a robot of radius ``R`` (SimParams' body radius, 0.0285 m) can
travel from a start to the goal circle without touching an obstacle or a wall.

Method. The free space of the robot's centre is the arena shrunk by ``R`` minus every obstacle
grown by ``R`` (the Minkowski sum with a disc). A shortest path in that space is a polyline
whose inner vertices lie on the rounded corners of grown obstacles. We sample each rounded
corner (a circle of radius ``R`` around each obstacle vertex, and the circle of radius
``r + R`` around each cylinder) by the vertices of a *circumscribed* regular polygon with
``arc_points`` sides, so every edge between neighbouring samples still keeps at least ``R``
from the obstacle. Nodes are the start, those samples that are in free space, and sample
points on the goal circle; an edge joins two nodes when the straight segment between them keeps
a clearance of at least ``R`` from every obstacle edge and cylinder and stays inside the shrunk
arena. Dijkstra's algorithm gives the shortest path. The sampled corners make the answer an
upper bound of the true optimum, too long by at most a factor ``1 / cos(pi / arc_points)`` on
the arcs only (0.5 % for 32 samples); straight legs are exact.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Numerical slack on clearances, in metres: a segment that keeps ``R - EPS`` is accepted.
EPS = 1e-9


@dataclass(frozen=True)
class Circle:
    """A cylinder obstacle seen from above: centre (m) and radius (m)."""

    x_m: float
    y_m: float
    radius_m: float


@dataclass(frozen=True)
class Polygon:
    """A polygon obstacle (boxes included): vertices in metres, in order."""

    vertices_m: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class Scene:
    """Everything the planner needs: arena size (m), obstacles, goal centre and radius (m)."""

    width_m: float
    height_m: float
    obstacles: tuple[Circle | Polygon, ...]
    goal_m: tuple[float, float]
    goal_radius_m: float


@dataclass(frozen=True)
class Plan:
    """A planned path: length (m) to the goal circle and the waypoints [(x_m, y_m), ...]."""

    length_m: float
    waypoints: tuple[tuple[float, float], ...]


def _point_segment_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (m) from points ``p`` (..., 2) to segments ``a``-``b`` (..., 2), broadcast."""
    ab = b - a
    denom = np.sum(ab * ab, axis=-1)
    t = np.where(denom > 0, np.sum((p - a) * ab, axis=-1) / np.where(denom > 0, denom, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.sqrt(np.sum((p - closest) ** 2, axis=-1))


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
        b[..., 0] - o[..., 0]
    )


def _segment_segment_dist(
    p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
) -> np.ndarray:
    """Distance (m) between segments ``p0``-``p1`` and ``q0``-``q1`` (broadcast arrays)."""
    d1 = _cross(q0, q1, p0)
    d2 = _cross(q0, q1, p1)
    d3 = _cross(p0, p1, q0)
    d4 = _cross(p0, p1, q1)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    d = np.minimum(
        np.minimum(_point_segment_dist(p0, q0, q1), _point_segment_dist(p1, q0, q1)),
        np.minimum(_point_segment_dist(q0, p0, p1), _point_segment_dist(q1, p0, p1)),
    )
    return np.where(crossing, 0.0, d)


class _Geometry:
    """Obstacle edges and circles as arrays, with vectorised clearance tests for a robot radius."""

    def __init__(self, scene: Scene, robot_radius_m: float) -> None:
        self.scene = scene
        self.r = robot_radius_m
        edges = []
        circles = []
        for ob in scene.obstacles:
            if isinstance(ob, Circle):
                circles.append((ob.x_m, ob.y_m, ob.radius_m))
            else:
                v = ob.vertices_m
                for i in range(len(v)):
                    edges.append((*v[i], *v[(i + 1) % len(v)]))
        self.edges = np.asarray(edges, dtype=np.float64).reshape(-1, 4)
        self.circles = np.asarray(circles, dtype=np.float64).reshape(-1, 3)
        self.polygons = [
            np.asarray(ob.vertices_m, dtype=np.float64)
            for ob in scene.obstacles
            if isinstance(ob, Polygon)
        ]

    def _inside_polygons(self, pts: np.ndarray) -> np.ndarray:
        inside = np.zeros(len(pts), dtype=bool)
        x, y = pts[:, 0], pts[:, 1]
        for poly in self.polygons:
            hit = np.zeros(len(pts), dtype=bool)
            n = len(poly)
            for i in range(n):
                x1, y1 = poly[i]
                x2, y2 = poly[(i + 1) % n]
                cond = (y1 > y) != (y2 > y)
                with np.errstate(divide="ignore", invalid="ignore"):
                    xint = (x2 - x1) * (y - y1) / (y2 - y1) + x1
                hit ^= cond & (x < xint)
            inside |= hit
        return inside

    def points_free(self, pts: np.ndarray) -> np.ndarray:
        """True where a robot centred at each point (n, 2) touches nothing."""
        r = self.r - EPS
        s = self.scene
        ok = (
            (pts[:, 0] >= r)
            & (pts[:, 0] <= s.width_m - r)
            & (pts[:, 1] >= r)
            & (pts[:, 1] <= s.height_m - r)
        )
        if len(self.edges):
            d = _point_segment_dist(
                pts[:, None, :], self.edges[None, :, :2], self.edges[None, :, 2:]
            )
            ok &= np.all(d >= r, axis=1)
        if len(self.circles):
            d = np.hypot(
                pts[:, None, 0] - self.circles[None, :, 0],
                pts[:, None, 1] - self.circles[None, :, 1],
            )
            ok &= np.all(d >= self.circles[None, :, 2] + r, axis=1)
        ok &= ~self._inside_polygons(pts)
        return ok

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """True where the robot sweeping each segment ``a[i]``-``b[i]`` touches nothing.

        Both end points must already be free; the shrunk arena is convex, so the segment then
        stays inside it, and no segment between free points can lie wholly inside an obstacle
        without crossing one of its edges.
        """
        ok = np.ones(len(a), dtype=bool)
        r = self.r - EPS
        if len(self.edges):
            d = _segment_segment_dist(
                a[:, None, :], b[:, None, :], self.edges[None, :, :2], self.edges[None, :, 2:]
            )
            ok &= np.all(d >= r, axis=1)
        if len(self.circles):
            d = _point_segment_dist(self.circles[None, :, :2], a[:, None, :], b[:, None, :])
            ok &= np.all(d >= self.circles[None, :, 2] + r, axis=1)
        return ok


def _corner_samples(scene: Scene, robot_radius_m: float, arc_points: int) -> np.ndarray:
    """Vertices of circumscribed polygons around obstacle corners and cylinders (m)."""
    angles = 2 * math.pi * (np.arange(arc_points) + 0.5) / arc_points
    ring = np.stack([np.cos(angles), np.sin(angles)], axis=1) / math.cos(math.pi / arc_points)
    pts = []
    for ob in scene.obstacles:
        if isinstance(ob, Circle):
            pts.append(np.array([ob.x_m, ob.y_m]) + ring * (ob.radius_m + robot_radius_m))
        else:
            for vx, vy in ob.vertices_m:
                pts.append(np.array([vx, vy]) + ring * robot_radius_m)
    return np.concatenate(pts) if pts else np.zeros((0, 2))


def shortest_path(
    scene: Scene,
    start_m: tuple[float, float],
    robot_radius_m: float,
    arc_points: int = 32,
    goal_points: int = 64,
) -> Plan | None:
    """Shortest collision-free path from ``start_m`` to the goal circle of ``scene``.

    Args:
        scene: Arena size, obstacles and goal (m).
        start_m: Start position of the robot's centre (m).
        robot_radius_m: Body radius (m); SimParams' default is 0.0285 m.
        arc_points: Samples per full turn around each rounded corner.
        goal_points: Samples on the goal circle, besides the direct approach points.

    Returns:
        The :class:`Plan` (length in metres, 0 when the start is inside the goal circle), or
        ``None`` when no collision-free path exists or the start itself collides.
    """
    geo = _Geometry(scene, robot_radius_m)
    start = np.asarray(start_m, dtype=np.float64).reshape(1, 2)
    goal = np.asarray(scene.goal_m, dtype=np.float64)
    rg = scene.goal_radius_m
    if not geo.points_free(start)[0]:
        return None
    if math.dist(start_m, scene.goal_m) <= rg:
        return Plan(0.0, (tuple(map(float, start_m)),))

    corners = _corner_samples(scene, robot_radius_m, arc_points)
    corners = corners[geo.points_free(corners)] if len(corners) else corners
    nodes = np.concatenate([start, corners])
    n = len(nodes)

    # Goal edges: from each node straight at the light, stopping on the goal circle (the exact
    # shortest final leg when the segment is free), plus sampled points on the circle.
    ga = 2 * math.pi * np.arange(goal_points) / goal_points
    rim = goal + rg * np.stack([np.cos(ga), np.sin(ga)], axis=1)
    rim = rim[geo.points_free(rim)]

    # Node-to-node visibility, all pairs at once (upper triangle).
    iu, ju = np.triu_indices(n, k=1)
    vis = geo.segments_free(nodes[iu], nodes[ju])
    adj: list[list[tuple[int, float]]] = [[] for _ in range(n + 1)]
    lengths = np.hypot(*(nodes[iu] - nodes[ju]).T)
    for i, j, w in zip(iu[vis], ju[vis], lengths[vis], strict=True):
        adj[i].append((int(j), float(w)))
        adj[j].append((int(i), float(w)))

    goal_node = n
    exits: dict[int, tuple[float, tuple[float, float]]] = {}
    to_c = goal[None, :] - nodes
    dist_c = np.hypot(to_c[:, 0], to_c[:, 1])
    inside = dist_c <= rg
    approach = (
        nodes + to_c * np.where(inside, 0.0, (dist_c - rg) / np.maximum(dist_c, 1e-300))[:, None]
    )
    direct_ok = geo.segments_free(nodes, approach) & geo.points_free(approach)
    for i in np.nonzero(direct_ok)[0]:
        exits[int(i)] = (float(max(dist_c[i] - rg, 0.0)), tuple(map(float, approach[i])))
    if len(rim):
        ii, kk = np.meshgrid(np.arange(n), np.arange(len(rim)), indexing="ij")
        ii, kk = ii.ravel(), kk.ravel()
        rim_ok = geo.segments_free(nodes[ii], rim[kk])
        w_rim = np.hypot(*(nodes[ii] - rim[kk]).T)
        for i, k, w in zip(ii[rim_ok], kk[rim_ok], w_rim[rim_ok], strict=True):
            if int(i) not in exits or w < exits[int(i)][0]:
                exits[int(i)] = (float(w), tuple(map(float, rim[k])))
    for i, (w, _) in exits.items():
        adj[i].append((goal_node, w))

    dist = [math.inf] * (n + 1)
    prev = [-1] * (n + 1)
    dist[0] = 0.0
    heap = [(0.0, 0)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        if u == goal_node:
            break
        for v, w in adj[u]:
            nd = d + w
            if nd < dist[v]:
                dist[v] = nd
                prev[v] = u
                heapq.heappush(heap, (nd, v))
    if math.isinf(dist[goal_node]):
        return None
    chain = []
    u = prev[goal_node]
    last = u
    while u != -1:
        chain.append(tuple(map(float, nodes[u])))
        u = prev[u]
    chain.reverse()
    chain.append(exits[last][1])
    return Plan(float(dist[goal_node]), tuple(chain))


def _shape_to_obstacle(shape: object) -> Circle | Polygon:
    """Convert one of ``cfql.sim``'s obstacle objects to a planner shape.

    Boxes and polygons expose ``vertices()`` (corners in metres); cylinders ``center_m`` and
    ``radius_m``.
    """
    kind = str(getattr(shape, "shape", type(shape).__name__)).lower()
    if kind == "cylinder":
        cx, cy = shape.center_m  # type: ignore[attr-defined]
        return Circle(float(cx), float(cy), float(shape.radius_m))  # type: ignore[attr-defined]
    vertices = getattr(shape, "vertices", None)
    if callable(vertices):
        return Polygon(tuple((float(x), float(y)) for x, y in vertices()))
    raise TypeError(f"unknown obstacle shape {kind!r}")


def scene_from_arena(arena: object, goal_radius_m: float | None = None) -> Scene:
    """Build a planner :class:`Scene` from a loaded ``cfql.sim.Arena``.

    Args:
        arena: The arena.
        goal_radius_m: Radius (m) of the goal circle for the robot's centre; default the
            arena's ``goal_radius_m``.
    """
    obstacles: Sequence[object] = arena.obstacles  # type: ignore[attr-defined]
    radius = arena.goal_radius_m if goal_radius_m is None else goal_radius_m  # type: ignore
    return Scene(
        width_m=float(arena.width_m),  # type: ignore[attr-defined]
        height_m=float(arena.height_m),  # type: ignore[attr-defined]
        obstacles=tuple(_shape_to_obstacle(o) for o in obstacles),
        goal_m=tuple(map(float, arena.light_position_m)),  # type: ignore[attr-defined]
        goal_radius_m=float(radius),
    )
