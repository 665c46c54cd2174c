"""Ocean-route geodesics for other packages: the public face of ``planning._geodesic``.

:func:`clearance_bound` (a lower bound on a route's distance to land, read by
``usvplan ocean``), :func:`geodesic_length` and :func:`prune_geodesic`; the land chords
and per-chord clearance bounds that :mod:`usvplan.export` certifies exported legs with;
the stretches of a route nearer land than asked (:func:`shortfalls`); pyproj and
shapely are imported only when they are called.
"""

from __future__ import annotations

from usvplan.planning._geodesic import _chord_shifts as chord_shifts
from usvplan.planning._geodesic import (
    chord_clearance_bounds,
    clearance_bound,
    geodesic_length,
    land_chords,
    prune_geodesic,
)
from usvplan.planning._ocean_clearance import OceanShortfall, shortfalls

__all__ = [
    "OceanShortfall",
    "chord_clearance_bounds",
    "chord_shifts",
    "clearance_bound",
    "geodesic_length",
    "land_chords",
    "prune_geodesic",
    "shortfalls",
]
