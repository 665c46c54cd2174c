"""What joins two waypoints: the four readings of a route leg, and legs split until
they agree.

A route file carries its waypoints; what joins them is up to the receiver. The
readings of a leg from ``(lat1, lon1)`` to ``(lat2, lon2)`` [deg] on WGS-84:

``geodesic``
    the shortest path on the ellipsoid (an orthodrome; ``pyproj.Geod``);
``rhumb``
    the loxodrome, constant course: a straight line on a Mercator chart, as chart
    plotters and ECDIS draw route legs by default (straight in pyproj's ellipsoidal
    Mercator, which is exactly the ellipsoid's loxodrome);
``local``
    a straight line in the flat frame tangent to the ellipsoid at the leg's start
    (east/north of the local level frame, an orthographic projection there: the
    frame an autopilot's navigation filter steers in; a leg whose far end lies
    beyond that frame's horizon, over a quarter of the globe away, is read in the
    start's azimuthal equidistant frame instead);
``latlon``
    a straight line in latitude and longitude (plotting tools, simple autopilot code;
    ArduPilot's north/east offsets scaled by a fixed cosine are the same line).

:func:`spread` measures how far the readings of one leg are apart (the largest
Hausdorff distance between any two, in metres), and :func:`split_legs` cuts legs
in half along a source reading until every leg's readings lie within a tolerance of
each other, so that whichever the receiver chooses it steers the same route.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from usvplan.errors import ParameterError

__all__ = [
    "LEG_TEXT",
    "LEG_TYPES",
    "MAX_ROUTE_POINTS",
    "NAMESPACE",
    "READINGS",
    "geodesic_midpoint",
    "reading_points",
    "split_legs",
    "spread",
]

READINGS = ("geodesic", "rhumb", "local", "latlon")
"""Every reading of a leg that the export certifies."""

LEG_TYPES = ("rhumb", "geodesic")
"""What an export may declare its legs to be (``--legs``)."""

LEG_TEXT = {
    "rhumb": "rhumb lines (loxodromes: constant course, straight on a Mercator chart)",
    "geodesic": "geodesics (great circles of the WGS-84 ellipsoid)",
}
"""How a file says what its legs are."""

NAMESPACE = "urn:usvplan:route:1"
"""XML namespace of usvplan's statements in GPX, RTZ and KML extensions."""

MAX_ROUTE_POINTS = 200_000
"""Most waypoints after splitting (a 20 000 km route at 10 m agreement needs a few
thousand): beyond it the tolerance is too fine for the route's length."""

MIN_TOLERANCE = 0.01
"""Smallest agreement asked of a leg's readings [m] (a leg touching land would
otherwise be cut for ever)."""

MAX_SPREAD_LEG = 500_000.0
"""Legs longer than this [m] are split without measuring their spread (the local
tangent frame of a leg that long is no frame an autopilot would steer in)."""


@functools.lru_cache(maxsize=1)
def _geod():
    from pyproj import Geod

    return Geod(ellps="WGS84")


@functools.lru_cache(maxsize=256)
def _proj(definition: str):
    from pyproj import Proj

    return Proj(definition)


def _geodesic(lat1: float, lon1: float, lat2: float, lon2: float, t: np.ndarray):
    geod = _geod()
    az, _, dist = geod.inv(lon1, lat1, lon2, lat2)
    n = len(t)
    lon, lat, _ = geod.fwd(np.full(n, lon1), np.full(n, lat1), np.full(n, az), t * dist)
    return np.asarray(lat), np.asarray(lon)


def _straight_in(
    definition: str, lat1: float, lon1: float, lat2: float, lon2: float, t: np.ndarray
):
    proj = _proj(definition)
    x, y = proj(np.array([lon1, lon2]), np.array([lat1, lat2]))
    lon, lat = proj(x[0] + t * (x[1] - x[0]), y[0] + t * (y[1] - y[0]), inverse=True)
    return np.asarray(lat), np.asarray(lon)


def _rhumb(lat1: float, lon1: float, lat2: float, lon2: float, t: np.ndarray):
    # Mercator centred on the start, so a leg across 180 degrees stays one line
    return _straight_in(f"+proj=merc +ellps=WGS84 +lon_0={lon1!r}", lat1, lon1, lat2, lon2, t)


def _local(lat1: float, lon1: float, lat2: float, lon2: float, t: np.ndarray):
    definition = f"+proj=ortho +ellps=WGS84 +lat_0={lat1!r} +lon_0={lon1!r}"
    with np.errstate(invalid="ignore"):  # a far end past the horizon is inf: below
        lat, lon = _straight_in(definition, lat1, lon1, lat2, lon2, t)
    if np.all(np.isfinite(lat)) and np.all(np.isfinite(lon)):
        return lat, lon
    # The far end lies beyond the tangent plane's horizon (a leg of some 10 000 km, as an
    # ocean planner's raw route may hold): the orthographic frame has no point for it.
    # The straight line of the start's azimuthal equidistant frame is the same frame's
    # east/north near the start and reaches every point but the antipode.
    definition = f"+proj=aeqd +ellps=WGS84 +lat_0={lat1!r} +lon_0={lon1!r}"
    return _straight_in(definition, lat1, lon1, lat2, lon2, t)


def _latlon(lat1: float, lon1: float, lat2: float, lon2: float, t: np.ndarray):
    return lat1 + t * (lat2 - lat1), lon1 + t * (lon2 - lon1)


_READING_FUNCTIONS: dict[str, Callable[..., tuple[np.ndarray, np.ndarray]]] = {
    "geodesic": _geodesic,
    "rhumb": _rhumb,
    "local": _local,
    "latlon": _latlon,
}


def _unwrap_pair(lon1: float, lon2: float) -> float:
    """``lon2`` moved by whole turns to within 180 degrees of ``lon1`` (the short way)."""
    return lon1 + (lon2 - lon1 + 180.0) % 360.0 - 180.0


def reading_points(
    reading: str, lat1: float, lon1: float, lat2: float, lon2: float, spacing: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(lat, lon)`` [deg] along one reading of the leg, both ends included, at most
    about ``spacing`` m apart; longitudes continue from ``lon1`` (they may pass 180).

    >>> lat, lon = reading_points("rhumb", 60.0, 0.0, 60.0, 10.0, 100_000.0)
    >>> bool(np.allclose(lat, 60.0)), round(float(lon[-1]), 9)  # a parallel is a rhumb line
    (True, 10.0)
    >>> lat, _ = reading_points("geodesic", 60.0, 0.0, 60.0, 10.0, 100_000.0)
    >>> round(float(lat.max()), 2)  # the great circle bows towards the pole
    60.09
    """
    if reading not in _READING_FUNCTIONS:
        raise ParameterError(f"leg reading {reading!r}: expected one of {', '.join(READINGS)}")
    lat1, lon1, lat2, lon2 = float(lat1), float(lon1), float(lat2), float(lon2)
    lon2 = _unwrap_pair(lon1, lon2)
    dist = float(_geod().inv(lon1, lat1, lon2, lat2)[2])
    # a rhumb line's points are even in Mercator, not in metres: closer where cos(lat) is larger
    stretch = 1.0
    if reading == "rhumb":
        c1, c2 = math.cos(math.radians(lat1)), math.cos(math.radians(lat2))
        stretch = max(c1, c2) / max(min(c1, c2), 1e-6)
    n = max(1, math.ceil(dist * stretch / spacing))
    t = np.linspace(0.0, 1.0, n + 1)
    lat, lon = _READING_FUNCTIONS[reading](lat1, lon1, lat2, lon2, t)
    lon = np.asarray(lon, float)
    lon = lon1 + (lon - lon1 + 180.0) % 360.0 - 180.0  # continue from lon1 across 180
    lat, lon = np.asarray(lat, float), lon
    if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
        raise ParameterError(
            f"leg ({lat1:.6f}, {lon1:.6f}) -> ({lat2:.6f}, {lon2:.6f}): no {reading} line "
            "between these points (antipodal ends?)"
        )
    lat[[0, -1]], lon[[0, -1]] = (lat1, lat2), (lon1, lon2)  # the waypoints exactly
    return lat, lon


def geodesic_midpoint(lat1: float, lon1: float, lat2: float, lon2: float) -> tuple[float, float]:
    """The point halfway along the geodesic [deg].

    >>> geodesic_midpoint(0.0, 0.0, 0.0, 10.0)
    (0.0, 5.0)
    """
    lat, lon = _geodesic(lat1, lon1, lat2, _unwrap_pair(lon1, lon2), np.array([0.5]))
    return round(float(lat[0]), 12), round(float((lon[0] + 180.0) % 360.0 - 180.0), 12)


def spread(lat1: float, lon1: float, lat2: float, lon2: float, samples: int = 32) -> float:
    """The largest Hausdorff distance [m] between any two readings of the leg.

    Measured in an azimuthal equidistant frame at the leg's geodesic midpoint
    (distances from it exact; a leg of 100 km is distorted by under 1e-4 of the
    spread), from ``samples`` points of each reading to the other's polyline (the
    readings bow smoothly apart: 32 points find the widest gap to 1 %).

    >>> spread(0.0, 0.0, 0.0, 1.0) < 1e-6  # along the equator all four agree
    True
    >>> round(spread(50.0, -10.0, 50.0, -9.0))  # 71 km along 50 N: the great circle bows 120 m
    120
    """
    import shapely

    length = float(_geod().inv(lon1, lat1, lon2, lat2)[2])
    if length == 0.0:
        return 0.0
    mid_lat, mid_lon = geodesic_midpoint(lat1, lon1, lat2, lon2)
    proj = _proj(f"+proj=aeqd +ellps=WGS84 +lat_0={mid_lat!r} +lon_0={mid_lon!r}")
    lines = []
    for reading in READINGS:
        lat, lon = reading_points(reading, lat1, lon1, lat2, lon2, length / samples)
        x, y = proj(lon, lat)
        lines.append(shapely.LineString(np.column_stack([x, y])))
    worst = 0.0
    for i in range(len(lines)):
        for j in range(i + 1, len(lines)):
            worst = max(worst, float(shapely.hausdorff_distance(lines[i], lines[j])))
    return worst


def _check_work(lat: np.ndarray, lon: np.ndarray, tolerance: float) -> None:
    """Refuse before any work a tolerance that needs more than MAX_ROUTE_POINTS: the
    spread of a piece of length ``l`` grows as ``l**2``, so a leg of length ``L``
    whose pieces of ``l`` (at its start, middle and end) spread up to ``s`` needs
    about ``L / l * sqrt(s / tol)`` waypoints."""
    geod, need = _geod(), 0.0
    for k in range(1, len(lat)):
        az, _, length = geod.inv(lon[k - 1], lat[k - 1], lon[k], lat[k])
        piece = min(length, 100_000.0)
        if piece <= 0.0:
            continue
        dev = 0.0
        for at in {0.0, 0.5 * (length - piece), length - piece}:
            lon_a, lat_a, az_a = geod.fwd(lon[k - 1], lat[k - 1], az, at)
            lon_b, lat_b, _ = geod.fwd(lon_a, lat_a, az_a, piece)
            dev = max(dev, spread(lat_a, lon_a, lat_b, lon_b, samples=16))
        need += length / piece * math.sqrt(dev / max(tolerance, MIN_TOLERANCE))
    if need > MAX_ROUTE_POINTS:
        raise ParameterError(
            f"leg tolerance {tolerance:g} m: about {need:.0f} waypoints, more than "
            f"MAX_ROUTE_POINTS = {MAX_ROUTE_POINTS}; ask for a coarser tolerance"
        )


def _geodesic_pieces(leg: tuple[float, float, float, float], n: int) -> list[tuple]:
    """``leg`` cut into ``n`` equal pieces along its geodesic (on it exactly)."""
    lat1, lon1, lat2, lon2 = leg
    lat, lon = _geodesic(lat1, lon1, lat2, _unwrap_pair(lon1, lon2), np.linspace(0, 1, n + 1))
    lon = (np.asarray(lon) + 180.0) % 360.0 - 180.0
    lat, lon = [float(v) for v in lat], [float(v) for v in lon]
    lat[0], lon[0], lat[-1], lon[-1] = lat1, lon1, lat2, lon2
    return [(lat[i], lon[i], lat[i + 1], lon[i + 1]) for i in range(n)]


def split_legs(
    lat: np.ndarray,
    lon: np.ndarray,
    tolerance: float = 10.0,
    *,
    leg_tolerance: Callable[[float, float, float, float], float] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Waypoints with every long leg cut along its geodesic until its readings agree.

    A leg is kept when :func:`spread` is at most its tolerance: ``tolerance`` [m], or
    ``leg_tolerance(lat1, lon1, lat2, lon2)`` (e.g. a fraction of the leg's clearance;
    never below :data:`MIN_TOLERANCE`) if less; else it is cut into
    ``ceil(1.2 sqrt(spread / tolerance))`` equal pieces (a spread grows as the square
    of the length) on the geodesic the route was planned and checked on, and each is
    judged again. Legs over :data:`MAX_SPREAD_LEG` are cut without measuring.

    Returns
    -------
    lat, lon : ndarray
        The waypoints [deg], the given ones included.
    source : ndarray of int
        For each waypoint, the index of the given waypoint its leg into it came from
        (0 for the first).
    worst : float
        The largest spread [m] of the returned legs.

    Raises
    ------
    ParameterError
        More than :data:`MAX_ROUTE_POINTS` waypoints would be needed.

    Examples
    --------
    >>> lat, lon, source, worst = split_legs(np.array([50.0, 50.0]), np.array([-10.0, -5.0]))
    >>> len(lat), bool(worst <= 10.0), source[:3].tolist()
    (22, True, [0, 1, 1])
    """
    lat, lon = np.asarray(lat, float), np.asarray(lon, float)
    if lat.shape != lon.shape or lat.ndim != 1 or len(lat) < 1:
        raise ParameterError(f"route: expected matching (N,) lat/lon, got {lat.shape}, {lon.shape}")
    _check_work(lat, lon, tolerance)
    out_lat, out_lon, source = [float(lat[0])], [float(lon[0])], [0]
    worst = 0.0
    for k in range(1, len(lat)):
        stack = [(float(lat[k - 1]), float(lon[k - 1]), float(lat[k]), float(lon[k]))]
        while stack:  # depth first, first piece first: the points come out in order
            leg = stack.pop()
            length = float(_geod().inv(leg[1], leg[0], leg[3], leg[2])[2])
            if length > MAX_SPREAD_LEG:
                stack.extend(reversed(_geodesic_pieces(leg, math.ceil(length / MAX_SPREAD_LEG))))
                continue
            tol = tolerance if leg_tolerance is None else min(tolerance, leg_tolerance(*leg))
            tol = max(tol, MIN_TOLERANCE)
            dev = spread(*leg)
            if dev > tol and length >= 2 * MIN_TOLERANCE:
                n = max(2, math.ceil(1.2 * math.sqrt(dev / tol)))
                stack.extend(reversed(_geodesic_pieces(leg, n)))
                continue
            worst = max(worst, dev)
            out_lat.append(leg[2])
            out_lon.append(leg[3])
            source.append(k)
            if len(out_lat) > MAX_ROUTE_POINTS:
                raise ParameterError(
                    f"leg tolerance {tolerance:g} m: more than MAX_ROUTE_POINTS = "
                    f"{MAX_ROUTE_POINTS} waypoints; ask for a coarser tolerance"
                )
    return np.array(out_lat), np.array(out_lon), np.array(source), worst
