"""A planned path made ready for an autopilot: pruned waypoints in latitude/longitude.

:func:`route_waypoints` keeps the turning points of a (smoothed) path and adds
points on curves until every straight leg between consecutive waypoints

- keeps at least ``clearance`` [m] from every blocked cell (default: the path's own
  minimum clearance less 5 % of a cell, at most 0.1 m), measured exactly
  (shapely distance from the leg to the union of the blocked squares near it), and
- departs from the path it replaces by at most ``max_deviation`` [m].

:func:`build_route` projects the waypoints to WGS-84 through the map's frame and
gives each leg a speed no higher than the cruise speed and than what the turn at
its end allows at ``max_lateral_accel`` (``v = sqrt(a * r)``, ``r`` the radius of
the circle through the waypoints before, at and after the turn).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from usvplan.errors import ParameterError
from usvplan.geo import GeoFrame
from usvplan.maps.grid import GridMap
from usvplan.params import Params, param

__all__ = ["ExportParams", "Route", "build_route", "leg_clearance", "route_waypoints"]


@dataclasses.dataclass(frozen=True)
class ExportParams(Params):
    """How a path becomes an autopilot route."""

    speed: float = param(2.0, unit="m/s", low=0.0, low_open=True, high=50.0, doc="cruise speed")
    min_speed: float = param(0.5, unit="m/s", low=0.0, low_open=True, doc="slowest leg")
    max_lateral_accel: float = param(
        0.5, unit="m/s^2", low=0.0, low_open=True, doc="sets the speed through turns"
    )
    acceptance_radius: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="waypoint reached (default: 1 cell, >= 2 m)"
    )
    clearance: float | None = param(
        None, unit="m", low=0.0, doc="legs keep this from land (default: what the path keeps)"
    )
    max_deviation: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="legs stay this close to the path (1 cell)"
    )
    legs: str = param(
        "rhumb", choices=("rhumb", "geodesic"), doc="what the file declares its legs to be"
    )
    leg_tolerance: float = param(
        10.0, unit="m", low=0.0, low_open=True, high=1e5,
        doc="every reading of a leg within this of the others (legs split until they are)",
    )  # fmt: skip
    leg_fraction: float = param(
        0.5, low=0.0, low_open=True, high=1.0,
        doc="... and within this fraction of the leg's clearance, if that is less",
    )  # fmt: skip


@dataclasses.dataclass(frozen=True)
class Route:
    """Waypoints of a route, in the map frame and in WGS-84.

    ``xy`` (N, 2) [m], ``lat``/``lon`` (N,) [deg], ``speed`` (N,) [m/s]: the speed of
    the leg *into* each waypoint (``speed[0]`` that of the first leg); ``length`` [m]
    of the polyline through the waypoints, ``clearance`` [m] the exact minimum
    distance of its legs to land, ``acceptance_radius`` [m], ``planner`` its name;
    ``legs`` what the file declares its legs to be ("rhumb" or "geodesic"),
    ``readings`` the leg readings ``clearance`` was certified for (empty: only the
    planner's own reading, not certified), ``spread`` [m] the most any two readings
    of one leg lie apart; ``leg_clearance`` [m] per leg, a lower bound on its
    clearance under every reading (``None``: the route's ``clearance`` on each).
    """

    xy: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    speed: np.ndarray
    length: float
    clearance: float
    acceptance_radius: float
    planner: str
    legs: str = "geodesic"
    readings: tuple[str, ...] = ()
    spread: float = math.nan
    leg_clearance: np.ndarray | None = None


def leg_clearance(grid: GridMap, a: np.ndarray, b: np.ndarray, cap: float = math.inf) -> float:
    """Exact distance [m] from segment ``a``-``b`` to the blocked cells and the map edge.

    Blocked squares within ``cap`` of the segment's bounding box are measured with
    shapely; a segment leaving the map has clearance 0.

    >>> g = GridMap(np.zeros((4, 6), dtype=bool), resolution=2.0)  # 12 m x 8 m
    >>> leg_clearance(g, np.array([3.0, 4.0]), np.array([9.0, 4.0]))  # 3 m to the west edge
    3.0
    >>> g = GridMap(np.array([[0, 0, 0, 0, 0, 0]] * 3 + [[0, 0, 1, 0, 0, 0]]), resolution=2.0)
    >>> leg_clearance(g, np.array([3.0, 4.0]), np.array([9.0, 4.0]))  # to the square [4,6]x[6,8]
    2.0
    """
    import shapely

    lo, hi = np.minimum(a, b), np.maximum(a, b)
    x0, y0 = grid.origin
    w, h = grid.width * grid.resolution, grid.height * grid.resolution
    edge = min(lo[0] - x0, lo[1] - y0, x0 + w - hi[0], y0 + h - hi[1])
    if edge < 0:
        return 0.0
    # a point of the leg is at most as far as the nearest sample's exact clearance: only
    # squares within that (plus half a diagonal) of the leg can be the nearest one
    n = max(2, math.ceil(float(np.hypot(*(b - a))) / (0.5 * grid.resolution)) + 1)
    samples = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    reach = min(cap, edge, float(grid.clearance(samples).min()) + 1e-9)
    c0 = np.floor((lo - reach - grid.origin) / grid.resolution).astype(int)
    c1 = np.floor((hi + reach - grid.origin) / grid.resolution).astype(int)
    c0 = np.maximum(c0, 0)
    c1 = np.minimum(c1, [grid.width - 1, grid.height - 1])
    block = grid.occupancy[c0[1] : c1[1] + 1, c0[0] : c1[0] + 1]
    ys, xs = np.nonzero(block)
    r = grid.resolution
    bx, by = (xs + c0[0]) * r + x0, (ys + c0[1]) * r + y0
    # only squares whose centre is within reach + half a diagonal can be nearer than reach
    near = _point_segment_distance(bx + 0.5 * r, by + 0.5 * r, a, b) <= reach + 0.71 * r
    if not near.any():
        return float(reach)
    boxes = shapely.box(bx[near], by[near], bx[near] + r, by[near] + r)
    leg = shapely.LineString([a, b]) if np.any(a != b) else shapely.Point(a)
    return float(min(reach, shapely.distance(boxes, leg).min()))


def _point_segment_distance(px: np.ndarray, py: np.ndarray, a: np.ndarray, b: np.ndarray):
    d = b - a
    n = float(d @ d)
    t = np.clip(((px - a[0]) * d[0] + (py - a[1]) * d[1]) / n, 0.0, 1.0) if n > 0 else 0.0
    return np.hypot(px - (a[0] + t * d[0]), py - (a[1] + t * d[1]))


def _deviation(path: np.ndarray, i: int, j: int) -> float:
    """Largest distance of path[i..j] from the segment path[i]-path[j]."""
    a, b = path[i], path[j]
    pts = path[i : j + 1]
    d = b - a
    n = float(d @ d)
    t = np.clip(((pts - a) @ d) / n, 0.0, 1.0) if n > 0 else np.zeros(len(pts))
    return float(np.hypot(*(pts - (a + t[:, None] * d)).T).max())


def route_waypoints(
    path: np.ndarray, grid: GridMap, clearance: float, max_deviation: float
) -> np.ndarray:
    """Indices into ``path`` of the waypoints (first and last always kept).

    Greedy: from each waypoint, the farthest later path point whose leg keeps
    ``clearance`` and ``max_deviation`` becomes the next one (found by doubling,
    then bisection, so a long straight stretch costs O(log n) leg checks).

    >>> g = GridMap(np.zeros((10, 10), dtype=bool))
    >>> route_waypoints(np.array([[1.0, 1], [2, 2], [3, 3], [3, 5], [3, 8]]), g, 0.5, 0.1)
    array([0, 2, 4])
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) < 2:
        raise ParameterError(f"path: expected (N >= 2, 2) points, got shape {path.shape}")

    def ok(i: int, j: int) -> bool:
        if j == i + 1:
            return True  # the path's own step: kept as is
        if _deviation(path, i, j) > max_deviation:
            return False
        return leg_clearance(grid, path[i], path[j], cap=clearance + 1.0) >= clearance

    keep, i, last = [0], 0, len(path) - 1
    while i < last:
        step, good = 1, i + 1
        while good + step <= last and ok(i, good + step):
            good += step
            step *= 2
        lo, hi = good, min(last, good + step)  # ok(i, lo); hi unchecked or failing
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if ok(i, mid) else (lo, mid)
        if hi == last and hi > lo and ok(i, hi):
            lo = hi
        keep.append(lo)
        i = lo
    return np.asarray(keep)


def _turn_radius(xy: np.ndarray) -> np.ndarray:
    """Radius [m] of the circle through each waypoint and its neighbours (inf at ends)."""
    r = np.full(len(xy), np.inf)
    for k in range(1, len(xy) - 1):
        a, b, c = xy[k - 1], xy[k], xy[k + 1]
        cross = abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        sides = math.dist(a, b) * math.dist(b, c) * math.dist(a, c)
        r[k] = sides / (2.0 * cross) if cross > 1e-12 else np.inf
    return r


def build_route(
    path: np.ndarray,
    grid: GridMap,
    frame: GeoFrame,
    params: ExportParams | None = None,
    planner: str = "",
) -> Route:
    """The :class:`Route` of ``path`` (world [m], on ``grid``, in ``frame``)."""
    p = params or ExportParams()
    path = np.asarray(path, dtype=float)
    if p.clearance is not None:
        need = p.clearance
    else:  # what the path itself keeps (less 5 % of a cell, at most 0.1 m)
        need = float(np.min(grid.clearance(path))) if len(path) else 0.0
        need = max(0.0, need - min(0.05 * grid.resolution, 0.1))
    deviation = p.max_deviation if p.max_deviation is not None else grid.resolution
    keep = route_waypoints(path, grid, need, deviation)
    xy = path[keep]
    legs = [leg_clearance(grid, xy[k], xy[k + 1]) for k in range(len(xy) - 1)]
    lat, lon = frame.to_geodetic(xy[:, 0], xy[:, 1])
    v_turn = np.sqrt(p.max_lateral_accel * _turn_radius(xy))
    speed = np.clip(v_turn, p.min_speed, p.speed)
    speed[0] = speed[1] if len(speed) > 1 else p.speed
    radius = p.acceptance_radius if p.acceptance_radius else max(2.0, grid.resolution)
    return Route(
        xy=xy,
        lat=lat,
        lon=lon,
        speed=speed,
        length=float(np.hypot(*np.diff(xy, axis=0).T).sum()),
        clearance=float(min(legs)) if legs else 0.0,
        acceptance_radius=float(radius),
        planner=planner,
    )
