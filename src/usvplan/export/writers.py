"""Route files: GPX (gpxpy), GeoJSON (RFC 7946) and ArduPilot/QGroundControl missions.

Every writer takes a :class:`~usvplan.export.route.Route` and a path and writes the
whole file or nothing (:mod:`usvplan._atomic`).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_bytes, atomic_write_text
from usvplan.export.legs import LEG_TEXT, NAMESPACE
from usvplan.export.route import Route

__all__ = [
    "antimeridian_parts",
    "legs_statement",
    "write_geojson",
    "write_gpx",
    "write_qgc_mission",
]

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_FRAME_GLOBAL = 0
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
SPEED_CHANGE_TOLERANCE = 0.05
"""A leg's speed is commanded again when it differs from the last by more than 5 %."""


def legs_statement(route: Route) -> str:
    """One sentence: what the legs are, and under which readings the clearance holds.

    >>> import numpy as np
    >>> r = Route(np.zeros((2, 2)), np.zeros(2), np.zeros(2), np.ones(2), 10.0, 2.5, 5.0, "x",
    ...           "rhumb", ("geodesic", "rhumb"), 0.01)
    >>> for part in legs_statement(r).split("; "):
    ...     print(part)
    legs are rhumb lines (loxodromes: constant course, straight on a Mercator chart)
    clearance 2.50 m holds for legs read as geodesic, rhumb (readings within 0.01 m of each other)
    """
    text = f"legs are {LEG_TEXT.get(route.legs, route.legs)}"
    if route.readings:
        readings = ", ".join(route.readings)
        text += (f"; clearance {_metres(route.clearance)} m holds for legs read as {readings} "
                 f"(readings within {route.spread:.2g} m of each other)")  # fmt: skip
    else:
        text += f"; clearance {_metres(route.clearance)} m for the planner's own legs only"
    return text


def _metres(value: float) -> str:
    """Centimetres from a metre up, three figures below (a 4 mm clearance is not 0.00)."""
    return f"{value:.2f}" if value >= 1.0 else f"{value:.3g}"


def _extension(tag: str, text: str, **attributes: str) -> Any:
    import xml.etree.ElementTree as ET

    element = ET.Element(f"{{{NAMESPACE}}}{tag}", attributes)
    element.text = text
    return element


def write_gpx(route: Route, path: str | os.PathLike[str]) -> None:
    """A GPX 1.1 route (``<rte>``) of the waypoints, named after the planner; its
    description and its ``<extensions>`` (``usvplan:legs``, ``usvplan:clearance``
    with the readings it holds for) say what the legs are."""
    import gpxpy.gpx

    gpx = gpxpy.gpx.GPX()
    gpx.creator = "usvplan"
    gpx.nsmap["usvplan"] = NAMESPACE
    rte = gpxpy.gpx.GPXRoute(name=route.planner or "usvplan route")
    rte.description = f"length {route.length:.1f} m; {legs_statement(route)}"
    rte.extensions.append(_extension("legs", route.legs))
    rte.extensions.append(_extension("clearance", f"{route.clearance:.3f}",
                                     readings=" ".join(route.readings)))  # fmt: skip
    for k, (lat, lon) in enumerate(zip(route.lat, route.lon, strict=True)):
        point = gpxpy.gpx.GPXRoutePoint(float(lat), float(lon), name=f"WP{k}")
        rte.points.append(point)
    gpx.routes.append(rte)
    atomic_write_text(path, gpx.to_xml(version="1.1"))


def antimeridian_parts(lat: np.ndarray, lon: np.ndarray) -> list[list[list[float]]]:
    """``[[lon, lat], ...]`` pieces of a polyline, cut where it crosses 180 degrees.

    >>> antimeridian_parts(np.array([0.0, 0.0]), np.array([179.0, -179.0]))
    [[[179.0, 0.0], [180.0, 0.0]], [[-180.0, 0.0], [-179.0, 0.0]]]
    """
    parts, current = [], [[float(lon[0]), float(lat[0])]]
    for k in range(1, len(lat)):
        lon_a, lon_b, lat_a, lat_b = float(lon[k - 1]), float(lon[k]), lat[k - 1], lat[k]
        jump = lon_b - lon_a
        if abs(jump) > 180.0:  # the short way round crosses the antimeridian
            edge = 180.0 if jump < 0 else -180.0
            unwrapped = lon_b + (360.0 if jump < 0 else -360.0)
            t = (edge - lon_a) / (unwrapped - lon_a)
            lat_x = float(lat_a + t * (lat_b - lat_a))
            current.append([edge, lat_x])
            parts.append(current)
            current = [[-edge, lat_x]]
        current.append([lon_b, float(lat_b)])
    parts.append(current)
    return parts


def write_geojson(route: Route, path: str | os.PathLike[str]) -> None:
    """A FeatureCollection with one WGS-84 LineString (MultiLineString across 180°).

    Properties: ``length`` [m], ``planner``, ``clearance`` [m] (exact minimum of the
    legs), ``acceptance_radius`` [m], ``speed`` [m/s] per waypoint, ``legs`` ("rhumb"
    or "geodesic"), ``clearance_readings`` (the leg readings the clearance holds for),
    ``leg_spread`` [m] and ``description``.
    """
    parts = antimeridian_parts(route.lat, route.lon)
    geometry = (
        {"type": "LineString", "coordinates": parts[0]}
        if len(parts) == 1
        else {"type": "MultiLineString", "coordinates": parts}
    )
    feature = {
        "type": "Feature",
        "geometry": geometry,
        "properties": {
            "length": route.length,
            "planner": route.planner,
            "clearance": route.clearance,
            "acceptance_radius": route.acceptance_radius,
            "speed": [float(v) for v in route.speed],
            "legs": route.legs,
            "clearance_readings": list(route.readings),
            "leg_spread": route.spread if np.isfinite(route.spread) else None,
            "description": legs_statement(route),
        },
    }
    doc = {"type": "FeatureCollection", "features": [feature]}
    atomic_write_text(path, json.dumps(doc, indent=1) + "\n")


def write_qgc_mission(route: Route, path: str | os.PathLike[str]) -> None:
    """An ArduPilot / QGroundControl ``QGC WPL 110`` mission, written by pymavlink.

    Item 0 is the home position (the start); then, for each leg, a
    ``DO_CHANGE_SPEED`` (ground speed [m/s]) where the speed changes and a
    ``NAV_WAYPOINT`` with the acceptance radius (param 2) at altitude 0 relative
    to home. The format has no room for text (QGroundControl refuses any other
    line), so what the legs are is written beside it, to ``path + ".legs.json"``.
    """
    from pymavlink import mavutil, mavwp

    loader = mavwp.MAVWPLoader()
    item = mavutil.mavlink.MAVLink_mission_item_message

    def add(command: int, frame: int, p1: float, p2: float, p3: float, lat: float, lon: float):
        seq = loader.count()
        args = (0, 0, seq, frame, command, int(seq == 0), 1, p1, p2, p3, 0.0, lat, lon, 0.0)
        loader.add(item(*args))

    add(MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, 0, 0, 0, route.lat[0], route.lon[0])
    commanded = None
    for k in range(1, len(route.lat)):
        v = float(route.speed[k])
        if commanded is None or abs(v - commanded) > SPEED_CHANGE_TOLERANCE * commanded:
            add(MAV_CMD_DO_CHANGE_SPEED, MAV_FRAME_GLOBAL_RELATIVE_ALT, 1, v, -1, 0.0, 0.0)
            commanded = v
        radius = route.acceptance_radius
        lat, lon = float(route.lat[k]), float(route.lon[k])
        add(MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL_RELATIVE_ALT, 0, radius, 0, lat, lon)
    with tempfile.TemporaryDirectory() as tmp:  # pymavlink writes a named file
        scratch = Path(tmp) / "mission.waypoints"
        loader.save(str(scratch))
        atomic_write_bytes(path, scratch.read_bytes())
    statement = {
        "mission": Path(path).name,
        "legs": "local",
        "description": "the autopilot steers each leg as a straight line in its local frame; "
        + legs_statement(route),
        "clearance": route.clearance,
        "clearance_readings": list(route.readings),
    }
    atomic_write_text(f"{path}.legs.json", json.dumps(statement, indent=1) + "\n")
