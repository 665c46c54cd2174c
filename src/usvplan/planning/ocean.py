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

A run cut into pieces is joined exactly: a piece starts where the previous one
ended (every point of the refinement is in a cell free of land), and only the cut
points move, by at most one parent cell. Before any search, an end on land (a port's
quay), or in water cut off at the finest level, moves to the nearest *open* water of
the finest level; the route runs exactly between the moved ends and reports how far
they moved (``start_offset``, ``goal_offset``). The lattice's cells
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

from usvplan.errors import InvalidGoal, InvalidQuery, InvalidStart, ParameterError
from usvplan.geo import wrap_lon
from usvplan.marine import NAUTICAL_MILE, format_position
from usvplan.params import Params, param
from usvplan.planning._ocean_refine import (
    _Barrier,
    _Lattice,
    _NoPath,
    _open_water,
    _Planner,
)

__all__ = [
    "MAX_COARSE_CELLS",
    "MAX_WINDOW_CELLS",
    "OceanParams",
    "OceanRoute",
    "check_ends",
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
        high=300,
        doc="half-width [cells of each level] of the window in which an end looks for "
        "open water, then 3 times it, level by level upwards (at most 1801**2 cells)",
    )
    provider: str = param("Osm", choices=("Osm", "Gshhg"), doc="roaring-landmask coastline")
    snap_m: float = param(
        NAUTICAL_MILE,
        unit="m",
        low=0.0,
        high=1e7,
        doc="an end on land moves at most this far onto open water, else it is refused "
        "(default 1 nautical mile: port positions are listed to the minute of arc)",
    )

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


def _same(p: np.ndarray, q: np.ndarray) -> bool:
    return abs(p[0] - q[0]) < 1e-12 and abs(float(wrap_lon(p[1] - q[1]))) < 1e-12


def check_ends(start: Sequence[float], goal: Sequence[float]) -> None:
    """Refuse an end that is not a latitude within 85 S-85 N and a longitude in
    [-180, 180] [deg] (:class:`InvalidStart`, :class:`InvalidGoal`): before any land
    data are read.

    >>> check_ends((51.05, 1.45), (86.0, 0.0))
    Traceback (most recent call last):
    ...
    usvplan.errors.InvalidGoal: goal: expected (lat, lon) [deg] within 85 S-85 N, got (86.0, 0.0)
    """
    for name, pt in (("start", start), ("goal", goal)):
        try:
            lat_pt, lon_pt = (float(v) for v in pt)
        except (TypeError, ValueError):
            lat_pt = lon_pt = math.nan
        if not (-85.0 < lat_pt < 85.0 and -180.0 <= lon_pt <= 180.0):
            error = InvalidStart if name == "start" else InvalidGoal
            raise error(f"{name}: expected (lat, lon) [deg] within 85 S-85 N, got {pt!r}")


def ocean_route(
    start: Sequence[float], goal: Sequence[float], params: OceanParams | None = None
) -> OceanRoute:
    """Route between ``start`` and ``goal`` = (lat, lon) [deg] over water.

    An end on land (a quay), or in water cut off from the open sea at the finest
    level, moves to the nearest open water (:func:`_open_water`, within ``port_cells``
    cells of the finest level, normally metres to a few hundred); the route then
    runs exactly from the moved start to the moved goal. An end farther than
    ``snap_m`` from that water is refused (a city inland is not a port).

    Returns
    -------
    OceanRoute
        ``status`` "no_path" when no level finds a way (e.g. through a canal the
        land data close).

    Raises
    ------
    InvalidStart, InvalidGoal
        A point that is not a latitude within 85 S-85 N and a longitude in
        [-180, 180], or with no open water near it, or farther than ``snap_m``
        from it (the message gives the distance and the place).
    InvalidQuery
        ``start`` and ``goal`` are the same point (or move onto the same one).
    ParameterError
        The coarse lattice would exceed :data:`MAX_COARSE_CELLS`.
    """
    p = params or OceanParams()
    check_ends(start, goal)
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
    from usvplan.planning._geodesic import geodesic_length, prune_geodesic

    offsets = [geodesic_length(np.array([q[0], r[0]]), np.array([q[1], r[1]]))
               for q, r in ((a0, a), (b0, b))]  # fmt: skip
    for name, given, moved, offset in (("start", a0, a, offsets[0]), ("goal", b0, b, offsets[1])):
        if offset > p.snap_m:
            error = InvalidStart if name == "start" else InvalidGoal
            raise error(
                f"{name}: {format_position(*given)} ({given[0]:g}, {given[1]:g}) is on land; "
                f"the nearest open water is {offset / 1000:.3g} km away at "
                f"{format_position(*moved)}, beyond snap_m = {p.snap_m:g} m (--snap)"
            )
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
    lons = pts[:, 1]  # lattice longitudes may pass 180; the others stay exact
    lons = np.where(np.abs(lons) <= 180.0, lons, np.asarray(wrap_lon(lons)))
    keep, land_legs = prune_geodesic(pts[:, 0], lons, p.spacing, p.provider)
    lat, lon = pts[keep, 0], lons[keep]
    times["prune"] = time.perf_counter() - t1
    return OceanRoute(
        status="found",
        lat=lat,
        lon=lon,
        length=geodesic_length(lat, lon),
        start_offset=offsets[0],
        goal_offset=offsets[1],
        cells=tuple(planner.cells),
        times=times,
        land_legs=tuple(land_legs),
    )


def _failed(p: OceanParams, times: dict[str, float], cells: list[int]) -> OceanRoute:
    empty = np.zeros(0)
    return OceanRoute("no_path", empty, empty, math.inf, 0.0, 0.0, tuple(cells), times)
