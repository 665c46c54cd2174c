"""WGS-84 geodesic legs checked against the full-resolution land mask.

A leg is sampled every ``spacing`` m or closer along its WGS-84 geodesic and every
sample tested on the full-resolution point mask of ``roaring-landmask`` (as
:func:`usvplan.maps.coast.land_samples` checks a route, on its own samples).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["geodesic_length", "leg_is_clear", "leg_samples", "prune_geodesic"]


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


def leg_samples(
    lat1: float, lon1: float, lat2: float, lon2: float, spacing: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(lat, lon)`` [deg] along the geodesic leg, at most ``spacing`` m apart, both
    ends included: exact geodesic points (``pyproj`` ``Geod.fwd``) every 1 km, and
    linear steps in latitude/longitude between them, which stay within a few
    centimetres of the geodesic (its deviation from a chord of 1 km)."""
    geod = _geod()
    az, _, dist = geod.inv(lon1, lat1, lon2, lat2)
    n_exact = max(1, math.ceil(dist / 1000.0))
    d = np.linspace(0.0, dist, n_exact + 1)
    lons, lats, _ = geod.fwd(np.full_like(d, lon1), np.full_like(d, lat1), np.full_like(d, az), d)
    lons = np.unwrap(np.radians(lons))  # no jump where the leg crosses 180 degrees
    per = max(1, math.ceil(dist / n_exact / spacing))
    t = np.arange(per) / per
    lat = (lats[:-1, None] + np.diff(lats)[:, None] * t).ravel()
    lon = np.degrees((lons[:-1, None] + np.diff(lons)[:, None] * t).ravel())
    return np.append(lat, lat2), np.append(lon, lon2)


def leg_is_clear(
    lat1: float, lon1: float, lat2: float, lon2: float, spacing: float, mask: Any
) -> bool:
    """Whether no sample of the geodesic leg (:func:`leg_samples`, every ``spacing``
    m) is on land in ``mask`` (a ``roaring_landmask.RoaringLandmask``)."""
    lat, lon = leg_samples(lat1, lon1, lat2, lon2, spacing)
    lon = (lon + 180.0) % 360.0 - 180.0
    return not bool(np.any(mask.contains_many(lon, lat)))


def prune_geodesic(lat: np.ndarray, lon: np.ndarray, spacing: float = 10.0,
                   provider: str = "Osm") -> np.ndarray:  # fmt: skip
    """Indices of a taut sub-polyline of ``(lat, lon)``: from each kept vertex, the
    farthest later vertex found (doubling, then bisection) whose geodesic leg is clear
    of land every ``50 * spacing`` m, then confirmed every ``spacing`` m (searched
    again with both checks below it when it is not). Where not even the next vertex
    is clear it is kept anyway (the input leg itself touches land)."""
    from usvplan.maps.coast import _point_mask

    mask = _point_mask(provider)
    n = len(lat)

    def check(every: float):
        def clear(i: int, j: int) -> bool:
            args = (float(lat[i]), float(lon[i]), float(lat[j]), float(lon[j]))
            return leg_is_clear(*args, every, mask)

        return clear

    quick, full = check(50.0 * spacing), check(spacing)
    keep = [0]
    i = 0
    while i < n - 1:
        good = _farthest(i, n - 1, quick)
        if good > i + 1 and not full(i, good):  # a sliver of land between the samples
            good = _farthest(i, good - 1, lambda a, b: quick(a, b) and full(a, b))
        keep.append(good)
        i = good
    return np.asarray(keep)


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
