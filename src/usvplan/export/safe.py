"""Routes made safe under every reading of their legs before they are written.

:func:`safe_route` splits a route's legs until their four readings (geodesic,
rhumb, local straight line, straight in latitude/longitude) lie within
``leg_tolerance`` [m] of each other, and within ``leg_fraction`` of the leg's own
clearance where that is less (a leg 3 m off a pier is cut until its readings agree
to 1.5 m), then certifies the clearance of every reading against the land by exact
geometry (:func:`usvplan.export.certify.certify`). The split points lie on the
geodesic the route was planned and checked on, so the route itself does not move.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from usvplan.export.certify import Certificate, certify
from usvplan.export.legs import reading_points, split_legs
from usvplan.export.route import ExportParams, Route

__all__ = ["safe_route"]

SOURCE_CHORD = 1000.0
"""Chords [m] of a leg's geodesic when its clearance is bounded for the tolerance."""


def _leg_tolerance(land: Any, fraction: float, tolerance_m: float):
    """The split tolerance [m] of a leg: ``fraction`` of its clearance bound (the
    splitter takes the least of it and ``tolerance_m``)."""
    from usvplan.planning.geodesic import chord_clearance_bounds

    exact_below = tolerance_m / fraction if fraction > 0 else math.inf

    def tolerance(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
        lat, lon = reading_points("geodesic", lat1, lon1, lat2, lon2, SOURCE_CHORD)
        # exact where a fraction of the bound could be below the split tolerance
        bounds = chord_clearance_bounds(lat, lon, land, exact_below=exact_below)
        return fraction * float(bounds.min()) if len(bounds) else math.inf

    return tolerance


def safe_route(
    route: Route, land: Any, params: ExportParams | None = None, frame: Any = None
) -> tuple[Route, Certificate]:
    """``route`` with its legs split and its clearance certified under every reading.

    Parameters
    ----------
    route : Route
        Waypoints in latitude/longitude (``xy`` NaN when there is no map frame).
    land : LandPieces or :func:`~usvplan.export.certify.polygon_land` /
        :func:`~usvplan.export.certify.grid_land`
        The land the clearance is measured to.
    params : ExportParams
        ``legs`` (declared), ``leg_tolerance`` [m], ``leg_fraction``.
    frame : GeoFrame, optional
        The map frame, for the new waypoints' ``xy``.

    Returns
    -------
    Route, Certificate
        The route (``clearance`` the least over every reading: 0 when one meets
        land; ``readings`` those it was certified for; ``spread`` the worst
        disagreement of a leg's readings [m]) and the full certificate.

    Examples
    --------
    >>> import shapely
    >>> from usvplan.export.certify import polygon_land
    >>> land = polygon_land([shapely.box(0.0, 50.0, 0.3, 50.05)])  # 21 km of coast
    >>> route = Route(np.full((2, 2), np.nan), np.array([50.051, 50.051]),
    ...               np.array([-0.1, 0.4]), np.ones(2), 36_000.0, 100.0, 10.0, "x")
    >>> safe, cert = safe_route(route, land)
    >>> len(safe.lat) > 2, safe.readings, bool(safe.spread <= 10.0), cert.on_land
    (True, ('geodesic', 'rhumb', 'local', 'latlon'), True, False)
    """
    p = params or ExportParams()
    lat, lon, source, worst = split_legs(
        route.lat,
        route.lon,
        p.leg_tolerance,
        leg_tolerance=_leg_tolerance(land, p.leg_fraction, p.leg_tolerance),
    )
    cert = certify(lat, lon, land)
    if frame is not None:
        x, y = frame.to_local(lat, lon)
        xy = np.column_stack([x, y])
    else:
        xy = np.full((len(lat), 2), np.nan)
    safe = dataclasses.replace(
        route, xy=xy, lat=lat, lon=lon, speed=np.asarray(route.speed)[source],
        clearance=float(cert.clearance), legs=p.legs, readings=cert.readings, spread=worst,
        leg_clearance=np.maximum(cert.leg_clearance(), cert.clearance),
    )  # fmt: skip
    return safe, cert
