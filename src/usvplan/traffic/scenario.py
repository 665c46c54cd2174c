"""Closed-loop scenarios on a real coastline with real vessel traffic.

A *traffic template* is a scenario YAML whose ``map`` and ``obstacles`` are replaced
by where to get them: ``coast: {bounds_deg: [S, W, N, E], resolution: m}`` (the GLOBE
land mask, :func:`usvplan.maps.coast.coast_grid`), ``ais: {file:, min_speed_kn:,
margin:}`` (a MarineCadastre CSV, :mod:`usvplan.traffic.ais`), and the start and goal
as ``start_latlon: [lat, lon, heading_deg]`` and ``goal_latlon: [lat, lon]``. Every other
key is a scenario key (see ``docs/simulation.md``) and passes through unchanged.
:func:`traffic_scenario` returns a scenario dict that :func:`usvplan.simulate` runs.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._yaml import read_yaml_file
from usvplan.errors import ParameterError, ScenarioError
from usvplan.maps.coast import coast_grid
from usvplan.traffic.ais import KNOT, read_marinecadastre, tracks_to_obstacles

__all__ = ["traffic_scenario"]

_TEMPLATE_KEYS = ("coast", "ais", "start_latlon", "goal_latlon")


def _section(template: Mapping[str, Any], key: str, fields: tuple[str, ...]) -> dict[str, Any]:
    value = template.get(key)
    if not isinstance(value, Mapping):
        raise ScenarioError(f"{key}: expected a mapping with {', '.join(fields)}")
    unknown = set(value) - set(fields)
    if unknown:
        raise ScenarioError(f"{key}.{sorted(unknown)[0]}: unknown key")
    return dict(value)


def _latlon(template: Mapping[str, Any], key: str, size: int) -> list[float]:
    value = template.get(key)
    if not isinstance(value, list | tuple) or len(value) != size:
        raise ScenarioError(f"{key}: expected {size} numbers, got {value!r}")
    out = []
    for i, v in enumerate(value):
        if not _finite(v):
            raise ScenarioError(f"{key}[{i}]: expected a finite number, got {_shown(v)}")
        out.append(float(v))
    for i, (name, limit) in enumerate((("latitude", 90.0), ("longitude", 180.0))):
        if abs(out[i]) > limit:
            raise ScenarioError(
                f"{key}[{i}]: {name} must be in [-{limit:g}, {limit:g}], got {out[i]}"
            )
    return out


def _finite(value: Any) -> bool:
    """A real number (not bool) that is finite as a float (a 400-digit int is not)."""
    if isinstance(value, np.generic) and not isinstance(value, np.bool_):
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:12]}...({len(text)} characters)"


def _number(
    section: Mapping[str, Any], key: str, where: str, default: float | None = None
) -> float:
    """``section[key]`` as a finite number >= 0 (``default`` when absent)."""
    value = section.get(key, default)
    if value is None:
        raise ScenarioError(f"{where}.{key}: missing")
    if not _finite(value):
        raise ScenarioError(f"{where}.{key}: expected a finite number, got {_shown(value)}")
    if value < 0:
        raise ScenarioError(f"{where}.{key}: must be >= 0, got {value!r}")
    return float(value)


def traffic_scenario(
    template: str | os.PathLike[str] | Mapping[str, Any],
    ais_file: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Build a scenario dict from a traffic template (a YAML path or a mapping).

    Parameters
    ----------
    template : path or Mapping
        The template; its ``ais.file``, if any, is relative to the YAML file.
    ais_file : path, optional
        The AIS file (overrides ``ais.file``; required where the template has none).

    Returns
    -------
    dict
        A scenario for :func:`usvplan.simulate`: ``map`` is the coast
        :class:`~usvplan.maps.grid.GridMap`, ``obstacles`` the vessels that move
        inside the map (trajectory obstacles, t = 0 at the first AIS report), and
        start and goal in the map's world frame [m].

    Raises
    ------
    ScenarioError
        A missing or malformed template key; start or goal outside the box.
    """
    base = Path(".")
    if not isinstance(template, Mapping):
        base = Path(template).parent
        template = read_yaml_file(template)
        if not isinstance(template, Mapping):
            raise ScenarioError("traffic template: expected a mapping at the top level")
    coast = _section(template, "coast", ("bounds_deg", "resolution"))
    ais = _section(template, "ais", ("file", "min_speed_kn", "margin"))
    start = _latlon(template, "start_latlon", 3)
    goal = _latlon(template, "goal_latlon", 2)
    try:
        grid, frame = coast_grid(coast.get("bounds_deg", ()), _number(coast, "resolution", "coast"))
    except ParameterError as exc:  # "bounds: ..." / "resolution: ..." -> the template's keys
        key, _, reason = str(exc).partition(": ")
        field = {"bounds": "bounds_deg"}.get(key, key)
        raise ScenarioError(f"coast.{field}: {reason}") from None
    if ais_file is None and "file" not in ais:
        raise ScenarioError("ais.file: no AIS file given (template key or ais_file argument)")
    path = Path(ais_file) if ais_file is not None else base / str(ais["file"])
    tracks = read_marinecadastre(path)
    x0, y0 = grid.origin
    extent = (x0, y0, x0 + grid.width * grid.resolution, y0 + grid.height * grid.resolution)
    obstacles = tracks_to_obstacles(
        tracks,
        frame,
        min_speed=_number(ais, "min_speed_kn", "ais", 0.0) * KNOT,
        margin=_number(ais, "margin", "ais", 0.0),
        bounds=extent,
    )
    points = []
    for key, (lat, lon) in (("start_latlon", start[:2]), ("goal_latlon", goal)):
        x, y = (float(v) for v in frame.to_local(np.array(lat), np.array(lon)))
        if not (extent[0] <= x <= extent[2] and extent[1] <= y <= extent[3]):
            raise ScenarioError(f"{key}: ({lat}, {lon}) is outside coast.bounds_deg")
        points.append([x, y])
    scenario = {k: v for k, v in template.items() if k not in _TEMPLATE_KEYS}
    scenario.update(map=grid, start=[*points[0], start[2]], goal=points[1], obstacles=obstacles)
    return scenario
