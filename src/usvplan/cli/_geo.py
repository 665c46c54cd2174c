"""Latitude/longitude on the command line: ``--start-geo``, ``--goal-geo``, ``--export``.

Shared by ``usvplan plan`` and ``usvplan simulate``; the map's frame comes from
:func:`usvplan.maps.georef.load_frame` (its ``.geo.json``, ROS YAML ``geo_frame``
or GeoTIFF CRS).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from usvplan.cli._args import split_pair

__all__ = ["add_export_option", "add_geo_endpoints", "export_path", "geo_cell", "latlon_arg"]


def latlon_arg(text: str) -> tuple[float, float]:
    """Parse ``LAT,LON`` [deg] (latitude in [-90, 90], longitude in [-180, 180])."""
    lat, lon = split_pair(text, float, "LAT,LON in degrees")
    if not (math.isfinite(lat) and math.isfinite(lon) and abs(lat) <= 90 and abs(lon) <= 180):
        raise argparse.ArgumentTypeError(f"{text!r} is not a latitude,longitude in degrees")
    return lat, lon


def add_geo_endpoints(p: argparse.ArgumentParser) -> None:
    """``--start-geo`` / ``--goal-geo`` (instead of the cell options)."""
    p.add_argument("--start-geo", type=latlon_arg, metavar="LAT,LON", help="start [deg]")
    p.add_argument("--goal-geo", type=latlon_arg, metavar="LAT,LON", help="goal [deg]")


def add_export_option(p: argparse.ArgumentParser) -> None:
    """``--export FILE``: the route as GPX, GeoJSON or a QGC WPL 110 mission."""
    p.add_argument(
        "--export",
        type=Path,
        metavar="FILE",
        help="write the route in latitude/longitude: .gpx, .geojson, .waypoints/.mission "
        "(ArduPilot/QGroundControl); needs a geo-referenced map",
    )
    p.add_argument("--export-speed", type=float, metavar="M/S", help="cruise speed (2 m/s)")
    p.add_argument("--export-radius", type=float, metavar="M", help="waypoint acceptance [m]")
    p.add_argument("--export-clearance", type=float, metavar="M", help="legs keep this [m]")


def export_params(args: argparse.Namespace) -> Any:
    """The :class:`~usvplan.export.ExportParams` of the ``--export-*`` options."""
    from usvplan.export import ExportParams
    from usvplan.params import from_mapping

    given = {
        "speed": args.export_speed,
        "acceptance_radius": args.export_radius,
        "clearance": args.export_clearance,
    }
    return from_mapping(ExportParams, {k: v for k, v in given.items() if v is not None}, "--export")


def map_frame(map_path: str | os.PathLike[str], option: str) -> Any:
    """The frame of a map file, or a ParameterError naming ``option``."""
    from usvplan.errors import ParameterError
    from usvplan.maps.georef import load_frame

    frame = load_frame(map_path)
    if frame is None:
        raise ParameterError(
            f"{option}: map {map_path} has no georeference (a .geo.json beside it, a ROS YAML "
            "geo_frame or a GeoTIFF CRS; `usvplan coast` and `usvplan chart` write one)"
        )
    return frame


def geo_cell(grid: Any, frame: Any, latlon: tuple[float, float], option: str) -> tuple[int, int]:
    """The cell of ``(lat, lon)`` on ``grid``; outside the map is a ParameterError."""
    from usvplan.errors import ParameterError

    x, y = frame.to_local(np.array([latlon[0]]), np.array([latlon[1]]))
    cell = grid.world_to_cell(np.array([[x[0], y[0]]]))[0]
    cx, cy = int(cell[0]), int(cell[1])
    if not (0 <= cx < grid.width and 0 <= cy < grid.height):
        raise ParameterError(f"{option}: {latlon[0]},{latlon[1]} is outside the map")
    return cx, cy


def export_path(args: argparse.Namespace) -> Path | None:
    """Check ``--export`` before any work starts (suffix known, target writable)."""
    if getattr(args, "export", None) is None:
        return None
    from usvplan.export import check_export_path

    export_params(args)  # bad --export-* values fail before the work, not after it
    return check_export_path(args.export)


def scenario_frame(scenario_path: str | os.PathLike[str], required: bool = True) -> Any:
    """The frame of a scenario file's map, or a ParameterError for ``--export``
    (``None`` when not ``required``)."""
    from usvplan._yaml import read_yaml_file
    from usvplan.errors import ParameterError
    from usvplan.maps.georef import map_spec_frame

    data = read_yaml_file(scenario_path)
    frame = map_spec_frame(data.get("map"), Path(scenario_path).parent)
    if frame is None and required:
        raise ParameterError(
            f"--export: the map of {scenario_path} has no georeference (a .geo.json beside "
            "the map file, a ROS YAML geo_frame or a GeoTIFF CRS)"
        )
    return frame
