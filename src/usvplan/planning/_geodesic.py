"""WGS-84 geodesic legs checked against the full-resolution land mask.

A leg is sampled every ``spacing`` m or closer along its WGS-84 geodesic and every
sample tested on the full-resolution point mask of ``roaring-landmask`` (as
:func:`usvplan.maps.coast.land_samples` checks a route, on its own samples), and
tested exactly against the land polygons (shapely), so a sliver of land between two
samples is found too.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = [
    "chord_clearance_bounds",
    "clearance_bound",
    "geodesic_length",
    "land_chords",
    "leg_is_clear",
    "leg_meets_land",
    "leg_samples",
    "prune_geodesic",
]


def _geod():
    from pyproj import Geod

    return Geod(ellps="WGS84")


def geodesic_length(lat: np.ndarray, lon: np.ndarray) -> float:
    """Length [m] of the polyline of geodesics through ``(lat, lon)`` [deg].

    >>> round(geodesic_length(np.array([0.0, 0.0]), np.array([0.0, 1.0])))
    111319
    """
    if len(lat) < 2:
        return 0.0
    return float(_geod().line_length(np.asarray(lon, float), np.asarray(lat, float)))


def _geodesic_points(
    lat1: float, lon1: float, lat2: float, lon2: float, step: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """Exact geodesic points (``pyproj`` ``Geod.fwd``) at most ``step`` m apart, both
    ends included; longitudes unwrapped (they may pass 180), and the leg's length."""
    geod = _geod()
    az, _, dist = geod.inv(lon1, lat1, lon2, lat2)
    n = max(1, math.ceil(dist / step))
    d = np.linspace(0.0, dist, n + 1)
    lons, lats, _ = geod.fwd(np.full_like(d, lon1), np.full_like(d, lat1), np.full_like(d, az), d)
    return lats, np.degrees(np.unwrap(np.radians(lons))), float(dist)


def leg_meets_land(lat1: float, lon1: float, lat2: float, lon2: float, pieces: Any) -> bool:
    """Whether the geodesic leg meets a land polygon (exactly, by shapely): the leg
    is taken as chords of at most 1 km between exact geodesic points (a chord leaves
    the geodesic by under 2 cm), each tested against the polygon pieces of
    :func:`usvplan.maps.landtiles.land_pieces` with their STRtree
    (:func:`land_chords`)."""
    lat, lon, _ = _geodesic_points(lat1, lon1, lat2, lon2, 1000.0)
    return bool(land_chords(lat, lon, pieces).size)


def _chord_shifts(lat: np.ndarray, lon: np.ndarray):
    """``(shift, chords)`` of the polyline ``(lat, lon)`` [deg] (longitudes unwrapped):
    the chords between consecutive points as shapely lines in (lon, lat), shifted by
    0 and, where a part lies past 180 degrees, by -360 / +360 to meet the data."""
    import shapely

    ends = np.column_stack([lon, lat])
    chords = shapely.linestrings(np.stack([ends[:-1], ends[1:]], axis=1))
    for shift in (0.0, -360.0, 360.0):  # the parts past 180 degrees, shifted back
        if shift and not ((lon + shift >= -180.0) & (lon + shift <= 180.0)).any():
            continue
        offset = np.array([shift, 0.0])
        yield shift, (shapely.transform(chords, lambda c, o=offset: c + o) if shift else chords)


def land_chords(lat: np.ndarray, lon: np.ndarray, pieces: Any) -> np.ndarray:
    """``(2, K)`` indices (chord, polygon piece) of the chords of the polyline
    ``(lat, lon)`` [deg] that meet a land polygon of ``pieces`` (any object with
    ``polygons`` and their STRtree ``polygon_tree``, in lon/lat degrees), by the
    tree's exact ``intersects`` predicate; the test of every leg of the prune."""
    hits = [pieces.polygon_tree.query(moved, predicate="intersects")
            for _, moved in _chord_shifts(lat, lon)]  # fmt: skip
    return np.concatenate(hits, axis=1) if hits else np.zeros((2, 0), dtype=int)


MIN_RADIUS = 6_335_000.0
"""Smallest radius of curvature of the WGS-84 meridian [m] (at the equator): a
distance of ``d`` radians of latitude is at least ``MIN_RADIUS * d`` metres."""


def clearance_bound(lat: np.ndarray, lon: np.ndarray, pieces: Any) -> float:
    """A lower bound [m] on the distance from the polyline of geodesics through
    ``(lat, lon)`` [deg] to the land polygons (``pieces`` of
    :func:`usvplan.maps.landtiles.land_pieces`); 0 where a leg meets land.

    Each leg is taken as chords of at most 1 km (within 2 cm of the geodesic); the
    nearest polygon of each chord is found by the STRtree in degrees, ``d``, and
    counted as ``MIN_RADIUS * radians(d) * cos(|lat| + d)``: in degrees a metre of
    longitude is longest at the highest latitude the nearest point may have.
    """
    best = math.inf
    for k in range(len(lat) - 1):
        la, lo, _ = _geodesic_points(lat[k], lon[k], lat[k + 1], lon[k + 1], 1000.0)
        bounds = chord_clearance_bounds(la, lo, pieces)
        best = min(best, float(bounds.min()) if len(bounds) else math.inf)
    return best


def chord_clearance_bounds(
    lat: np.ndarray, lon: np.ndarray, pieces: Any, exact_below: float = math.inf
) -> np.ndarray:
    """A lower bound [m] per chord of the polyline ``(lat, lon)`` [deg] on its
    distance to the land polygons (see :func:`clearance_bound`; inf with no land).

    With a finite ``exact_below`` [m], runs of :data:`BLOCK` chords are first bounded
    together (:func:`_block_bounds`: one nearest-polygon query for the straight line
    from the run's first point to its last, less the run's largest offset from it);
    only the runs bounded below ``exact_below`` get the per-chord bound. Every bound
    below ``exact_below`` is then the per-chord one, and the others are still lower
    bounds, at least ``exact_below``: a caller that compares bounds only with
    thresholds up to ``exact_below`` decides as with the per-chord bounds everywhere,
    at a fraction of the queries far from land (one in :data:`BLOCK`).

    >>> import shapely, types
    >>> box = np.array([shapely.box(0.0, 0.0, 0.01, 0.01)], dtype=object)
    >>> land = types.SimpleNamespace(polygons=box, polygon_tree=shapely.STRtree(box))
    >>> lat = np.full(301, 0.02); lon = np.linspace(-1.0, 2.0, 301)
    >>> exact = chord_clearance_bounds(lat, lon, land)
    >>> fast = chord_clearance_bounds(lat, lon, land, exact_below=5000.0)
    >>> near = exact < 5000.0
    >>> bool(np.array_equal(fast[near], exact[near])), bool(np.all(fast[~near] >= 5000.0))
    (True, True)
    >>> bool(np.all(fast <= exact))
    True
    """
    n = len(lat) - 1
    if not math.isfinite(exact_below) or n <= BLOCK:
        return _chord_bounds(lat, lon, pieces)
    starts = np.arange(0, n, BLOCK)
    coarse = _block_bounds(lat, lon, pieces, starts)
    best = np.repeat(coarse, np.diff(np.append(starts, n)))
    best = np.maximum(best, exact_below)  # a run's bound says only "at least this"
    for b in np.flatnonzero(coarse < exact_below):
        s, e = int(starts[b]), min(int(starts[b]) + BLOCK, n)
        best[s:e] = _chord_bounds(lat[s : e + 1], lon[s : e + 1], pieces)
    return best


BLOCK = 64
"""Chords bounded together by :func:`chord_clearance_bounds` far from land."""


def _block_bounds(lat: np.ndarray, lon: np.ndarray, pieces: Any, starts: np.ndarray) -> np.ndarray:
    """A lower bound [m] on the distance to land of the chords of each run ``[starts[b],
    starts[b + 1])`` of the polyline: the bound of the straight line from the run's
    first point to its last (in degrees), with ``d - dev`` for its nearest distance
    ``d`` and ``top + d + dev`` for the highest latitude, ``dev`` the largest distance
    [deg] of the run's points from that line (every chord of the run lies within
    ``dev`` of it, the set of points within ``dev`` of a segment being convex)."""
    n = len(lat) - 1
    ends = np.append(starts[1:], n)
    run = np.minimum(np.arange(n + 1) // BLOCK, len(starts) - 1)
    ax, ay, bx, by = lon[starts][run], lat[starts][run], lon[ends][run], lat[ends][run]
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    u = np.clip(((lon - ax) * dx + (lat - ay) * dy) / np.where(length2 > 0, length2, 1.0), 0, 1)
    off = np.hypot(lon - (ax + u * dx), lat - (ay + u * dy))
    dev = np.zeros(len(starts))
    top = np.zeros(len(starts))
    np.maximum.at(dev, run, off)
    np.maximum.at(top, run, np.abs(lat))
    pts = np.sort(np.unique(np.append(starts, n)))
    best = np.full(len(starts), np.inf)
    for _, moved in _chord_shifts(lat[pts], lon[pts]):
        (i, _), d = pieces.polygon_tree.query_nearest(moved, return_distance=True)
        lower = np.maximum(d - dev[i], 0.0)
        cos = np.cos(np.radians(np.minimum(top[i] + d + dev[i], 90.0)))
        np.minimum.at(best, i, MIN_RADIUS * np.radians(lower) * cos)
    return best


def _chord_bounds(lat: np.ndarray, lon: np.ndarray, pieces: Any) -> np.ndarray:
    """:func:`chord_clearance_bounds` of every chord on its own."""
    top = np.maximum(np.abs(lat[:-1]), np.abs(lat[1:]))
    best = np.full(max(len(lat) - 1, 0), np.inf)
    for _, moved in _chord_shifts(lat, lon):
        (i, _), d = pieces.polygon_tree.query_nearest(moved, return_distance=True)
        metres = MIN_RADIUS * np.radians(d) * np.cos(np.radians(np.minimum(top[i] + d, 90.0)))
        np.minimum.at(best, i, metres)
    return best


def leg_samples(
    lat1: float, lon1: float, lat2: float, lon2: float, spacing: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(lat, lon)`` [deg] along the geodesic leg, at most ``spacing`` m apart, both
    ends included: exact geodesic points every 1 km and linear steps in
    latitude/longitude between them (within centimetres of the geodesic)."""
    lats, lons, dist = _geodesic_points(lat1, lon1, lat2, lon2, 1000.0)
    n_exact = len(lats) - 1
    per = max(1, math.ceil(dist / n_exact / spacing))
    t = np.arange(per) / per
    lat = (lats[:-1, None] + np.diff(lats)[:, None] * t).ravel()
    lon = (lons[:-1, None] + np.diff(lons)[:, None] * t).ravel()
    return np.append(lat, lat2), np.append(lon, lons[-1])


def leg_is_clear(
    lat1: float, lon1: float, lat2: float, lon2: float, spacing: float, mask: Any
) -> bool:
    """Whether no sample of the geodesic leg (:func:`leg_samples`, every ``spacing``
    m) is on land in ``mask`` (a ``roaring_landmask.RoaringLandmask``)."""
    lat, lon = leg_samples(lat1, lon1, lat2, lon2, spacing)
    lon = (lon + 180.0) % 360.0 - 180.0
    return not bool(np.any(mask.contains_many(lon, lat)))


def prune_geodesic(lat: np.ndarray, lon: np.ndarray, spacing: float = 10.0,
                   provider: str = "Osm") -> tuple[np.ndarray, list[int]]:  # fmt: skip
    """Indices of a taut sub-polyline of ``(lat, lon)``: from each kept vertex, the
    farthest later vertex found (doubling, then bisection) whose geodesic leg is clear
    of land every ``50 * spacing`` m, then confirmed every ``spacing`` m and exactly
    (:func:`leg_meets_land`), searched again with all checks below it when it is not.
    Where not even the next vertex is clear it is kept anyway (the input leg itself
    touches land); the second result lists those legs (index of their first kept
    vertex)."""
    from usvplan.maps.coast import _point_mask
    from usvplan.maps.landtiles import land_pieces

    mask, pieces = _point_mask(provider), land_pieces(provider)
    n = len(lat)

    def ends(i: int, j: int) -> tuple[float, float, float, float]:
        return float(lat[i]), float(lon[i]), float(lat[j]), float(lon[j])

    def quick(i: int, j: int) -> bool:
        return leg_is_clear(*ends(i, j), 50.0 * spacing, mask)

    def full(i: int, j: int) -> bool:
        return leg_is_clear(*ends(i, j), spacing, mask) and not leg_meets_land(*ends(i, j), pieces)

    keep, forced = [0], []
    i = 0
    while i < n - 1:
        good = _farthest(i, n - 1, quick)
        if good > i + 1 and not full(i, good):  # a sliver of land between the samples
            good = _farthest(i, good - 1, lambda a, b: quick(a, b) and full(a, b))
        if good == i + 1 and not full(i, good):
            forced.append(len(keep) - 1)  # the input's own leg meets land
        keep.append(good)
        i = good
    return np.asarray(keep), forced


def _farthest(i: int, last: int, clear: Callable[[int, int], bool]) -> int:
    """A vertex in ``(i, last]`` as far as doubling then bisection finds with
    ``clear(i, j)`` (``i + 1`` when none is clear)."""
    good, step = i + 1, 1
    while good + step <= last and clear(i, good + step):
        good += step
        step *= 2
    bad = good + step  # the first index found not clear
    if bad > last:
        bad = last
        if bad > good and clear(i, bad):
            return bad
    while bad - good > 1:
        mid = (good + bad) // 2
        if clear(i, mid):
            good = mid
        else:
            bad = mid
    return good
