"""Where a saved map keeps its frame (CRS), and reading it back.

:func:`save_geo_map` writes a map with its :class:`~usvplan.geo.GeoFrame`:

- always a side file ``NAME.geo.json`` (``{"frame": frame.to_dict(), **meta}``);
- in the map file itself where the format can hold it (:data:`EMBEDDERS`): the ROS
  YAML gets a ``geo_frame:`` mapping (map_server ignores unknown keys), a GeoTIFF
  its CRS.

:func:`load_frame` reads it back: the side file first (it names the exact frame),
else what the file embeds (:data:`EMBEDDED_READERS`); ``None`` for a plain map.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_text, check_target
from usvplan.errors import MapFormatError, ParameterError
from usvplan.geo import CrsFrame, GeoFrame, frame_from_dict
from usvplan.maps.grid import GridMap
from usvplan.maps.io import detect_format, save_map

__all__ = [
    "EMBEDDED_READERS",
    "EMBEDDERS",
    "check_geo_map_target",
    "load_frame",
    "map_spec_frame",
    "resolve_geo_endpoints",
    "save_geo_map",
    "sidecar_path",
]


def sidecar_path(path: str | os.PathLike[str]) -> Path:
    """``NAME.geo.json`` beside the map ``NAME.ext``."""
    path = Path(path)
    return path.with_name(path.stem + ".geo.json")


def check_geo_map_target(path: str | os.PathLike[str]) -> None:
    """Refuse, before any work, a map output :func:`save_geo_map` could not write: an
    unknown format, or a map file or its sidecar that may not be written
    (:func:`~usvplan._atomic.check_target`)."""
    detect_format(path)
    for target in (path, sidecar_path(path)):
        check_target(target)


def _embed_ros(path: Path, frame: GeoFrame) -> None:
    import yaml

    doc = yaml.safe_load(path.read_text())
    doc["geo_frame"] = frame.to_dict()
    atomic_write_text(path, yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))


def _read_ros(path: Path) -> GeoFrame | None:
    import yaml

    doc = yaml.safe_load(path.read_text())
    if not isinstance(doc, Mapping) or "geo_frame" not in doc:
        return None
    try:
        return frame_from_dict(doc["geo_frame"])
    except ValueError as exc:
        raise MapFormatError(f"geo_frame: {exc}", path) from None


def _read_geotiff(path: Path) -> GeoFrame | None:
    from usvplan.maps.formats.geotiff import read_geotiff_crs

    crs = read_geotiff_crs(path)
    return None if crs is None else CrsFrame(crs)


EMBEDDERS: dict[str, Callable[[Path, GeoFrame], None]] = {"ros": _embed_ros}
"""Map format name -> writes the frame into a saved file (GeoTIFF: at write time)."""

EMBEDDED_READERS: dict[str, Callable[[Path], GeoFrame | None]] = {
    "ros": _read_ros,
    "geotiff": _read_geotiff,
}
"""Map format name -> reads the frame a file embeds."""


def save_geo_map(
    grid: GridMap, frame: GeoFrame, path: str | os.PathLike[str], **meta: Any
) -> list[Path]:
    """Save ``grid`` (in ``frame``'s coordinates) and its frame; the files written.

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from usvplan.geo import LocalFrame
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> files = save_geo_map(GridMap(np.eye(2, dtype=bool)), LocalFrame(37.8, -122.5),
    ...                      d / "bay.yaml", source="test")
    >>> [p.name for p in files]
    ['bay.yaml', 'bay.geo.json']
    >>> load_frame(d / "bay.yaml")
    LocalFrame(lat0=37.8, lon0=-122.5)
    """
    path = Path(path)
    fmt = detect_format(path)
    side = sidecar_path(path)
    for target in (path, side):
        check_target(target)
    options = {"crs": frame.crs} if "crs" in fmt.write_options() else {}
    save_map(grid, path, **options)
    if fmt.name in EMBEDDERS:
        EMBEDDERS[fmt.name](path, frame)
    atomic_write_text(side, json.dumps({"frame": frame.to_dict(), **meta}, indent=2) + "\n")
    return [path, side]


def load_frame(path: str | os.PathLike[str]) -> GeoFrame | None:
    """The frame of a saved map: its ``.geo.json`` side file, else what it embeds.

    Raises
    ------
    MapFormatError
        A side file or embedded frame that cannot be read.
    """
    path = Path(path)
    side = sidecar_path(path)
    if side.exists():
        try:
            data = json.loads(side.read_text())
            return frame_from_dict(data["frame"], "frame")
        except (ValueError, KeyError, TypeError) as exc:
            raise MapFormatError(f"bad georeference: {exc}", side) from None
    try:
        fmt = detect_format(path)
    except (MapFormatError, ParameterError):
        return None
    reader = EMBEDDED_READERS.get(fmt.name)
    return reader(path) if reader is not None else None


def map_spec_frame(spec: object, base_dir: str | os.PathLike[str]) -> GeoFrame | None:
    """The frame of a scenario's ``map:`` entry (a file path or ``{file: ...}``), if any."""
    if isinstance(spec, Mapping):
        spec = spec.get("file")
    if not isinstance(spec, str | os.PathLike):
        return None
    return load_frame(Path(base_dir) / Path(spec))


def resolve_geo_endpoints(
    data: Mapping[str, Any], base_dir: str | os.PathLike[str] | None
) -> Mapping[str, Any]:
    """``data`` with ``start_geo: [lat, lon, heading_deg]`` / ``goal_geo: [lat, lon]``
    [deg] replaced by ``start`` / ``goal`` in the map's frame [m]; or ``start_geo:
    [lat, lon]`` with ``course_deg: C`` (a compass course, clockwise from true north).

    Raises
    ------
    ScenarioError
        Both ``start`` and ``start_geo`` given, malformed numbers, or a map without
        a georeference.

    Examples
    --------
    >>> resolve_geo_endpoints({"start": [0, 0, 0]}, None)
    {'start': [0, 0, 0]}
    """
    from usvplan.errors import ScenarioError

    if "course_deg" in data and "start_geo" not in data:
        raise ScenarioError("course_deg: a compass course goes with start_geo: [lat, lon]")
    if "start_geo" not in data and "goal_geo" not in data:
        return data
    out = dict(data)
    course = out.pop("course_deg", None)
    frame = None
    for key, size in (("start", 3 if course is None else 2), ("goal", 2)):
        geo_key = f"{key}_geo"
        if geo_key not in out:
            continue
        if key in out:
            raise ScenarioError(f"{geo_key}: give either {key} or {geo_key}, not both")
        value = out.pop(geo_key)
        ok = isinstance(value, list | tuple) and len(value) == size
        numbers = [v for v in value if isinstance(v, int | float) and not isinstance(v, bool)]
        if not ok or len(numbers) != size or not all(map(math.isfinite, numbers)):
            what = "lat, lon, heading_deg" if size == 3 else "lat, lon"
            raise ScenarioError(f"{geo_key}: expected [{what}] in degrees, got {value!r}")
        if not (abs(numbers[0]) <= 90 and abs(numbers[1]) <= 180):
            raise ScenarioError(f"{geo_key}: {value!r} is not a latitude/longitude [deg]")
        if frame is None:
            frame = map_spec_frame(out.get("map"), base_dir if base_dir is not None else ".")
        if frame is None:
            raise ScenarioError(
                f"{geo_key}: the map has no georeference (a .geo.json beside the map file, "
                "a ROS YAML geo_frame or a GeoTIFF CRS)"
            )
        x, y = frame.to_local(np.array([numbers[0]]), np.array([numbers[1]]))
        out[key] = [float(x[0]), float(y[0]), *numbers[2:]]
        if key == "start" and course is not None:
            out[key].append(_course_to_heading_deg(course, frame, numbers[0], numbers[1]))
    return out


def _course_to_heading_deg(course: Any, frame: GeoFrame, lat: float, lon: float) -> float:
    """A compass course [deg, clockwise from true north] at ``(lat, lon)`` -> the
    heading [deg, counter-clockwise from the frame's x axis] (the frame's grid north
    differs from true north by the meridian convergence, taken from the frame)."""
    from usvplan.errors import ScenarioError

    if isinstance(course, bool) or not isinstance(course, int | float) or not math.isfinite(course):
        raise ScenarioError(f"course_deg: expected a compass course in degrees, got {course!r}")
    x, y = frame.to_local(np.array([lat, lat + 1e-4]), np.array([lon, lon]))
    north = math.degrees(math.atan2(float(y[1] - y[0]), float(x[1] - x[0])))
    heading = north - float(course)
    return (heading + 180.0) % 360.0 - 180.0
