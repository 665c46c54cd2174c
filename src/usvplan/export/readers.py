"""Route files read back: GPX (gpxpy), RTZ and KML (``xml.etree``), GeoJSON (json),
QGC WPL 110 missions (pymavlink).

:func:`read_route` returns a :class:`RouteFile`: the waypoints in latitude/longitude
and, where the file says, what its legs are (``None`` where it does not).
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from usvplan.errors import RouteFormatError
from usvplan.export.legs import NAMESPACE

__all__ = ["READERS", "RouteFile", "read_route"]


@dataclasses.dataclass(frozen=True)
class RouteFile:
    """Waypoints ``lat``, ``lon`` [deg] of a route file, their ``names``, and
    ``legs`` ("rhumb" / "geodesic" / "local") if the file declares them."""

    path: str
    lat: np.ndarray
    lon: np.ndarray
    names: list[str]
    legs: str | None


def _read_gpx(path: Path) -> dict[str, Any]:
    import gpxpy

    try:
        gpx = gpxpy.parse(path.read_text(encoding="utf-8"))
    except (gpxpy.gpx.GPXException, UnicodeDecodeError, ValueError) as exc:
        raise RouteFormatError(f"{path}: not a readable GPX file ({exc})") from None
    legs = None
    if gpx.routes:
        rte = gpx.routes[0]
        points = rte.points
        for element in rte.extensions:
            if element.tag == f"{{{NAMESPACE}}}legs":
                legs = (element.text or "").strip() or None
    elif gpx.tracks:
        points = [p for t in gpx.tracks for s in t.segments for p in s.points]
    else:
        points = gpx.waypoints
    return {"lat": [p.latitude for p in points], "lon": [p.longitude for p in points],
            "names": [p.name or f"WP{k}" for k, p in enumerate(points)], "legs": legs}  # fmt: skip


def _read_geojson(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        feature = doc["features"][0] if doc.get("type") == "FeatureCollection" else doc
        geometry = feature["geometry"] if feature.get("type") == "Feature" else feature
        kind, coords = geometry["type"], geometry["coordinates"]
        props = feature.get("properties") or {}
    except (ValueError, KeyError, IndexError, TypeError, AttributeError) as exc:
        raise RouteFormatError(f"{path}: not a GeoJSON line ({exc!r})") from None
    if kind == "LineString":
        parts = [coords]
    elif kind == "MultiLineString":
        parts = coords
    else:
        raise RouteFormatError(f"{path}: geometry {kind!r}; a route is a (Multi)LineString")
    points: list[list[float]] = []
    for part in parts:  # pieces cut at 180 degrees: drop the cut points
        part = [list(map(float, c[:2])) for c in part]
        if points and abs(abs(points[-1][0]) - 180.0) < 1e-9 and abs(abs(part[0][0]) - 180) < 1e-9:
            points.pop()
            part = part[1:]
        points.extend(part)
    xy = np.asarray(points, float).reshape(-1, 2)
    legs = props.get("legs") if isinstance(props.get("legs"), str) else None
    return {"lat": xy[:, 1], "lon": xy[:, 0], "names": [f"WP{k}" for k in range(len(xy))],
            "legs": legs}  # fmt: skip


def _read_wpl(path: Path) -> dict[str, Any]:
    from pymavlink import mavwp

    loader = mavwp.MAVWPLoader()
    try:
        loader.load(str(path))
    except (mavwp.MAVWPError, ValueError, IndexError, OSError) as exc:
        raise RouteFormatError(f"{path}: not a QGC WPL 110 mission ({exc})") from None
    nav = [loader.wp(k) for k in range(loader.count()) if loader.wp(k).command == 16]
    return {"lat": [w.x for w in nav], "lon": [w.y for w in nav],
            "names": [f"WP{w.seq}" for w in nav], "legs": "local"}  # fmt: skip


def _read_rtz(path: Path) -> dict[str, Any]:
    from usvplan.export.rtz import read_rtz

    data = read_rtz(path)
    kinds = set(data["legs"])
    return {**data, "legs": kinds.pop() if len(kinds) == 1 else None}


def _read_kml(path: Path) -> dict[str, Any]:
    from usvplan.export.kml import read_kml

    data = read_kml(path)
    return {**data, "legs": data["legs"][0] if data["legs"] else None}


READERS: dict[str, Callable[[Path], dict[str, Any]]] = {
    ".gpx": _read_gpx,
    ".rtz": _read_rtz,
    ".geojson": _read_geojson,
    ".json": _read_geojson,
    ".waypoints": _read_wpl,
    ".mission": _read_wpl,
    ".kml": _read_kml,
}
"""File suffix -> route reader."""


def read_route(path: str | os.PathLike[str]) -> RouteFile:
    """The waypoints of a route file (format from the suffix).

    Raises
    ------
    RouteFormatError
        Unknown suffix, unreadable file, fewer than two waypoints or a position that
        is not a latitude/longitude.
    """
    path = Path(path)
    reader = READERS.get(path.suffix.lower())
    if reader is None:
        raise RouteFormatError(f"{path}: unknown route format {path.suffix or '(none)'!r} "
                               f"(known: {', '.join(READERS)})")  # fmt: skip
    if not path.is_file():
        raise RouteFormatError(f"{path}: no such file")
    data = reader(path)
    lat, lon = np.asarray(data["lat"], float), np.asarray(data["lon"], float)
    if len(lat) < 2:
        raise RouteFormatError(f"{path}: fewer than two waypoints")
    if not (np.all(np.abs(lat) <= 90.0) and np.all(np.abs(lon) <= 180.0)):
        raise RouteFormatError(f"{path}: a waypoint is not a latitude/longitude in degrees")
    return RouteFile(str(path), lat, lon, list(data["names"]), data["legs"])
