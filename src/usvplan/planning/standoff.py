"""Routes that stand off the shore: a clearance requirement, kept where it can be.

:func:`standoff_route` plans on a grid map with a cost on the distance to the shore,
as Nav2's inflation layer does: a step into a cell whose centre is ``d`` metres from
the nearest obstacle square costs its length times ``1 + weight * ((C - d) / C)**2``
where ``d < C`` (the requested clearance), its plain length elsewhere, and cells
closer than the hull's half-beam (``hull_radius``) are never entered (the route's
ends excepted: a quay is where a vessel lies). The least-cost path (Dijkstra of
``scipy.sparse.csgraph``, 8-connected, no corner cut) therefore stays at least ``C``
off wherever a detour costs less than ``weight`` times the stretch it avoids (100 by
default: nearly always), and keeps the most clearance it can where the water is
narrower (the cost falls as the clearance grows). It is then pulled taut: a
shortcut is taken only when the straight leg keeps, at every sample (a quarter cell
apart), ``min(C, what the grid path keeps at its vertex nearest the sample)``.

The result's clearance is certified by exact geometry (:func:`certify`): the
distance from the route's polyline to the obstacle geometry (the coastline
polygons of a geo map, or the squares of the blocked cells), found by shapely, with
its place; every stretch where the route is nearer than ``C`` is listed with its
least clearance and where it occurs.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from usvplan.errors import InvalidQuery, ParameterError
from usvplan.maps.grid import GridMap
from usvplan.params import Params, param

__all__ = ["MAX_STANDOFF_CELLS", "Shortfall", "StandoffParams", "StandoffRoute", "certify",
           "standoff_route"]  # fmt: skip

MAX_STANDOFF_CELLS = 4_000_000
"""Most cells of a map the standoff search takes (its graph holds ~8 edges a cell)."""


@dataclasses.dataclass(frozen=True)
class StandoffParams(Params):
    """Parameters of :func:`standoff_route` (metres)."""

    clearance: float = param(50.0, unit="m", low=0.0, high=1e6, doc="requested clearance")
    hull_radius: float = param(
        1.0, unit="m", low=0.0, high=1e4, doc="never nearer the shore than this (half beam)"
    )
    weight: float = param(
        100.0, low=0.0, high=1e6, doc="extra cost per metre at the shore (0 = shortest path)"
    )


@dataclasses.dataclass(frozen=True)
class Shortfall:
    """A stretch nearer the shore than requested: its least ``clearance`` [m] at world
    point ``at`` [m], from arc length ``start`` to ``end`` [m] along the route."""

    clearance: float
    at: tuple[float, float]
    start: float
    end: float


@dataclasses.dataclass(frozen=True)
class StandoffRoute:
    """``path`` [m] (waypoints), its ``length`` [m], the ``clearance`` [m] certified by
    exact geometry and where it occurs (``nearest`` [m]), the ``requested`` one, and
    the ``shortfalls`` (stretches nearer than requested)."""

    path: np.ndarray
    length: float
    clearance: float
    nearest: tuple[float, float]
    requested: float
    shortfalls: tuple[Shortfall, ...]


def _graph(grid: GridMap, allowed: np.ndarray, cost: np.ndarray) -> Any:
    """The 8-connected step graph over ``allowed`` cells (a diagonal needs both of its
    orthogonal neighbours allowed), each step its length times the mean cell cost."""
    from scipy import sparse

    h, w = allowed.shape
    index = np.arange(h * w).reshape(h, w)
    rows, cols, weights = [], [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ys, ye = 0, h - dy
        xs, xe = max(0, -dx), w - max(0, dx)
        a = allowed[ys:ye, xs:xe] & allowed[ys + dy : ye + dy, xs + dx : xe + dx]
        if dx and dy:  # no corner cut
            a &= allowed[ys + dy : ye + dy, xs:xe] & allowed[ys:ye, xs + dx : xe + dx]
        u = index[ys:ye, xs:xe][a]
        v = index[ys + dy : ye + dy, xs + dx : xe + dx][a]
        step = grid.resolution * math.hypot(dx, dy)
        wgt = step * 0.5 * (cost.ravel()[u] + cost.ravel()[v])
        rows += [u, v]
        cols += [v, u]
        weights += [wgt, wgt]
    return sparse.csr_matrix(
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w,) * 2
    )


def _taut(grid: GridMap, pts: np.ndarray, kept: np.ndarray, floor: float) -> np.ndarray:
    """Indices of a taut sub-polyline: from each kept vertex the farthest later one
    (doubling, then bisection) whose straight leg keeps, at every sample (a quarter
    cell apart), ``min(floor, what the grid path keeps at its vertex nearest that
    sample)``: a shortcut never comes nearer the shore than the path it replaces."""
    from scipy.spatial import cKDTree

    tree = cKDTree(pts)
    step = grid.resolution / 4.0

    def keeps(i: int, j: int) -> bool:
        a, b = pts[i], pts[j]
        k = max(2, math.ceil(float(np.hypot(*(b - a))) / step) + 1)
        samples = a + np.linspace(0.0, 1.0, k)[:, None] * (b - a)
        _, nearest = tree.query(samples)
        need = np.minimum(floor, kept[nearest]) - 1e-9
        return bool(np.all(grid.clearance(samples, cap=floor + 1.0) >= need))

    out, i, n = [0], 0, len(pts)
    while i < n - 1:
        good, jump = i + 1, 2
        while i + jump < n and keeps(i, i + jump):
            good, jump = i + jump, 2 * jump
        bad = min(i + jump, n)
        while bad - good > 1:  # the last good and the first bad of the doubling
            mid = (good + bad) // 2
            good, bad = (mid, bad) if keeps(i, mid) else (good, mid)
        out.append(good)
        i = good
    return np.asarray(out)


def standoff_route(grid: GridMap, start: tuple[int, int], goal: tuple[int, int],
                   params: StandoffParams | None = None,
                   obstacles: Any = None) -> StandoffRoute:  # fmt: skip
    """The least-cost route from cell ``start`` to cell ``goal`` (see the module).

    ``obstacles``: shapely geometry of what the clearance is measured to, in the
    grid's world frame [m] (e.g. the coastline polygons of a geo map); default the
    blocked cells' squares.

    Raises
    ------
    InvalidQuery
        No way that keeps the hull's clearance.
    ParameterError
        A map over :data:`MAX_STANDOFF_CELLS` cells.

    Examples
    --------
    A channel 100 m wide (rows 1 to 10 of 10 m cells): 60 m are asked, the route keeps
    45 m, the most a row of cell centres can (the channel's middle is a cell edge), and
    says so: one stretch short, the whole route.

    >>> occ = np.zeros((12, 40), dtype=bool); occ[0] = occ[-1] = True
    >>> grid = GridMap(occ, resolution=10.0)
    >>> r = standoff_route(grid, (10, 5), (30, 5), StandoffParams(clearance=60.0))
    >>> r.clearance, len(r.shortfalls), r.shortfalls[0].clearance, r.length
    (45.0, 1, 45.0, 200.0)
    """
    from scipy.sparse.csgraph import dijkstra

    p = params or StandoffParams()
    if grid.width * grid.height > MAX_STANDOFF_CELLS:
        raise ParameterError(f"clearance: the map's {grid.width} x {grid.height} cells exceed "
                             f"MAX_STANDOFF_CELLS = {MAX_STANDOFF_CELLS}")  # fmt: skip
    d = np.asarray(grid.clearance_field)
    allowed = (~grid.occupancy) & (d >= p.hull_radius)
    for x, y in (start, goal):
        allowed[y, x] = not grid.occupancy[y, x]
    c = max(p.clearance, 1e-9)
    cost = 1.0 + p.weight * np.clip((c - d) / c, 0.0, 1.0) ** 2
    s, g = start[1] * grid.width + start[0], goal[1] * grid.width + goal[0]
    dist, pred = dijkstra(_graph(grid, allowed, cost), indices=s, return_predecessors=True)
    if not np.isfinite(dist[g]):
        raise InvalidQuery(f"no way from {start} to {goal} keeps the hull's {p.hull_radius:g} m "
                           "off the obstacles")  # fmt: skip
    cells = [g]
    while cells[-1] != s:
        cells.append(int(pred[cells[-1]]))
    cells = np.array(cells[::-1])
    xy = np.column_stack([cells % grid.width, cells // grid.width])
    pts = grid.cell_to_world(xy)
    keep = _taut(grid, pts, d[xy[:, 1], xy[:, 0]], c)
    path = pts[keep]
    return certify(grid, path, p.clearance, obstacles)


def _cell_squares(grid: GridMap) -> Any:
    """The blocked cells (and the map's rim, which counts as obstacle) as shapely
    geometry in world coordinates."""
    import shapely
    from rasterio import features
    from rasterio.transform import Affine

    occ = grid.occupancy[::-1].astype(np.uint8)  # rasterio's row 0 is the top
    (ox, oy), r = grid.origin, grid.resolution
    transform = Affine(r, 0.0, ox, 0.0, -r, oy + grid.height * r)
    found = features.shapes(occ, mask=occ == 1, transform=transform)
    shapes = [shapely.geometry.shape(g) for g, _ in found]
    rim = shapely.box(ox, oy, ox + grid.width * r, oy + grid.height * r).exterior
    return shapely.union_all([*shapes, rim])


def certify(grid: GridMap, path: np.ndarray, requested: float,
            obstacles: Any = None) -> StandoffRoute:  # fmt: skip
    """The route ``path`` [m] with its clearance measured exactly against
    ``obstacles`` (default the blocked cells' squares and the map's rim), and the
    stretches nearer than ``requested`` [m] (found on samples every tenth of a cell,
    each reported at its least exact distance).
    """
    import shapely

    path = np.asarray(path, dtype=float)
    geom = obstacles if obstacles is not None else _cell_squares(grid)
    line = shapely.LineString(path) if len(path) > 1 else shapely.Point(path[0])
    nearest_line = shapely.shortest_line(line, geom)
    clearance = float(shapely.distance(line, geom))
    nearest = tuple(float(v) for v in np.asarray(nearest_line.coords)[0])
    seg = np.hypot(*np.diff(path, axis=0).T) if len(path) > 1 else np.zeros(0)
    length = float(seg.sum())
    shortfalls: list[Shortfall] = []
    if clearance < requested and length > 0:
        n = max(2, math.ceil(length / (grid.resolution / 10.0)) + 1)
        s = np.linspace(0.0, length, n)
        pts = shapely.line_interpolate_point(line, s)
        dist = shapely.distance(pts, geom)
        low = dist < requested
        edges = np.flatnonzero(np.diff(np.concatenate([[0], low.astype(int), [0]])))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            k = a + int(np.argmin(dist[a:b]))
            at = shapely.get_coordinates(pts[k])[0]
            shortfalls.append(Shortfall(float(dist[k]), (float(at[0]), float(at[1])),
                                        float(s[a]), float(s[b - 1])))  # fmt: skip
    return StandoffRoute(path, length, clearance, nearest, float(requested), tuple(shortfalls))
