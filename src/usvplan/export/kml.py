"""KML routes (Google Earth), with the standard library's ``xml.etree``.

One ``Document``: a ``Placemark`` whose ``LineString`` follows the declared leg
reading through points at most :data:`DRAW_SPACING` m apart (so a viewer that joins
points in its own way still draws the legs as they are meant), a ``Folder`` of one
``Placemark`` ``Point`` per waypoint (WP0, WP1, ...), and a ``description`` and
``ExtendedData`` stating the legs and the certified clearance. :func:`read_kml`
reads the waypoints back (the line's points when there is no waypoint folder).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan.errors import RouteFormatError
from usvplan.export.route import Route

__all__ = ["DRAW_SPACING", "KML_NAMESPACE", "read_kml", "write_kml"]

KML_NAMESPACE = "http://www.opengis.net/kml/2.2"
DRAW_SPACING = 500.0
"""Longest step [m] of the drawn line along the declared legs."""


def write_kml(route: Route, path: str | os.PathLike[str]) -> None:
    """Write ``route`` as a KML 2.2 document."""
    from usvplan.export.certify import reading_polyline
    from usvplan.export.writers import legs_statement

    ET.register_namespace("", KML_NAMESPACE)
    q = f"{{{KML_NAMESPACE}}}"
    root = ET.Element(q + "kml")
    doc = ET.SubElement(root, q + "Document")
    ET.SubElement(doc, q + "name").text = route.planner or "usvplan route"
    statement = legs_statement(route)
    ET.SubElement(doc, q + "description").text = f"length {route.length:.1f} m; {statement}"
    data = ET.SubElement(doc, q + "ExtendedData")
    for key, value in (("legs", route.legs), ("clearance_m", f"{route.clearance:.3f}"),
                       ("clearance_readings", " ".join(route.readings))):  # fmt: skip
        ET.SubElement(ET.SubElement(data, q + "Data", {"name": key}), q + "value").text = value
    line = ET.SubElement(doc, q + "Placemark")
    ET.SubElement(line, q + "name").text = f"legs ({route.legs})"
    string = ET.SubElement(line, q + "LineString")
    ET.SubElement(string, q + "tessellate").text = "1"
    lat, lon, _ = reading_polyline(route.legs, route.lat, route.lon, DRAW_SPACING)
    lon = (lon + 180.0) % 360.0 - 180.0
    ET.SubElement(string, q + "coordinates").text = " ".join(
        f"{x:.9f},{y:.9f}" for x, y in zip(lon, lat, strict=True)
    )
    folder = ET.SubElement(doc, q + "Folder")
    ET.SubElement(folder, q + "name").text = "waypoints"
    for k, (y, x) in enumerate(zip(route.lat, route.lon, strict=True)):
        mark = ET.SubElement(folder, q + "Placemark")
        ET.SubElement(mark, q + "name").text = f"WP{k}"
        point = ET.SubElement(mark, q + "Point")
        x = (float(x) + 180.0) % 360.0 - 180.0
        ET.SubElement(point, q + "coordinates").text = f"{x:.9f},{float(y):.9f}"
    ET.indent(root)
    text = ET.tostring(root, encoding="unicode")
    atomic_write_text(path, '<?xml version="1.0" encoding="UTF-8"?>\n' + text + "\n")


def _coordinates(text: str | None, where: str) -> np.ndarray:
    try:
        values = [[float(v) for v in item.split(",")[:2]] for item in (text or "").split()]
    except ValueError:
        raise RouteFormatError(f"{where}: coordinates are not numbers") from None
    return np.asarray(values, float).reshape(-1, 2)


def read_kml(path: str | os.PathLike[str]) -> dict[str, Any]:
    """``{"lat", "lon", "names", "legs"}`` of a KML route (waypoint points, or the
    first LineString's points)."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise RouteFormatError(f"{path}: not a readable XML file ({exc})") from None
    q = f"{{{KML_NAMESPACE}}}"
    legs = None
    for data in root.iter(q + "Data"):
        if data.get("name") == "legs":
            legs = (data.findtext(q + "value") or "").strip() or None
    points, names = [], []
    for folder in root.iter(q + "Folder"):
        for mark in folder.iter(q + "Placemark"):
            text = mark.findtext(f"{q}Point/{q}coordinates")
            if text is not None:
                points.append(_coordinates(text, str(path))[0])
                names.append(mark.findtext(q + "name") or f"WP{len(names)}")
    if len(points) < 2:
        text = next((e.text for e in root.iter(q + "coordinates")
                     if len(_coordinates(e.text, str(path))) >= 2), None)  # fmt: skip
        if text is None:
            raise RouteFormatError(f"{path}: no route (two or more points) in the KML")
        points = list(_coordinates(text, str(path)))
        names = [f"WP{k}" for k in range(len(points))]
    xy = np.asarray(points)
    return {"lat": xy[:, 1], "lon": xy[:, 0], "names": names,
            "legs": [legs] * (len(xy) - 1) if legs else None}  # fmt: skip
