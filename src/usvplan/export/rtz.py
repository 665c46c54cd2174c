"""RTZ route exchange files (IEC 61174 Ed. 4, schema version 1.0), as ECDIS read them.

Written (:func:`write_rtz`, with the standard library's ``xml.etree``): ``route
version="1.0"`` in the namespace ``http://www.cirm.org/RTZ/1/0``, its ``routeInfo``
(``routeName``), one ``waypoint`` per waypoint (``id`` from 1, ``name`` WP0, WP1,
..., ``position lat lon``), and on every waypoint but the first the ``leg`` that
arrives at it (RTZ's convention): ``geometryType`` Loxodrome (rhumb) or Orthodrome
(geodesic), ``portsideXTD`` / ``starboardXTD`` [NM] the leg's certified clearance (a
lower bound for the leg under every reading, at least the route's clearance; at most
9.99 NM, the schema's limit); a ``schedule`` of planned speeds [kn]
(``sheduleElement``, the schema's spelling, per waypoint: the speed of the leg into
it); and an ``extensions`` entry
stating the clearance and the leg readings it holds for.

Read (:func:`read_rtz`): versions 1.0 and 1.1 (any ``http://www.cirm.org/RTZ/1/x``
namespace); every element and attribute the schema requires is checked (a route
with ``routeInfo routeName``, ``waypoints`` with two or more ``waypoint`` of
unique ``id``, each with a ``position`` of valid ``lat``/``lon``); leg geometry
types (the ``defaultWaypoint``'s where a leg gives none; Loxodrome where neither
does, as ECDIS assume).
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan.errors import RouteFormatError
from usvplan.export.legs import NAMESPACE
from usvplan.export.route import Route

__all__ = ["GEOMETRY_TYPES", "RTZ_NAMESPACE", "read_rtz", "write_rtz"]

RTZ_NAMESPACE = "http://www.cirm.org/RTZ/1/0"
GEOMETRY_TYPES = {"rhumb": "Loxodrome", "geodesic": "Orthodrome"}
"""RTZ's word for each leg type (and back: :data:`LEG_TYPES_OF`)."""
LEG_TYPES_OF = {v: k for k, v in GEOMETRY_TYPES.items()}
METRES_PER_NM = 1852.0
METRES_PER_KNOT = METRES_PER_NM / 3600.0
MAX_XTD_NM = 9.99
"""The schema's XtdType is below 10 NM."""


def _lon_text(lon: float) -> str:
    """The schema's longitude: -180 <= lon < 180, also once rounded to 9 decimals."""
    text = f"{(float(lon) + 180.0) % 360.0 - 180.0:.9f}"
    return f"{-180.0:.9f}" if float(text) >= 180.0 else text


def _nm(metres: float) -> str:
    # rounded down: a cross-track limit must not exceed the clearance it comes from
    return f"{math.floor(min(max(metres, 0.0) / METRES_PER_NM, MAX_XTD_NM) * 1e5) / 1e5:.5f}"


def write_rtz(route: Route, path: str | os.PathLike[str]) -> None:
    """Write ``route`` as an RTZ 1.0 file (cross-track limits: ``route.leg_clearance``
    per leg, else the route's clearance on every leg)."""
    ET.register_namespace("", RTZ_NAMESPACE)
    ET.register_namespace("usvplan", NAMESPACE)
    q = f"{{{RTZ_NAMESPACE}}}"
    root = ET.Element(q + "route", {"version": "1.0"})
    name = route.planner or "usvplan route"
    ET.SubElement(root, q + "routeInfo", {"routeName": name, "routeAuthor": "usvplan"})
    waypoints = ET.SubElement(root, q + "waypoints")
    n = len(route.lat)
    clear = route.leg_clearance
    if clear is None or len(clear) != n - 1:
        clear = np.full(n - 1, route.clearance)
    geometry = GEOMETRY_TYPES[route.legs]
    for k in range(n):
        wp = ET.SubElement(waypoints, q + "waypoint", {"id": str(k + 1), "name": f"WP{k}"})
        ET.SubElement(wp, q + "position", {"lat": f"{route.lat[k]:.9f}",
                                           "lon": _lon_text(route.lon[k])})  # fmt: skip
        if k:
            xtd = _nm(float(clear[k - 1]))
            ET.SubElement(wp, q + "leg", {"starboardXTD": xtd, "portsideXTD": xtd,
                                          "geometryType": geometry})  # fmt: skip
    schedules = ET.SubElement(root, q + "schedules")
    schedule = ET.SubElement(schedules, q + "schedule", {"id": "1", "name": "planned speed"})
    manual = ET.SubElement(schedule, q + "manual")
    for k in range(n):
        knots = float(route.speed[k]) / METRES_PER_KNOT
        ET.SubElement(manual, q + "sheduleElement", {"waypointId": str(k + 1),
                                                    "speed": f"{knots:.3f}"})  # fmt: skip
    extensions = ET.SubElement(root, q + "extensions")
    ET.SubElement(extensions, f"{{{NAMESPACE}}}certificate", {
        "clearance": f"{route.clearance:.3f}", "readings": " ".join(route.readings),
        "spread": f"{route.spread:.3f}", "legs": route.legs,
    })  # fmt: skip
    ET.indent(root)
    text = ET.tostring(root, encoding="unicode", xml_declaration=False)
    atomic_write_text(path, '<?xml version="1.0" encoding="UTF-8"?>\n' + text + "\n")


def _number(element: ET.Element, key: str, low: float, high: float, where: str) -> float:
    text = element.get(key)
    if text is None:
        raise RouteFormatError(f"{where}: no {key} (required)")
    try:
        value = float(text)
    except ValueError:
        raise RouteFormatError(f"{where}: {key}={text!r} is not a number") from None
    if not (math.isfinite(value) and low <= value <= high):
        raise RouteFormatError(f"{where}: {key}={text} outside [{low:g}, {high:g}]")
    return value


def read_rtz(path: str | os.PathLike[str]) -> dict[str, Any]:
    """``{"lat", "lon", "names", "legs", "speed", "name"}`` of an RTZ 1.0/1.1 file;
    ``legs[k]`` ("rhumb" / "geodesic") is the leg from waypoint ``k`` to ``k + 1``.

    Raises
    ------
    RouteFormatError
        Not RTZ, or an element or attribute the schema requires is missing or bad.
    """
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise RouteFormatError(f"{path}: not a readable XML file ({exc})") from None
    ns = root.tag[1 : root.tag.index("}")] if root.tag.startswith("{") else ""
    if not ns.startswith("http://www.cirm.org/RTZ/1/") or root.tag != f"{{{ns}}}route":
        raise RouteFormatError(f"{path}: not an RTZ route (root {root.tag!r})")
    q = f"{{{ns}}}"
    if root.get("version") is None:
        raise RouteFormatError(f"{path}: route has no version (required)")
    info = root.find(q + "routeInfo")
    if info is None or not info.get("routeName"):
        raise RouteFormatError(f"{path}: no routeInfo with a routeName (required)")
    waypoints = root.find(q + "waypoints")
    items = [] if waypoints is None else waypoints.findall(q + "waypoint")
    if len(items) < 2:
        raise RouteFormatError(f"{path}: fewer than two waypoints (the schema needs two)")
    default = waypoints.find(f"{q}defaultWaypoint/{q}leg")
    default_type = default.get("geometryType") if default is not None else None
    lat, lon, names, types, ids = [], [], [], [], set()
    for k, wp in enumerate(items):
        where = f"{path}: waypoint {k + 1}"
        ident = wp.get("id")
        if ident is None or not ident.isdigit() or ident in ids:
            raise RouteFormatError(f"{where}: id {ident!r} missing, not a number or repeated")
        ids.add(ident)
        pos = wp.find(q + "position")
        if pos is None:
            raise RouteFormatError(f"{where}: no position (required)")
        lat.append(_number(pos, "lat", -90.0, 90.0, where))
        lon.append(_number(pos, "lon", -180.0, 180.0, where))
        names.append(wp.get("name") or f"WP{ident}")
        leg = wp.find(q + "leg")
        kind = (leg.get("geometryType") if leg is not None else None) or default_type
        if kind is not None and kind not in LEG_TYPES_OF:
            raise RouteFormatError(f"{where}: geometryType {kind!r} (Loxodrome or Orthodrome)")
        types.append(LEG_TYPES_OF[kind or "Loxodrome"])
    speed = {}
    for element in root.iter(q + "sheduleElement"):
        if element.get("speed") is not None and element.get("waypointId") is not None:
            speed[element.get("waypointId")] = float(element.get("speed")) * METRES_PER_KNOT
    order = [wp.get("id") for wp in items]
    return {
        "name": info.get("routeName"),
        "lat": np.array(lat),
        "lon": np.array(lon),
        "names": names,
        "legs": types[1:],
        "speed": np.array([speed.get(i, math.nan) for i in order]),
    }
