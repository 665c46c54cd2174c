"""Routes out of usvplan: GPX, GeoJSON, RTZ (ECDIS), KML and ArduPilot/QGroundControl
missions.

:data:`EXPORTERS` maps a file suffix to its writer (one line per format, no
if/elif); :func:`export_route` builds the :class:`~usvplan.export.route.Route` of a
path, splits its legs until every reading of them agrees and certifies its clearance
under all of them (:mod:`usvplan.export.safe`), and writes it;
:func:`write_route` does the last two for a route already in latitude/longitude.
Needs ``usvplan[geo]`` (gpxpy, pymavlink, shapely, pyproj, rasterio).

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from usvplan.geo import LocalFrame
>>> from usvplan.maps.grid import GridMap
>>> grid = GridMap(np.zeros((20, 20), dtype=bool), resolution=10.0)
>>> path = np.array([[5.0, 5.0], [100.0, 5.0], [195.0, 5.0], [195.0, 195.0]])
>>> out = pathlib.Path(tempfile.mkdtemp()) / "route.waypoints"
>>> route = export_route(path, grid, LocalFrame(37.8, -122.5), out, planner="astar")
>>> len(route.xy), round(route.length, 1), out.read_text().splitlines()[0]
(3, 380.0, 'QGC WPL 110')
>>> route.legs, route.readings
('rhumb', ('geodesic', 'rhumb', 'local', 'latlon'))
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from usvplan.errors import ParameterError
from usvplan.export.kml import write_kml
from usvplan.export.route import ExportParams, Route, build_route
from usvplan.export.rtz import write_rtz
from usvplan.export.writers import write_geojson, write_gpx, write_qgc_mission
from usvplan.geo import GeoFrame
from usvplan.maps.grid import GridMap

__all__ = [
    "EXPORTERS",
    "ExportParams",
    "Route",
    "build_route",
    "check_export_path",
    "export_route",
    "write_route",
]

EXPORTERS: dict[str, Callable[[Route, str | os.PathLike[str]], None]] = {
    ".gpx": write_gpx,
    ".geojson": write_geojson,
    ".rtz": write_rtz,  # IEC 61174 route exchange, schema 1.0 (ECDIS)
    ".kml": write_kml,  # Google Earth
    ".waypoints": write_qgc_mission,  # Mission Planner / QGroundControl "QGC WPL 110"
    ".mission": write_qgc_mission,
}
"""File suffix -> route writer."""


def check_export_path(path: str | os.PathLike[str]) -> Path:
    """``path`` if its suffix names a route format, else :class:`ParameterError`."""
    from usvplan._atomic import check_target

    suffix = Path(path).suffix.lower()
    if suffix not in EXPORTERS:
        raise ParameterError(
            f"--export: unknown route format {suffix or '(none)'!r} (known: {', '.join(EXPORTERS)})"
        )
    return check_target(path)


def export_route(
    path: np.ndarray,
    grid: GridMap,
    frame: GeoFrame,
    out: str | os.PathLike[str],
    params: ExportParams | None = None,
    planner: str = "",
) -> Route:
    """Build the route of ``path``, make it safe under every reading of its legs
    against the map's blocked cells, and write it to ``out`` (format from the suffix)."""
    from usvplan.export.certify import grid_land

    check_export_path(out)
    route = build_route(path, grid, frame, params, planner)
    return write_route(route, out, grid_land(grid, frame), params, frame)


def write_route(
    route: Route,
    out: str | os.PathLike[str],
    land: object,
    params: ExportParams | None = None,
    frame: GeoFrame | None = None,
) -> Route:
    """Split ``route``'s legs and certify its clearance against ``land`` under every
    reading (:func:`usvplan.export.safe.safe_route`), write it to ``out``; returns
    the route written."""
    from usvplan.export.safe import safe_route

    check_export_path(out)
    safe, _ = safe_route(route, land, params, frame)
    EXPORTERS[Path(out).suffix.lower()](safe, out)
    return safe
