"""Positions on the command line: ``--start-geo``, ``--goal-geo``, ``--snap``, ``--export``.

Shared by ``usvplan plan``, ``usvplan ocean`` and ``usvplan simulate``; the map's frame
comes from :func:`usvplan.maps.georef.load_frame` (its ``.geo.json``, ROS YAML
``geo_frame`` or GeoTIFF CRS). Positions are read by
:func:`usvplan.marine.parse_position` (signed degrees, N/S/E/W, degrees and minutes),
echoed on stderr as understood, and every message about an end names its position.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from usvplan.marine import CABLE, format_position

__all__ = [
    "SNAP_CELLS",
    "add_export_option",
    "add_geo_endpoints",
    "add_positions_to_trace",
    "allow_negative_values",
    "check_track_path",
    "describe",
    "echo_ends",
    "export_path",
    "geo_cell",
    "grid_snap_limit",
    "latlon_arg",
    "length_arg",
    "map_box",
    "plan_frame",
    "snap_grid_ends",
    "speed_arg",
    "where",
    "with_positions",
    "write_gpx_track",
]

SNAP_CELLS = 4
"""A grid end on land moves at most ``max(SNAP_CELLS cells, 1 cable)`` by default:
the shore cell itself and the water cells next to it that the rasteriser blocks
where the shoreline passes, and a position read off a chart to 0.1' (one cable,
185.2 m)."""

# argparse takes a word starting with "-" for an option unless it is a plain negative
# number; positions such as -33.85,151.25 and lengths such as "-1" are values
_NEGATIVE_VALUE = re.compile(r"^-\d+$|^-\d*\.\d+$|^-[\d.]+\s*[,\s°'NSEWnsew]")


def allow_negative_values(p: argparse.ArgumentParser) -> None:
    """Let ``p`` take ``-33.85,151.25`` as an option's value (not as an unknown option)."""
    p._negative_number_matcher = _NEGATIVE_VALUE  # argparse has no public hook


def latlon_arg(text: str) -> tuple[float, float]:
    """Parse a position (:func:`usvplan.marine.parse_position`) into ``(lat, lon)`` [deg]."""
    from usvplan.errors import ParameterError
    from usvplan.marine import parse_position

    try:
        return parse_position(text)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def length_arg(text: str) -> float:
    """Parse a length >= 0 [m] (``50``, ``0.5nm``, ``2cables``; see
    :func:`usvplan.marine.parse_length`)."""
    from usvplan.errors import ParameterError
    from usvplan.marine import parse_length

    try:
        value = parse_length(text)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a length >= 0, got {text!r}")
    return value


def speed_arg(text: str) -> float:
    """Parse a speed [m/s] (``2``, ``4kn``, ``7.2km/h``; see :func:`usvplan.marine.parse_speed`)."""
    from usvplan.errors import ParameterError
    from usvplan.marine import parse_speed

    try:
        return parse_speed(text)
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def describe(latlon: tuple[float, float]) -> str:
    """A position for messages: degrees and minutes, then the decimal degrees.

    >>> describe((-33.85, 151.25))
    "33°51.000'S 151°15.000'E (-33.85, 151.25)"
    """
    return f"{format_position(*latlon)} ({latlon[0]:.6g}, {latlon[1]:.6g})"


def add_geo_endpoints(p: argparse.ArgumentParser, required: bool = False,
                      snap_default: str = "") -> None:  # fmt: skip
    """``--start-geo`` / ``--goal-geo`` (instead of the cell options) and ``--snap``."""
    allow_negative_values(p)
    example = "LAT,LON: -33.85,151.25 or '33 51.0 S, 151 15.0 E'"
    p.add_argument("--start-geo", type=latlon_arg, metavar="LAT,LON", required=required,
                   help=f"start [deg] ({example})")  # fmt: skip
    p.add_argument("--goal-geo", type=latlon_arg, metavar="LAT,LON", required=required,
                   help="goal [deg]")  # fmt: skip
    p.add_argument("--snap", type=length_arg, metavar="M",
                   help="an end on land moves at most this far to water connected to the "
                   f"other end, else is refused ([m], or 0.2nm, 1cable; 0: never moved; "
                   f"{snap_default})")  # fmt: skip


def echo_ends(args: argparse.Namespace) -> None:
    """Say on stderr which positions were understood."""
    for end in ("start", "goal"):
        latlon = getattr(args, f"{end}_geo", None)
        if latlon is not None:
            sys.stderr.write(f"{end}: {describe(latlon)}\n")


def add_export_option(p: argparse.ArgumentParser) -> None:
    """``--export FILE``: the route as GPX, GeoJSON or a QGC WPL 110 mission."""
    p.add_argument(
        "--export",
        type=Path,
        metavar="FILE",
        help="write the route in latitude/longitude: .gpx, .geojson, .waypoints/.mission "
        "(ArduPilot/QGroundControl); needs a geo-referenced map",
    )
    p.add_argument("--export-speed", type=speed_arg, metavar="M/S",
                   help="cruise speed (2 m/s; or 4kn)")  # fmt: skip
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


def map_box(grid: Any, frame: Any) -> tuple[float, float, float, float]:
    """``(south, west, north, east)`` [deg] of the map's rim (``west > east`` across 180)."""
    from usvplan.geo import wrap_lon

    t = np.linspace(0.0, 1.0, 33)
    (x0, y0), w, h = grid.origin, grid.width * grid.resolution, grid.height * grid.resolution
    ex = x0 + np.concatenate([t * w, np.full_like(t, w), (1 - t) * w, np.zeros_like(t)])
    ey = y0 + np.concatenate([np.zeros_like(t), t * h, np.full_like(t, h), (1 - t) * h])
    lat, lon = frame.to_geodetic(ex, ey)
    lon0 = float(frame.to_geodetic(np.array([x0 + w / 2]), np.array([y0 + h / 2]))[1][0])
    rel = np.asarray(wrap_lon(lon - lon0))
    west, east = (float(wrap_lon(lon0 + v)) for v in (rel.min(), rel.max()))
    return float(lat.min()), west, float(lat.max()), east


def _cell_of(grid: Any, frame: Any, latlon: tuple[float, float]) -> tuple[int, int] | None:
    x, y = frame.to_local(np.array([latlon[0]]), np.array([latlon[1]]))
    if not (np.isfinite(x[0]) and np.isfinite(y[0])):
        return None
    cell = grid.world_to_cell(np.array([[x[0], y[0]]]))[0]
    cx, cy = int(cell[0]), int(cell[1])
    return (cx, cy) if 0 <= cx < grid.width and 0 <= cy < grid.height else None


def geo_cell(grid: Any, frame: Any, latlon: tuple[float, float], option: str) -> tuple[int, int]:
    """The cell of ``(lat, lon)`` on ``grid``; outside the map is a ParameterError naming
    the map's box (and the swap, when the swapped numbers are inside it)."""
    from usvplan.errors import ParameterError

    cell = _cell_of(grid, frame, latlon)
    if cell is not None:
        return cell
    south, west, north, east = map_box(grid, frame)
    box = (f"{format_position(south, west, 1)} to {format_position(north, east, 1)}, i.e. "
           f"lat {south:.4f} to {north:.4f}, lon {west:.4f} to {east:.4f}")  # fmt: skip
    message = f"{option}: {describe(latlon)} is outside the map ({box})"
    swapped = (latlon[1], latlon[0])
    if abs(swapped[0]) <= 90 and _cell_of(grid, frame, swapped) is not None:
        message += f"; latitude and longitude swapped? {swapped[0]:g},{swapped[1]:g} is inside"
    raise ParameterError(message)


def grid_snap_limit(grid: Any) -> float:
    """The default ``--snap`` [m] of a grid map: ``max(SNAP_CELLS cells, 1 cable)``."""
    return max(SNAP_CELLS * grid.resolution, CABLE)


def snap_grid_ends(grid: Any, frame: Any, args: argparse.Namespace) -> None:
    """Move ``args.start`` / ``args.goal`` (cells) off land onto water connected to the
    other end, within ``--snap`` (default :func:`grid_snap_limit` for geo ends, 0 for
    cell ends); say on stderr how far and where; refuse an end beyond its limit."""
    from usvplan.errors import InvalidGoal, InvalidStart
    from usvplan.maps.snap import snap_ends

    limits = []
    for end in ("start", "goal"):
        geo = getattr(args, f"{end}_geo", None) is not None
        default = grid_snap_limit(grid) if geo else 0.0
        limits.append(args.snap if args.snap is not None else default)
    snaps = snap_ends(grid, args.start, args.goal, (limits[0], limits[1]))
    for end, snap, limit in zip(("start", "goal"), snaps, limits, strict=True):
        cell = getattr(args, end)
        here = where(grid, frame, cell)
        if snap is None:
            error = InvalidStart if end == "start" else InvalidGoal
            hint = _nearest_hint(grid, frame, cell)
            raise error(f"{end} {here} is on land or a shore cell (blocked), and no water "
                        f"connected to the other end is within --snap {limit:g} m"
                        + hint)  # fmt: skip
        if snap.moved:
            setattr(args, end, snap.cell)
            sys.stderr.write(f"{end}: on land or a shore cell at {here}; moved {snap.distance:.0f}"
                             f" m to water at {where(grid, frame, snap.cell)}\n")  # fmt: skip


def where(grid: Any, frame: Any, cell: tuple[int, int]) -> str:
    """A cell for messages: its centre's position when the map has a frame."""
    if frame is None:
        return f"cell {cell[0]},{cell[1]}"
    xy = grid.cell_to_world(np.array([cell]))[0]
    lat, lon = frame.to_geodetic(np.array([xy[0]]), np.array([xy[1]]))
    return describe((float(lat[0]), float(lon[0])))


def _nearest_hint(grid: Any, frame: Any, cell: tuple[int, int]) -> str:
    from usvplan.maps.snap import nearest_water

    span = float(max(grid.width, grid.height) * grid.resolution)
    near = nearest_water(grid, cell, min(span, 200 * grid.resolution))
    if near is None:
        return ""
    return (f" (the nearest water is {near.distance:.0f} m away at "
            f"{where(grid, frame, near.cell)}; --snap {np.ceil(near.distance):.0f} would move "
            "it there if that water reaches the other end)")  # fmt: skip


def plan_frame(args: argparse.Namespace, export: Path | None) -> Any:
    """The map's frame: required for geo ends and ``--export``, else ``None`` when absent."""
    from usvplan.maps.georef import load_frame

    if export or args.start_geo or args.goal_geo:
        return map_frame(args.map, "--export" if export else "--start-geo/--goal-geo")
    return load_frame(args.map)


def with_positions(data: dict[str, Any], result: Any, grid: Any, frame: Any,
                   args: argparse.Namespace) -> dict[str, Any]:  # fmt: skip
    """``plan --json`` with the ends and the path in latitude/longitude [deg] when the map
    has a frame (``start_geo``, ``goal_geo``: the cells' centres, after any snap;
    ``path_geo``: ``[[lat, lon], ...]``)."""
    if frame is None:
        return data
    out = dict(data)
    for end in ("start", "goal"):
        xy = grid.cell_to_world(np.array([getattr(args, end)]))
        lat, lon = frame.to_geodetic(xy[:, 0], xy[:, 1])
        out[f"{end}_geo"] = [float(lat[0]), float(lon[0])]
    path = np.asarray(result.path, float).reshape(-1, 2)
    lat, lon = frame.to_geodetic(path[:, 0], path[:, 1])
    out["path_geo"] = [[float(a), float(b)] for a, b in zip(lat, lon, strict=True)]
    return out


def export_path(args: argparse.Namespace) -> Path | None:
    """Check ``--export`` before any work starts (suffix known, target writable)."""
    if getattr(args, "export", None) is None:
        return None
    from usvplan.export import check_export_path

    export_params(args)  # bad --export-* values fail before the work, not after it
    return check_export_path(args.export)


def scenario_frame(scenario_path: str | os.PathLike[str], option: str = "--export",
                   required: bool = True) -> Any:  # fmt: skip
    """The frame of a scenario file's map; a ParameterError naming ``option`` when it has
    none (``None`` instead when not ``required``)."""
    from usvplan._yaml import read_yaml_file
    from usvplan.errors import ParameterError
    from usvplan.maps.georef import map_spec_frame

    if required:
        data = read_yaml_file(scenario_path)
        spec = data.get("map") if isinstance(data, dict) else None
    else:  # every run: not a second parse of a large scenario, only up to its map entry
        spec = _top_level_map(Path(scenario_path))
    frame = map_spec_frame(spec, Path(scenario_path).parent)
    if frame is None and required:
        raise ParameterError(
            f"{option}: the map of {scenario_path} has no georeference (a .geo.json beside "
            "the map file, a ROS YAML geo_frame or a GeoTIFF CRS)"
        )
    return frame


def _top_level_map(path: Path) -> Any:
    """The scenario's top-level ``map`` entry when it is a file name or ``{file: NAME}``,
    read from YAML events up to that entry only (``None`` otherwise)."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    depth = 0  # 1: the top-level mapping
    is_key = True  # the next top-level scalar or node is a key
    in_map = False  # inside the top-level map's own {...}
    inner_key, inner_file, want_map = True, False, False
    try:
        with path.open("rb") as f:
            for event in yaml.parse(f, Loader=loader):
                if isinstance(event, yaml.MappingStartEvent | yaml.SequenceStartEvent):
                    depth += 1
                    if depth == 2 and want_map and isinstance(event, yaml.MappingStartEvent):
                        in_map = True
                    continue
                if isinstance(event, yaml.MappingEndEvent | yaml.SequenceEndEvent):
                    depth -= 1
                    inner_key = inner_key or depth == 2  # a nested value inside {...} ended
                    if depth == 1:
                        if in_map:
                            return None  # {...} without a file entry
                        is_key = True  # a nested value ended: a key comes next
                    continue
                if not isinstance(event, yaml.ScalarEvent):
                    continue
                if in_map and depth == 2:
                    if inner_key:
                        inner_file = event.value == "file"
                    elif inner_file:
                        return {"file": event.value}
                    inner_key = not inner_key
                elif depth == 1:
                    if is_key:
                        want_map = event.value == "map"
                    elif want_map:
                        return event.value
                    is_key = not is_key
    except (OSError, yaml.YAMLError):
        return None
    return None


def check_track_path(path: Path) -> Path:
    """``--track``: a .gpx file that can be written (checked before the run)."""
    from usvplan._atomic import check_target
    from usvplan.errors import ParameterError

    if path.suffix.lower() != ".gpx":
        raise ParameterError(f"--track: the driven track is written as GPX; name a .gpx file, "
                             f"got {path}")  # fmt: skip
    return check_target(path)


def add_positions_to_trace(path: Path, frame: Any) -> None:
    """Append ``lat``, ``lon`` [deg] and ``course_deg`` (compass heading, clockwise from
    north) columns to a ``trace.csv`` (``x``, ``y`` [m], ``psi`` [rad] in the map frame).

    The course is the heading in the map's frame turned to north: on a transverse
    Mercator frame grid north and true north differ by the meridian convergence,
    which is taken from the frame (the direction of a short step north)."""
    from usvplan._atomic import atomic_write_text

    text = path.read_text()
    header = text.partition("\n")[0]
    names = header.split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    x, y, psi = (table[:, names.index(k)] for k in ("x", "y", "psi"))
    lat, lon = frame.to_geodetic(x, y)
    north_x, north_y = frame.to_local(lat + 1e-4, lon)
    convergence = np.arctan2(north_y - y, north_x - x)  # grid angle of true north [rad]
    course = np.degrees(convergence - psi) % 360.0
    out = np.column_stack([table, lat, lon, course])
    import io

    buf = io.StringIO()
    buf.write(",".join([*names, "lat", "lon", "course_deg"]) + "\n")
    fmt = ["%.9g"] * len(names) + ["%.8f", "%.8f", "%.3f"]
    np.savetxt(buf, out, delimiter=",", fmt=fmt)
    atomic_write_text(path, buf.getvalue())


def write_gpx_track(path: Path, lat: np.ndarray, lon: np.ndarray, t: np.ndarray,
                    name: str) -> None:  # fmt: skip
    """The driven track as a GPX 1.1 ``<trk>`` (one segment; each point's ``t`` [s]
    from the start of the run in its ``<desc>``: a simulated run has no clock time)."""
    import gpxpy.gpx

    from usvplan._atomic import atomic_write_text

    gpx = gpxpy.gpx.GPX()
    gpx.creator = "usvplan"
    track = gpxpy.gpx.GPXTrack(name=f"{name} (driven)")
    segment = gpxpy.gpx.GPXTrackSegment()
    for a, b, s in zip(lat, lon, t, strict=True):
        point = gpxpy.gpx.GPXTrackPoint(float(a), float(b))
        point.comment = f"t={float(s):.2f}s"
        segment.points.append(point)
    track.segments.append(segment)
    gpx.tracks.append(track)
    atomic_write_text(path, gpx.to_xml(version="1.1"))
