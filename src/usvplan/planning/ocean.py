"""Ocean routes by multi-resolution search: a coarse global grid, refined near land.

:func:`ocean_route` plans between two latitude/longitude points on nested
latitude/longitude lattices (:mod:`usvplan.maps.landtiles`), each ``refine`` times
finer than the one above:

1. **Coarse level** (``coarse_deg``, 0.05 degrees ~ 5.5 km): a box around both
   points (the shorter way round in longitude, so Pacific crossings cross the
   antimeridian), a cell blocked only when it is *all* land, so a canal or strait
   narrower than a cell stays open; 8-connected A*.
2. **Refinement**: along the path, a cell is *clean* when it and its 8 neighbours
   hold no land at all (a straight leg between clean cells' centres is on water);
   every run of other cells (cut into pieces of at most ``max_run`` cells) is
   planned again one level finer, inside a corridor of ``margin`` parent cells
   around it, and its own unclean runs again, down to ``levels`` levels (0.00005
   degrees ~ 5.5 m by default). The finest level blocks every cell with *any* land,
   so its cells are water; the levels above block only all-land cells, except that
   the second finest first tries cells free of any land and stops there when they
   give a way (so the finest level is only used where the passage is narrow). Where
   a corridor holds no path it is widened ``4 x`` once; where a level finds no way
   at all (an isthmus thinner than the parent's cells), the parent cell where the
   way is cut is blocked and the parent path searched again (``max_repairs``).
3. **Pruning**: the joined polyline is pulled taut along WGS-84 geodesics: from each
   waypoint, the farthest later vertex whose geodesic leg is clear of land (sampled
   every 50 ``spacing`` m to reject quickly, then every ``spacing`` m on the
   full-resolution point mask of ``roaring-landmask`` and exactly against the
   polygons), found by doubling then bisection.

Points on land (a port's quay) are moved to the nearest water cell connected to the
other end;
the route reports how far (``start_offset``, ``goal_offset``). The lattice's cells
are ``coarse_deg`` of latitude by ``coarse_deg / cos(mid-latitude)`` of longitude,
square in metres at the box's middle; the grid search treats them as squares, the
pruning measures on the ellipsoid.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence

import numpy as np
from scipy import ndimage

from usvplan.errors import ParameterError
from usvplan.geo import wrap_lon

__all__ = ["MAX_COARSE_CELLS", "OceanParams", "OceanRoute", "ocean_route", "route_box"]

MAX_COARSE_CELLS = 25_000_000
"""Most cells of the coarse lattice (the finer levels are bounded by their corridors:
``max_run`` parent cells long, ``margin`` wide, ``refine**2`` cells each)."""


@dataclasses.dataclass(frozen=True)
class OceanParams:
    """Parameters of :func:`ocean_route` (degrees at the edge, metres for lengths)."""

    coarse_deg: float = 0.05
    refine: int = 10
    levels: int = 4
    margin: int = 3
    max_run: int = 150
    max_repairs: int = 12
    spacing: float = 10.0
    lat_margin_deg: float = 12.0
    lon_margin_deg: float = 20.0
    provider: str = "Osm"

    def __post_init__(self) -> None:
        if not (0.001 <= self.coarse_deg <= 1.0):
            raise ParameterError(f"coarse_deg: must be in [0.001, 1], got {self.coarse_deg}")
        for key, lo in (
            ("refine", 2),
            ("levels", 1),
            ("margin", 1),
            ("max_run", 10),
            ("max_repairs", 1),
        ):
            if int(getattr(self, key)) != getattr(self, key) or getattr(self, key) < lo:
                raise ParameterError(f"{key}: must be an integer >= {lo}")
        if not self.spacing > 0:
            raise ParameterError(f"spacing: must be > 0 [m], got {self.spacing}")


@dataclasses.dataclass(frozen=True)
class OceanRoute:
    """A route: ``status`` "found" or "no_path"; ``lat``, ``lon`` [deg] of its
    waypoints; ``length`` [m] on WGS-84; offsets [m] of the ends moved onto water;
    ``cells`` searched per level; ``times`` [s] per stage; ``land_legs``: legs (index
    of their first waypoint) that meet land, kept because the refined path itself
    crossed there (reported, never hidden)."""

    status: str
    lat: np.ndarray
    lon: np.ndarray
    length: float
    start_offset: float
    goal_offset: float
    cells: tuple[int, ...]
    times: dict[str, float]
    land_legs: tuple[int, ...] = ()

    @property
    def found(self) -> bool:
        return self.status == "found"


def route_box(
    a: Sequence[float], b: Sequence[float], lat_margin: float = 12.0, lon_margin: float = 20.0
) -> tuple[float, float, float, float]:
    """``(south, west, north, east)`` [deg] around points ``a``, ``b`` = (lat, lon): the
    shorter way round in longitude (``west > east`` across 180), margins added.

    >>> route_box((10.0, 170.0), (20.0, -170.0))
    (-2.0, 150.0, 32.0, -150.0)
    """
    (lat_a, lon_a), (lat_b, lon_b) = a, b
    east_span = (lon_b - lon_a) % 360.0
    west, span = (lon_a, east_span) if east_span <= 180 else (lon_b, 360.0 - east_span)
    extra = min(lon_margin, 0.5 * (359.0 - span))
    south = max(-85.0, min(lat_a, lat_b) - lat_margin)
    north = min(85.0, max(lat_a, lat_b) + lat_margin)
    west = float(wrap_lon(west - extra))
    return south, west, north, float(wrap_lon(west + span + 2 * extra))


class _Lattice:
    """Nested lattices anchored at ``(west, south)``: level ``k`` cells are
    ``dlon / refine**k`` x ``dlat / refine**k`` degrees."""

    def __init__(self, west: float, south: float, dlon: float, dlat: float, params: OceanParams):
        self.west, self.south, self.dlon, self.dlat = west, south, dlon, dlat
        self.p = params

    def size(self, level: int) -> tuple[float, float]:
        f = float(self.p.refine**level)
        return self.dlon / f, self.dlat / f

    def cell(self, level: int, lat: float, lon: float) -> tuple[int, int]:
        dlon, dlat = self.size(level)
        x = ((lon - self.west) % 360.0) / dlon
        return math.floor(x), math.floor((lat - self.south) / dlat)

    def centres(self, level: int, cells: np.ndarray) -> np.ndarray:
        """(lat, lon) rows of the centres of cells (x, y) (lon may exceed 180)."""
        dlon, dlat = self.size(level)
        c = np.asarray(cells, dtype=float) + 0.5
        return np.column_stack([self.south + c[:, 1] * dlat, self.west + c[:, 0] * dlon])


class _Window:
    """One level's grid over cells ``[x0, x0 + nx) x [y0, y0 + ny)``, blocked where
    land (all land above the finest level, any land on it) or outside ``corridor``."""

    def __init__(self, lat: _Lattice, level: int, x0: int, y0: int, corridor: np.ndarray):
        from usvplan.maps.landtiles import lattice_land

        self.lat, self.level, self.x0, self.y0 = lat, level, x0, y0
        dlon, dlat = lat.size(level)
        any_land, all_land = lattice_land(
            lat.west + x0 * dlon, lat.south + y0 * dlat, dlon, dlat, corridor.shape,
            lat.p.provider,
        )  # fmt: skip
        self.any_land, self._all_land, self._outside = any_land, all_land, ~corridor
        self.use_rule(finest=level == lat.p.levels - 1)

    def use_rule(self, finest: bool) -> None:
        """Block any land and refine no further (``finest``), or only all-land cells."""
        self.finest = finest
        self.blocked = (self.any_land if finest else self._all_land) | self._outside
        self._nearest: np.ndarray | None = None

    def snap(self, lat: float, lon: float) -> tuple[int, int]:
        """The free cell (window coordinates) nearest the point's cell."""
        x, y = self.own_cell(np.array([lat, lon]))
        if not self.blocked[y, x]:
            return x, y
        if self._nearest is None:
            _, self._nearest = ndimage.distance_transform_edt(self.blocked, return_indices=True)
        iy, ix = self._nearest[:, y, x]
        return int(ix), int(iy)

    def resnap(
        self, a: np.ndarray, b: np.ndarray, sa: tuple[int, int], sb: tuple[int, int]
    ) -> tuple[tuple[int, int], tuple[int, int]] | None:
        """Ends moved into one water component when a moved end (a point on land)
        fell into a pocket (a basin, a lake): the moved end goes to the nearest cell
        of the other end's component (of the larger one when both moved); ``None``
        when both ends are on water in different components (a real barrier)."""
        labels, _ = ndimage.label(~self.blocked)  # 4-connected, as A* moves
        la, lb = labels[sa[1], sa[0]], labels[sb[1], sb[0]]
        moved_a = self.own_cell(a) != sa
        moved_b = self.own_cell(b) != sb
        if la == lb or not (moved_a or moved_b):
            return None
        if moved_a and moved_b:
            sizes = np.bincount(labels.ravel())
            moved_a = sizes[la] < sizes[lb]
            moved_b = not moved_a
        keep = lb if moved_a else la
        _, (iy, ix) = ndimage.distance_transform_edt(labels != keep, return_indices=True)
        x, y = self.own_cell(a if moved_a else b)
        cell = (int(ix[y, x]), int(iy[y, x]))
        return (cell, sb) if moved_a else (sa, cell)

    def own_cell(self, p: np.ndarray) -> tuple[int, int]:
        x, y = self.lat.cell(self.level, float(p[0]), float(p[1]))
        ny, nx = self.blocked.shape
        return min(max(x - self.x0, 0), nx - 1), min(max(y - self.y0, 0), ny - 1)

    def search(self, a: tuple[int, int], b: tuple[int, int]) -> np.ndarray | None:
        from usvplan.maps.grid import GridMap
        from usvplan.planning.api import plan

        if self.blocked[a[1], a[0]] or self.blocked[b[1], b[0]]:
            return None
        if a == b:
            return np.array([a])
        result = plan(GridMap(self.blocked), a, b, planner="astar")
        return np.asarray(result.cells) if result.found else None


def _corridor(cells: np.ndarray, margin: int, refine: int) -> tuple[int, int, np.ndarray]:
    """Origin and mask (one level finer) of the cells within ``margin`` of ``cells``."""
    lo = cells.min(axis=0) - margin
    hi = cells.max(axis=0) + margin + 1
    mask = np.zeros((hi[1] - lo[1], hi[0] - lo[0]), dtype=bool)
    mask[cells[:, 1] - lo[1], cells[:, 0] - lo[0]] = True
    mask = ndimage.binary_dilation(mask, np.ones((2 * margin + 1,) * 2, dtype=bool))
    fine = np.repeat(np.repeat(mask, refine, axis=0), refine, axis=1)
    return int(lo[0]) * refine, int(lo[1]) * refine, fine


class _Planner:
    def __init__(self, lattice: _Lattice, start: np.ndarray):
        self.lat, self.start = lattice, start
        self.p = lattice.p
        self.cells = [0] * self.p.levels

    def window(self, level: int, x0: int, y0: int, corridor: np.ndarray) -> _Window:
        self.cells[level] += corridor.size
        return _Window(self.lat, level, x0, y0, corridor)

    def refine(self, w: _Window, path: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(lat, lon) points of window ``w``'s cell path, its unclean runs replanned
        finer; ``a``, ``b`` are the exact ends (points, kept when on water). Where a
        finer level finds no way (an isthmus thinner than this level's cells), the
        cell it names is blocked here and the path searched again, up to
        ``max_repairs`` times."""
        for _ in range(self.p.max_repairs):
            try:
                return self._refine_once(w, path, a, b)
            except _Barrier as barrier:
                w.blocked[barrier.y - w.y0, barrier.x - w.x0] = True
                found = w.search((int(path[0, 0]), int(path[0, 1])),
                                 (int(path[-1, 0]), int(path[-1, 1])))  # fmt: skip
                if found is None:
                    raise _NoPath from None
                path = found
        raise _NoPath

    def _refine_once(self, w: _Window, path: np.ndarray, a: np.ndarray, b: np.ndarray):
        pts = self.lat.centres(w.level, path + np.array([w.x0, w.y0]))
        if w.finest:
            return pts
        dirty = ndimage.binary_dilation(w.any_land, np.ones((3, 3), dtype=bool))
        unclean = dirty[path[:, 1], path[:, 0]]
        # an end in its own clean cell is on water and sees the next centre: keep it
        if not unclean[0] and tuple(path[0]) == w.own_cell(a):
            pts[0] = a
        if not unclean[-1] and tuple(path[-1]) == w.own_cell(b):
            pts[-1] = b
        out: list[np.ndarray] = []
        i, n, prev_end = 0, len(path), -1
        while i < n:
            if not unclean[i]:
                out.append(pts[i : i + 1])
                i += 1
                continue
            j = i
            while j + 1 < n and unclean[j + 1]:
                j += 1
            lo, hi = max(i - 1, 0), min(j + 1, n - 1)  # clean cells on both sides
            if lo == prev_end:  # the previous run ended on this clean cell
                start = out[-1][-1]
            else:
                start = a if lo == 0 else pts[lo]
                if lo == i - 1:
                    out.pop()  # the run's start cell is replanned with it
            for k in range(lo, hi, self.p.max_run):
                end_k = min(k + self.p.max_run, hi)
                goal = b if end_k == n - 1 else pts[end_k]
                piece = self.deeper(w, path[k : end_k + 1], start, goal)
                out.append(piece)
                start = piece[-1]
            i, prev_end = hi + 1, hi
        return np.concatenate(out)

    def deeper(self, w: _Window, cells: np.ndarray, a: np.ndarray, b: np.ndarray):
        """Plan from point ``a`` to ``b`` one level below ``w``, near ``cells``
        (window ``w``'s coordinates); raises :class:`_Barrier` naming the cell of
        ``w`` to block when no way is found."""
        cells = cells + np.array([w.x0, w.y0])
        for margin in (self.p.margin, 4 * self.p.margin):
            x0, y0, corridor = _corridor(cells, margin, self.p.refine)
            fine = self.window(w.level + 1, x0, y0, corridor)
            if fine.level == self.p.levels - 2:  # the finest level only where needed:
                fine.use_rule(finest=True)  # first a way through cells free of any land
                # from the start itself (the previous piece ends there) unless it is
                # the route's own start; the goal may move (the next piece starts there)
                x, y = fine.own_cell(a)
                moves = fine.blocked[y, x] and not np.array_equal(a, self.start)
                path = None if moves else self._search(fine, a, b)[0]
                if path is not None:
                    return self.refine(fine, path, a, b)
                fine.use_rule(finest=False)
            path, sa, _ = self._search(fine, a, b)
            if path is not None:
                try:
                    return self.refine(fine, path, a, b)
                except _NoPath:
                    pass
        raise _barrier(fine, sa, cells, self.p.refine)

    @staticmethod
    def _search(fine: _Window, a: np.ndarray, b: np.ndarray):
        """Path between the snapped ends (moved out of a pocket if need be)."""
        sa, sb = fine.snap(*a), fine.snap(*b)
        path = fine.search(sa, sb)
        if path is None and (ends := fine.resnap(a, b, sa, sb)) is not None:
            sa, sb = ends
            path = fine.search(sa, sb)
        return path, sa, sb


def _barrier(fine: _Window, sa: tuple[int, int], cells: np.ndarray, refine: int) -> _Barrier:
    """The first interior cell of ``cells`` (one level above ``fine``) holding no
    free fine cell connected to ``sa``: where the way is cut."""
    labels, _ = ndimage.label(~fine.blocked)  # 4-connected, as A* moves
    reach = labels == labels[sa[1], sa[0]]
    ny, nx = reach.shape
    pad = np.zeros(((ny + refine - 1) // refine * refine, (nx + refine - 1) // refine * refine),
                   dtype=bool)  # fmt: skip
    pad[:ny, :nx] = reach
    coarse = pad.reshape(pad.shape[0] // refine, refine, -1, refine).any(axis=(1, 3))
    ox, oy = fine.x0 // refine, fine.y0 // refine
    if len(cells) < 3 or not reach.any():
        raise _NoPath
    for x, y in cells[1:-1]:
        if not coarse[y - oy, x - ox]:
            return _Barrier(int(x), int(y))
    x, y = cells[-2]
    return _Barrier(int(x), int(y))


class _NoPath(Exception):
    pass


class _Barrier(Exception):
    def __init__(self, x: int, y: int):
        super().__init__(x, y)
        self.x, self.y = x, y


def ocean_route(
    start: Sequence[float], goal: Sequence[float], params: OceanParams | None = None
) -> OceanRoute:
    """Route between ``start`` and ``goal`` = (lat, lon) [deg] over water.

    Returns
    -------
    OceanRoute
        ``status`` "no_path" when no level finds a way (e.g. through a canal the
        land data close).
    """
    p = params or OceanParams()
    for name, pt in (("start", start), ("goal", goal)):
        try:
            lat_pt, lon_pt = (float(v) for v in pt)
        except (TypeError, ValueError):
            lat_pt = lon_pt = math.nan
        if not (-85.0 < lat_pt < 85.0 and -180.0 <= lon_pt <= 180.0):
            raise ParameterError(f"{name}: expected (lat, lon) [deg] within 85 S-85 N, got {pt!r}")
    t0 = time.perf_counter()
    south, west, north, east = route_box(start, goal, p.lat_margin_deg, p.lon_margin_deg)
    mid = 0.5 * (south + north)
    dlat = p.coarse_deg
    dlon = dlat / max(math.cos(math.radians(mid)), 0.2)
    lattice = _Lattice(west, south, dlon, dlat, p)
    nx = math.ceil(((east - west) % 360.0) / dlon)
    ny = math.ceil((north - south) / dlat)
    if nx * ny > MAX_COARSE_CELLS:
        raise ParameterError(
            f"coarse_deg: {nx} x {ny} coarse cells exceed MAX_COARSE_CELLS = "
            f"{MAX_COARSE_CELLS}; choose a coarser coarse_deg or smaller margins"
        )
    a, b = np.array(start, float), np.array(goal, float)
    planner = _Planner(lattice, a)
    coarse = planner.window(0, 0, 0, np.ones((ny, nx), dtype=bool))
    sa, sb = coarse.snap(*a), coarse.snap(*b)
    path = coarse.search(sa, sb)
    if path is None and (ends := coarse.resnap(a, b, sa, sb)) is not None:
        path = coarse.search(*ends)
    times = {"coarse": time.perf_counter() - t0}
    if path is None:
        return _failed(p, times, planner.cells)
    try:
        pts = planner.refine(coarse, path, a, b) if p.levels > 1 else lattice.centres(0, path)
    except (_NoPath, _Barrier):
        times["refine"] = time.perf_counter() - t0 - times["coarse"]
        return _failed(p, times, planner.cells)
    times["refine"] = time.perf_counter() - t0 - times["coarse"]
    t1 = time.perf_counter()
    from usvplan.planning._geodesic import geodesic_length, prune_geodesic

    keep, land_legs = prune_geodesic(pts[:, 0], wrap_lon(pts[:, 1]), p.spacing, p.provider)
    lat, lon = pts[keep, 0], np.asarray(wrap_lon(pts[keep, 1]))
    times["prune"] = time.perf_counter() - t1
    offsets = [geodesic_length(np.array([q[0], r[0]]), np.array([q[1], r[1]]))
               for q, r in ((a, pts[0]), (b, pts[-1]))]  # fmt: skip
    return OceanRoute(
        "found", lat, lon, geodesic_length(lat, lon), offsets[0], offsets[1],
        tuple(planner.cells), times, tuple(land_legs),
    )  # fmt: skip


def _failed(p: OceanParams, times: dict[str, float], cells: list[int]) -> OceanRoute:
    empty = np.zeros(0)
    return OceanRoute("no_path", empty, empty, math.inf, 0.0, 0.0, tuple(cells), times)
