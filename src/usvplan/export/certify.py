"""A route's clearance from land under every reading of its legs, by exact geometry.

The land is a set of polygons in longitude/latitude [deg] with an STRtree
(:class:`~usvplan.maps.landtiles.LandPieces`: the OSM or GSHHG pieces the ocean
route's prune tests its legs against, or :func:`polygon_land` of a chart's land,
or :func:`grid_land` of a geo-referenced grid's blocked cells). Each reading of each
leg (:mod:`usvplan.export.legs`) is taken as chords between its own points at most
``spacing`` m apart (a chord of 250 m leaves its curve by about a millimetre), and

- **on land**: the chords that meet a polygon are found by the same test as the
  prune's (:func:`usvplan.planning._geodesic.land_chords`), and their length on
  land measured on the ellipsoid (``pyproj.Geod.geometry_length`` of the shapely
  intersection);
- **clearance**: a lower bound per chord from the STRtree's nearest polygon in
  degrees (:func:`~usvplan.planning._geodesic.chord_clearance_bounds`), then, chord
  by chord from the lowest bound while a bound is below the best distance found,
  the exact distance in an azimuthal equidistant frame at the chord (the polygons
  near it clipped, cut into 50 m edges and projected): the least distance of the
  reading to land [m] and where it is.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from usvplan.errors import ParameterError
from usvplan.export.legs import READINGS, _geod, _proj, reading_points

__all__ = [
    "Certificate",
    "ReadingCheck",
    "certify",
    "grid_land",
    "polygon_land",
    "reading_polyline",
]

DEFAULT_SPACING = 250.0
"""Chords of a reading are at most this long [m]."""

EDGE_DEG = 0.0005
"""Polygon edges are cut into pieces of at most this [deg] (~50 m) before they are
projected, so a long straight edge in degrees stays straight enough in metres."""

EXACT_BELOW = 20_000.0
"""Chord bounds [m] are computed chord by chord below this and by runs of chords above
(:func:`~usvplan.planning._geodesic.chord_clearance_bounds`): above the RTZ's largest
cross-track limit (9.99 NM), so every figure written is the same either way."""

METRES_PER_RADIAN_MAX = 6_400_000.0
"""No displacement of ``d`` radians in (lon, lat) is longer than this times ``d`` [m]
(the largest radius of curvature of WGS-84 is 6 399 594 m, at the poles)."""


@dataclasses.dataclass(frozen=True)
class ReadingCheck:
    """One reading of a route against land.

    ``clearance`` [m]: least distance of the legs to land (0 when a leg meets land);
    ``near`` (lat, lon) [deg]: the point of the route where it is least;
    ``land_m`` [m]: length of the legs on land; ``land_at`` (lat, lon) of the first
    place a leg meets land (``None`` when none does); ``land_legs``: indices of
    the legs (their first waypoint) that meet land; ``leg_bounds`` [m]: per leg, a
    lower bound on its clearance (0 for a leg on land; the least of them is at most
    ``clearance``).
    """

    reading: str
    clearance: float
    near: tuple[float, float] | None
    land_m: float
    land_at: tuple[float, float] | None
    land_legs: tuple[int, ...]
    leg_bounds: np.ndarray | None = None

    @property
    def on_land(self) -> bool:
        return bool(self.land_legs)


@dataclasses.dataclass(frozen=True)
class Certificate:
    """Every reading's check; ``clearance`` [m] holds for all of them."""

    checks: dict[str, ReadingCheck]

    @property
    def clearance(self) -> float:
        return min(c.clearance for c in self.checks.values())

    @property
    def on_land(self) -> bool:
        return any(c.on_land for c in self.checks.values())

    @property
    def readings(self) -> tuple[str, ...]:
        return tuple(self.checks)

    def leg_clearance(self) -> np.ndarray:
        """Per leg, a lower bound [m] on its clearance under every reading (the RTZ
        cross-track limits)."""
        return np.min([c.leg_bounds for c in self.checks.values()], axis=0)


class _Land:
    """Polygons in (lon, lat) degrees and their STRtree (the fields the prune reads)."""

    def __init__(self, polygons: Sequence[Any]):
        import shapely

        self.polygons = np.asarray(list(polygons), dtype=object)
        self.polygon_tree = shapely.STRtree(self.polygons)


def polygon_land(polygons: Iterable[Any]) -> Any:
    """Land of shapely polygons in WGS-84 (lon, lat) degrees, ready for :func:`certify`.

    >>> import shapely
    >>> land = polygon_land([shapely.box(0.0, 0.0, 0.01, 0.01)])
    >>> len(land.polygons)
    1
    """
    import shapely

    parts = [p for g in polygons for p in shapely.get_parts(np.asarray([g], dtype=object))]
    return _Land([p for p in parts if p.geom_type == "Polygon" and not p.is_empty])


def grid_land(grid: Any, frame: Any, margin_cells: int = 10) -> Any:
    """The blocked cells of a geo-referenced grid as land polygons in (lon, lat).

    The blocked squares are merged into polygons (``rasterio.features.shapes``), their
    edges cut at a fifth of a cell and projected through ``frame`` (so a long edge
    bends as the map's straight edge does on the ellipsoid); the outside of the map
    (a band ``margin_cells`` wide) is land too, as it is for the planners.
    """
    import shapely
    from affine import Affine
    from rasterio import features

    occ = np.ascontiguousarray(grid.occupancy, dtype=np.uint8)
    r, (x0, y0) = float(grid.resolution), grid.origin
    transform = Affine(r, 0.0, x0, 0.0, r, y0)  # row 0 is the bottom row (y up)
    shapes = features.shapes(occ, occ.astype(bool), transform=transform)
    geoms = [shapely.geometry.shape(g) for g, v in shapes if v]
    w, h, m = grid.width * r, grid.height * r, margin_cells * r
    outside = shapely.box(x0 - m, y0 - m, x0 + w + m, y0 + h + m).difference(
        shapely.box(x0, y0, x0 + w, y0 + h)
    )
    geoms.append(outside)
    dense = shapely.segmentize(np.asarray(geoms, dtype=object), 0.2 * r)

    def to_lonlat(xy: np.ndarray) -> np.ndarray:
        lat, lon = frame.to_geodetic(xy[:, 0], xy[:, 1])
        return np.column_stack([lon, lat])

    return polygon_land(shapely.transform(dense, to_lonlat))


def reading_polyline(
    reading: str, lat: np.ndarray, lon: np.ndarray, spacing: float = DEFAULT_SPACING
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(lat, lon, leg)`` of the route's points along ``reading``, every ``spacing``
    m or closer, longitudes continuous (they may pass 180); ``leg[i]`` is the leg of
    the chord from point ``i`` to ``i + 1``."""
    lats, lons, legs = [np.array([float(lat[0])])], [np.array([float(lon[0])])], []
    start = float(lon[0])
    for k in range(len(lat) - 1):
        la, lo = reading_points(reading, lat[k], start, lat[k + 1], lon[k + 1], spacing)
        lats.append(la[1:])
        lons.append(lo[1:])
        legs.append(np.full(len(la) - 1, k))
        start = float(lo[-1])
    leg = np.concatenate(legs) if legs else np.zeros(0, dtype=int)
    return np.concatenate(lats), np.concatenate(lons), leg


def _wrap(lon: float) -> float:
    return (lon + 180.0) % 360.0 - 180.0


def _on_land(lat: np.ndarray, lon: np.ndarray, leg: np.ndarray, land: Any):
    """(metres on land, first place, legs) of the chords that meet land: the chords
    are found by the prune's own test, then cut by the polygons they meet."""
    import shapely

    from usvplan.planning.geodesic import chord_shifts as _chord_shifts
    from usvplan.planning.geodesic import land_chords

    hits = land_chords(lat, lon, land)
    if not hits.size:
        return 0.0, None, ()
    metres, first = 0.0, (math.inf, None)
    chords = np.unique(hits[0])
    for shift, moved in _chord_shifts(lat, lon):
        for c in chords:
            polygons = land.polygons[hits[1][hits[0] == c]]
            inter = shapely.intersection(moved[c], shapely.union_all(polygons))
            if inter.is_empty:
                continue
            metres += float(_geod().geometry_length(inter))
            if c < first[0]:
                x, y = shapely.get_coordinates(inter)[0]
                first = (c, (float(y), _wrap(float(x) - shift)))
    legs = tuple(int(k) for k in np.unique(leg[chords]))
    return metres, first[1], legs


def _chord_distance(lat: np.ndarray, lon: np.ndarray, land: Any, cap: float):
    """Exact distance [m] from the chord ``(lat, lon)`` (2 points) to land polygons
    within ``cap`` m of it, and the chord's nearest point; ``(inf, None)`` if none."""
    import shapely

    top = float(np.abs(lat).max())
    radius = math.degrees(cap / 6_335_000.0)
    for _ in range(2):  # a metre of longitude is shortest at the highest latitude reached
        cos = math.cos(math.radians(min(top + radius, 89.9)))
        radius = math.degrees(cap / (6_335_000.0 * cos))
    radius = min(radius, 180.0)
    mid_lat, mid_lon = float(lat.mean()), float(lon.mean())
    proj = _proj(f"+proj=aeqd +ellps=WGS84 +lat_0={mid_lat!r} +lon_0={mid_lon!r}")
    cx, cy = proj(lon, lat)
    chord = shapely.LineString(np.column_stack([cx, cy]))
    best, near = math.inf, None
    for shift in (0.0, -360.0, 360.0):
        west, east = float(lon.min()) + shift - radius, float(lon.max()) + shift + radius
        if shift and (east < -180.0 or west > 180.0):
            continue
        box = (west, float(lat.min()) - radius, east, float(lat.max()) + radius)
        found = land.polygon_tree.query(shapely.box(*box))
        if not found.size:
            continue
        clipped = shapely.clip_by_rect(land.polygons[found], *box)
        clipped = shapely.segmentize(clipped[~shapely.is_empty(clipped)], EDGE_DEG)

        def to_xy(c: np.ndarray, s: float = shift) -> np.ndarray:
            x, y = proj(c[:, 0] - s, c[:, 1])
            return np.column_stack([x, y])

        near_land = shapely.union_all(shapely.transform(clipped, to_xy))
        d = float(chord.distance(near_land))
        if d < best:
            best = d
            px, py = shapely.get_coordinates(shapely.shortest_line(chord, near_land))[0]
            lo, la = proj(px, py, inverse=True)
            near = (float(la), _wrap(float(lo)))
    return best, near


def _clearance(lat: np.ndarray, lon: np.ndarray, land: Any):
    """(least distance [m], nearest route point) of the polyline to land."""
    from usvplan.planning.geodesic import chord_clearance_bounds

    # looser bounds far from land only mean more exact distances in the loop below
    bounds = chord_clearance_bounds(lat, lon, land, exact_below=EXACT_BELOW)
    order = np.argsort(bounds, kind="stable")
    best, near = math.inf, None
    for i in order:
        if not bounds[i] < best:
            break  # every other chord is at least as far
        seg_lat, seg_lon = lat[i : i + 2], lon[i : i + 2]
        # the nearest polygon in degrees bounds the exact distance from above
        _, deg = land.polygon_tree.query_nearest(
            _chord_geom(seg_lat, seg_lon), return_distance=True
        )
        cap = min(best, METRES_PER_RADIAN_MAX * math.radians(float(deg.min())) + 1.0)
        d, p = _chord_distance(seg_lat, seg_lon, land, cap)
        if d < best:
            best, near = d, p
    return best, near


def _chord_geom(lat: np.ndarray, lon: np.ndarray) -> Any:
    import shapely

    west = (float(lon[0]) + 180.0) % 360.0 - 180.0  # a chord past 180 is looked up wrapped
    return shapely.LineString([(west, lat[0]), (west + float(lon[1] - lon[0]), lat[1])])


def certify(
    lat: np.ndarray,
    lon: np.ndarray,
    land: Any,
    readings: Sequence[str] = READINGS,
    spacing: float = DEFAULT_SPACING,
) -> Certificate:
    """Check the route ``(lat, lon)`` [deg] against ``land`` under each reading.

    Parameters
    ----------
    lat, lon : ndarray
        The waypoints [deg].
    land : LandPieces or the result of :func:`polygon_land` / :func:`grid_land`
        Polygons in (lon, lat) with their STRtree.
    readings : sequence of str
        Which readings (:data:`usvplan.export.legs.READINGS`).
    spacing : float
        Longest chord [m].

    Examples
    --------
    >>> import shapely
    >>> headland = polygon_land([shapely.box(0.0, 0.0, 0.01, 0.01)])  # ~1.1 km square
    >>> cert = certify(np.array([0.02, 0.02]), np.array([-0.01, 0.02]), headland)
    >>> round(cert.clearance), cert.on_land  # 0.01 deg of latitude north of it
    (1106, False)
    >>> cut = certify(np.array([0.005, 0.005]), np.array([-0.01, 0.02]), headland)
    >>> cut.on_land, round(cut.checks["geodesic"].land_m)  # straight across its 1.1 km
    (True, 1113)
    """
    lat, lon = np.asarray(lat, float), np.asarray(lon, float)
    if lat.shape != lon.shape or lat.ndim != 1 or len(lat) < 2:
        raise ParameterError(f"route: expected two or more waypoints, got {lat.shape}")
    from usvplan.planning.geodesic import chord_clearance_bounds

    if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
        raise ParameterError("route: a waypoint is not a finite latitude/longitude")
    checks = {}
    for reading in readings:
        la, lo, leg = reading_polyline(reading, lat, lon, spacing)
        metres, first, legs = _on_land(la, lo, leg, land)
        bounds = np.full(len(lat) - 1, np.inf)
        np.minimum.at(bounds, leg, chord_clearance_bounds(la, lo, land, EXACT_BELOW))
        if legs:
            bounds[list(legs)] = 0.0
            checks[reading] = ReadingCheck(reading, 0.0, first, metres, first, legs, bounds)
            continue
        clearance, near = _clearance(la, lo, land)
        checks[reading] = ReadingCheck(reading, clearance, near, 0.0, None, (), bounds)
    return Certificate(checks)
