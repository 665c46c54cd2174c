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

from usvplan.errors import InvalidGoal, InvalidQuery, InvalidStart, ParameterError
from usvplan.geo import wrap_lon
from usvplan.params import Params, param

__all__ = [
    "MAX_COARSE_CELLS",
    "MAX_WINDOW_CELLS",
    "OceanParams",
    "OceanRoute",
    "ocean_route",
    "route_box",
]

MAX_COARSE_CELLS = 25_000_000
"""Most cells of the coarse lattice (the finer levels are bounded by their corridors:
``max_run`` parent cells long, ``margin`` wide, ``refine**2`` cells each)."""


MAX_WINDOW_CELLS = 25_000_000
"""Most cells of one refinement window (its corridor's bounding box, widened
``4 x`` on a retry): ``(max_run + 8 margin + 1)**2 * refine**2`` at most."""


@dataclasses.dataclass(frozen=True)
class OceanParams(Params):
    """Parameters of :func:`ocean_route` (degrees at the edge, metres for lengths)."""

    coarse_deg: float = param(
        0.05,
        unit="deg",
        low=0.001,
        high=1.0,
        doc="cell of the coarse lattice (latitude; longitude / cos)",
    )
    refine: int = param(10, low=2, high=20, doc="each level's cells are this many times finer")
    levels: int = param(4, low=1, high=6, doc="lattice levels, the coarse one included")
    margin: int = param(3, low=1, high=20, doc="corridor half-width [parent cells]")
    max_run: int = param(150, low=10, high=2000, doc="longest piece refined at once [cells]")
    max_repairs: int = param(
        12, low=1, high=1000, doc="parent cells blocked per window where a level finds no way"
    )
    spacing: float = param(
        10.0,
        unit="m",
        low=0.0,
        low_open=True,
        high=1000.0,
        doc="land samples along a leg are at most this far apart",
    )
    lat_margin_deg: float = param(
        12.0, unit="deg", low=0.0, high=90.0, doc="latitude added around both points"
    )
    lon_margin_deg: float = param(
        20.0, unit="deg", low=0.0, high=180.0, doc="longitude added around both points"
    )
    port_cells: int = param(
        200,
        low=10,
        high=1000,
        doc="half-width [cells of each level] of the window in which an "
        "end on land looks for open water, level by level upwards",
    )
    provider: str = param("Osm", choices=("Osm", "Gshhg"), doc="roaring-landmask coastline")

    def _check(self) -> None:
        side = (self.max_run + 8 * self.margin + 1) * self.refine
        if side * side > MAX_WINDOW_CELLS:
            raise ParameterError(
                f"max_run: windows of ({self.max_run} + 8 x {self.margin} + 1)**2 x "
                f"{self.refine}**2 cells exceed MAX_WINDOW_CELLS = {MAX_WINDOW_CELLS}"
            )  # fmt: skip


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
        finest = level == lat.p.levels - 1  # only ever blocks any land
        any_land, all_land = lattice_land(
            lat.west + x0 * dlon, lat.south + y0 * dlat, dlon, dlat, corridor.shape,
            lat.p.provider, all_land=not finest,
        )  # fmt: skip
        self.any_land, self._all_land, self._outside = any_land, all_land, ~corridor
        self.use_rule(finest=finest)

    def use_rule(self, finest: bool) -> None:
        """Block any land and refine no further (``finest``), or only all-land cells."""
        self.finest = finest
        rule = self.any_land if finest or self._all_land is None else self._all_land
        self.blocked = rule | self._outside

    def snap(self, lat: float, lon: float) -> tuple[int, int]:
        """The free cell (window coordinates) nearest the point's cell (``own_cell``
        itself when free): the nearest free cell of a square grown around it, then
        of the square that holds every cell as near as that one."""
        x, y = self.own_cell(np.array([lat, lon]))
        ny, nx = self.blocked.shape
        r = 1
        while True:
            near = _nearest_free(self.blocked, x, y, r)
            if near is not None:
                best = _nearest_free(self.blocked, x, y, math.ceil(near[2]))
                return best[0], best[1]  # type: ignore[index]
            if r > max(nx, ny):
                return x, y  # nothing free: the caller's search fails on it
            r *= 2

    def holds(self, p: np.ndarray) -> bool:
        """Whether the point's own cell is free."""
        x, y = self.own_cell(p)
        return not self.blocked[y, x]

    def reach(self, sa: tuple[int, int], b: np.ndarray, radius: int) -> tuple[int, int] | None:
        """The free cell connected to ``sa`` (4-connected, as A* moves) nearest the
        cell of point ``b`` and within ``radius`` cells of it; ``None`` if none is."""
        bx, by = self.own_cell(b)
        x0, y0 = max(bx - radius, 0), max(by - radius, 0)
        labels, _ = ndimage.label(~self.blocked)
        near = labels[y0 : by + radius + 1, x0 : bx + radius + 1] == labels[sa[1], sa[0]]
        if not near.any():
            return None
        iy, ix = np.nonzero(near)
        k = int(np.argmin((ix + x0 - bx) ** 2 + (iy + y0 - by) ** 2))
        return int(ix[k] + x0), int(iy[k] + y0)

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


def _nearest_free(blocked: np.ndarray, x: int, y: int, r: int):
    """``(x, y, distance)`` of the free cell nearest ``(x, y)`` within ``r`` cells
    (a square), or ``None``."""
    x0, y0 = max(x - r, 0), max(y - r, 0)
    iy, ix = np.nonzero(~blocked[y0 : y + r + 1, x0 : x + r + 1])
    if not len(ix):
        return None
    d2 = (ix + x0 - x) ** 2 + (iy + y0 - y) ** 2
    k = int(np.argmin(d2))
    return int(ix[k] + x0), int(iy[k] + y0), math.sqrt(float(d2[k]))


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
    """The refinement below the coarse path. Every point it outputs is on water in
    a cell free of any land (a clean cell's centre, a centre of a cell of a level
    that blocks any land, or an end of the route), so each piece can start exactly
    where the previous one ended: a piece's start never moves. Its goal is either
    fixed (a clean cell's centre, the route's goal) or *movable* (a cell centre where
    a long run is cut into pieces, which may be on land): it moves to the nearest
    free cell, and when that is cut off from the start, to the nearest cell reached
    from the start within one parent cell (the next piece starts where it ends)."""

    def __init__(self, lattice: _Lattice):
        self.lat = lattice
        self.p = lattice.p
        self.cells = [0] * self.p.levels

    def window(self, level: int, x0: int, y0: int, corridor: np.ndarray) -> _Window:
        self.cells[level] += corridor.size
        return _Window(self.lat, level, x0, y0, corridor)

    def refine(self, w: _Window, path: np.ndarray, a: np.ndarray, b: np.ndarray,
               b_moves: bool) -> np.ndarray:  # fmt: skip
        """(lat, lon) points of window ``w``'s cell path, its unclean runs replanned
        finer; ``a``, ``b`` are the exact ends (points, kept when on water). Where a
        finer level finds no way (an isthmus thinner than this level's cells), the
        cell it names is blocked here and the path searched again, up to
        ``max_repairs`` times."""
        for _ in range(self.p.max_repairs):
            try:
                return self._refine_once(w, path, a, b, b_moves)
            except _Barrier as barrier:
                w.blocked[barrier.y - w.y0, barrier.x - w.x0] = True
                found = w.search((int(path[0, 0]), int(path[0, 1])),
                                 (int(path[-1, 0]), int(path[-1, 1])))  # fmt: skip
                if found is None:
                    raise _NoPath from None
                path = found
        raise _NoPath

    def _refine_once(self, w: _Window, path: np.ndarray, a: np.ndarray, b: np.ndarray,
                     b_moves: bool) -> np.ndarray:  # fmt: skip
        pts = self.lat.centres(w.level, path + np.array([w.x0, w.y0]))
        if w.finest:
            return pts
        land = np.pad(w.any_land, 1)  # unclean: land in the cell or a neighbour
        unclean = np.zeros(len(path), dtype=bool)
        for dx in (0, 1, 2):
            for dy in (0, 1, 2):
                unclean |= land[path[:, 1] + dy, path[:, 0] + dx]
        # an end in its own clean cell is on water and sees the next centre: keep it
        if not unclean[0] and tuple(path[0]) == w.own_cell(a):
            pts[0] = a
        b_here = tuple(path[-1]) == w.own_cell(b)  # else b moved off its cell here
        if not unclean[-1] and b_here:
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
                last = end_k == n - 1
                goal = b if last and b_here else pts[end_k]
                moves = bool(unclean[end_k]) and (b_moves or not last)
                piece = self.deeper(w, path[k : end_k + 1], start, goal, moves)
                out.append(piece)
                start = piece[-1]
            i, prev_end = hi + 1, hi
        return np.concatenate(out)

    def deeper(self, w: _Window, cells: np.ndarray, a: np.ndarray, b: np.ndarray,
               b_moves: bool) -> np.ndarray:  # fmt: skip
        """Plan from point ``a`` to ``b`` one level below ``w``, near ``cells``
        (window ``w``'s coordinates); raises :class:`_Barrier` naming the cell of
        ``w`` to block when no way is found."""
        cells = cells + np.array([w.x0, w.y0])
        ends = np.array([self.lat.cell(w.level, *a), self.lat.cell(w.level, *b)])
        around = np.vstack([cells, ends])  # the corridor always holds both ends
        for margin in (self.p.margin, 4 * self.p.margin):
            x0, y0, corridor = _corridor(around, margin, self.p.refine)
            fine = self.window(w.level + 1, x0, y0, corridor)
            if fine.level == self.p.levels - 2:  # the finest level only where needed:
                fine.use_rule(finest=True)  # first a way through cells free of any land,
                # from the start itself and to the goal itself unless it may move
                if fine.holds(a) and (b_moves or fine.holds(b)):
                    path = self._search(fine, a, b, b_moves)
                    if path is not None:
                        return self.refine(fine, path, a, b, b_moves)
                fine.use_rule(finest=False)
            path = self._search(fine, a, b, b_moves)
            if path is not None:
                try:
                    return self.refine(fine, path, a, b, b_moves)
                except _NoPath:
                    pass
        raise _barrier(fine, fine.own_cell(a), cells, self.p.refine)

    def _search(self, fine: _Window, a: np.ndarray, b: np.ndarray,
                b_moves: bool) -> np.ndarray | None:  # fmt: skip
        """Cell path from ``a``'s own cell to ``b``'s (to the nearest free cell when
        ``b_moves``, or the nearest reached from ``a`` within a parent cell)."""
        sa = fine.own_cell(a)
        if not fine.holds(a):
            return None
        path = fine.search(sa, fine.snap(*b) if b_moves else fine.own_cell(b))
        if path is None and b_moves and (sb := fine.reach(sa, b, self.p.refine)) is not None:
            path = fine.search(sa, sb)
        return path


def _barrier(fine: _Window, sa: tuple[int, int], cells: np.ndarray, refine: int) -> _Barrier:
    """The first interior cell of ``cells`` (one level above ``fine``) holding no
    free fine cell connected to ``sa``: where the way is cut."""
    if fine.blocked[sa[1], sa[0]]:
        raise _NoPath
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


def _open_water(lattice: _Lattice, point: np.ndarray, name: str) -> np.ndarray:
    """``point`` itself when its cell of the finest level is free of land and in open
    water, else the centre of the nearest such cell: *open* is a component of free
    cells (4-connected, as A* moves) that reaches the rim of a window of
    ``2 port_cells + 1`` cells around the point, then of one 3 times wider; searched
    at the finest level first, then one level coarser until found. A cell free of
    land at a coarser level holds only cells free of land below, so every level of
    the route keeps the moved point in a free cell."""
    p = lattice.p
    h, finest = p.port_cells, p.levels - 1
    cos = max(math.cos(math.radians(float(point[0]))), 1e-3)
    for level in range(finest, 0 if finest else -1, -1):
        for half in (h, 3 * h):  # a wider window at this level before a coarser one
            found = _nearest_open(lattice, level, point, half, cos)
            if found is not None:
                return found
    far = 3 * h * lattice.size(level)[1] * 111.2
    error = InvalidStart if name == "start" else InvalidGoal
    raise error(f"{name}: no open water within {far:.0f} km of {point[0]:g}, {point[1]:g} (lat, "
                "lon), the end cannot be reached")  # fmt: skip


def _nearest_open(lattice: _Lattice, level: int, point: np.ndarray, h: int,
                  cos: float) -> np.ndarray | None:  # fmt: skip
    """The nearest open water of :func:`_open_water` in a window of ``2 h + 1`` cells
    of ``level`` (the point itself at the finest level), or ``None``."""
    from usvplan.maps.landtiles import lattice_land

    dlon, dlat = lattice.size(level)
    cx, cy = lattice.cell(level, float(point[0]), float(point[1]))
    any_land, _ = lattice_land(
        lattice.west + (cx - h) * dlon, lattice.south + (cy - h) * dlat, dlon, dlat,
        (2 * h + 1, 2 * h + 1), lattice.p.provider,
    )  # fmt: skip
    labels, _ = ndimage.label(~any_land)
    rim = np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
    open_water = np.isin(labels, rim[rim > 0])
    if level == lattice.p.levels - 1 and open_water[h, h]:
        return point
    if not open_water.any():
        return None
    _, (iy, ix) = ndimage.distance_transform_edt(  # nearest in metres: cells are
        ~open_water, sampling=(1.0, cos * dlon / dlat), return_indices=True
    )  # dlat x dlon cos(lat)
    lat, lon = lattice.centres(level, np.array([[cx - h + ix[h, h], cy - h + iy[h, h]]]))[0]
    return np.array([lat, float(wrap_lon(lon))])


def _same(p: np.ndarray, q: np.ndarray) -> bool:
    return abs(p[0] - q[0]) < 1e-12 and abs(float(wrap_lon(p[1] - q[1]))) < 1e-12


def ocean_route(
    start: Sequence[float], goal: Sequence[float], params: OceanParams | None = None
) -> OceanRoute:
    """Route between ``start`` and ``goal`` = (lat, lon) [deg] over water.

    An end on land (a quay), or in water cut off from the open sea at the finest
    level, moves to the nearest open water (:func:`_open_water`, within ``port_cells``
    cells of the finest level, normally metres to a few hundred); the route then
    runs exactly from the moved start to the moved goal.

    Returns
    -------
    OceanRoute
        ``status`` "no_path" when no level finds a way (e.g. through a canal the
        land data close).

    Raises
    ------
    InvalidStart, InvalidGoal
        A point that is not a latitude within 85 S-85 N and a longitude in
        [-180, 180], or with no open water near it.
    InvalidQuery
        ``start`` and ``goal`` are the same point (or move onto the same one).
    ParameterError
        The coarse lattice would exceed :data:`MAX_COARSE_CELLS`.
    """
    p = params or OceanParams()
    for name, pt in (("start", start), ("goal", goal)):
        try:
            lat_pt, lon_pt = (float(v) for v in pt)
        except (TypeError, ValueError):
            lat_pt = lon_pt = math.nan
        if not (-85.0 < lat_pt < 85.0 and -180.0 <= lon_pt <= 180.0):
            error = InvalidStart if name == "start" else InvalidGoal
            raise error(f"{name}: expected (lat, lon) [deg] within 85 S-85 N, got {pt!r}")
    a0, b0 = np.array(start, float), np.array(goal, float)
    if _same(a0, b0):
        raise InvalidQuery(f"start and goal are the same point ({a0[0]:g}, {a0[1]:g})")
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
    a, b = _open_water(lattice, a0, "start"), _open_water(lattice, b0, "goal")
    if _same(a, b):
        raise InvalidQuery("start and goal move onto the same water point "
                           f"({a[0]:g}, {a[1]:g})")  # fmt: skip
    planner = _Planner(lattice)
    coarse = planner.window(0, 0, 0, np.ones((ny, nx), dtype=bool))
    path = coarse.search(coarse.own_cell(a), coarse.own_cell(b))
    times = {"coarse": time.perf_counter() - t0}
    if path is None:
        return _failed(p, times, planner.cells)
    try:
        if p.levels > 1:
            pts = planner.refine(coarse, path, a, b, False)
        else:
            pts = lattice.centres(0, path)
    except (_NoPath, _Barrier):
        times["refine"] = time.perf_counter() - t0 - times["coarse"]
        return _failed(p, times, planner.cells)
    # the ends exactly (each shares a cell free of land with the next point)
    pts = np.vstack([a[None, :]] * (not _same(pts[0], a)) + [pts]
                    + [b[None, :]] * (not _same(pts[-1], b)))  # fmt: skip
    times["refine"] = time.perf_counter() - t0 - times["coarse"]
    t1 = time.perf_counter()
    from usvplan.planning._geodesic import geodesic_length, prune_geodesic

    lons = pts[:, 1]  # lattice longitudes may pass 180; the others stay exact
    lons = np.where(np.abs(lons) <= 180.0, lons, np.asarray(wrap_lon(lons)))
    keep, land_legs = prune_geodesic(pts[:, 0], lons, p.spacing, p.provider)
    lat, lon = pts[keep, 0], lons[keep]
    times["prune"] = time.perf_counter() - t1
    offsets = [geodesic_length(np.array([q[0], r[0]]), np.array([q[1], r[1]]))
               for q, r in ((a0, a), (b0, b))]  # fmt: skip
    return OceanRoute(
        "found", lat, lon, geodesic_length(lat, lon), offsets[0], offsets[1],
        tuple(planner.cells), times, tuple(land_legs),
    )  # fmt: skip


def _failed(p: OceanParams, times: dict[str, float], cells: list[int]) -> OceanRoute:
    empty = np.zeros(0)
    return OceanRoute("no_path", empty, empty, math.inf, 0.0, 0.0, tuple(cells), times)
