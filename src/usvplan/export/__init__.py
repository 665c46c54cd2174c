"""Routes out of usvplan: GPX, GeoJSON and ArduPilot/QGroundControl missions.

:data:`EXPORTERS` maps a file suffix to its writer (one line per format, no
if/elif); :func:`export_route` builds the :class:`~usvplan.export.route.Route` of a
path and writes it. Needs ``usvplan[geo]`` (gpxpy, pymavlink, shapely, pyproj).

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
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from usvplan.errors import ParameterError
from usvplan.export.route import ExportParams, Route, build_route
from usvplan.export.writers import write_geojson, write_gpx, write_qgc_mission
from usvplan.geo import GeoFrame
from usvplan.maps.grid import GridMap

__all__ = ["EXPORTERS", "ExportParams", "Route", "build_route", "check_export_path", "export_route"]

EXPORTERS: dict[str, Callable[[Route, str | os.PathLike[str]], None]] = {
    ".gpx": write_gpx,
    ".geojson": write_geojson,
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
    """Build the route of ``path`` and write it to ``out`` (format from the suffix)."""
    check_export_path(out)
    route = build_route(path, grid, frame, params, planner)
    EXPORTERS[Path(out).suffix.lower()](route, out)
    return route
