"""``usvplan plan --clearance``: a route that stands off the shore, certified, exported.

The rule of the default (``--clearance auto``) and of the mission's acceptance radius
is in docs/positions.md (*Clearance*).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from usvplan.cli import _geo
from usvplan.marine import CABLE

__all__ = ["acceptance_radius", "add_clearance_options", "clearance_obstacles",
           "default_clearance", "plan_standoff"]  # fmt: skip

HARBOUR_EXTENT = 5_000.0
"""A map at most this wide [m] (its diagonal) is a harbour for the default clearance."""

COASTAL_EXTENT = 100_000.0
"""A map at most this wide [m] is coastal; wider ones are offshore."""


def default_clearance(grid: Any, hull_length: float) -> tuple[float, str]:
    """``(clearance [m], the rule used)`` by the map's scale (docs/positions.md):
    3 hull lengths in a harbour, a cable (185.2 m) along a coast, a nautical mile
    offshore."""
    from usvplan.marine import NAUTICAL_MILE

    extent = float(np.hypot(grid.width, grid.height) * grid.resolution)
    if extent <= HARBOUR_EXTENT:
        return 3.0 * hull_length, f"harbour (map {extent / 1000:.1f} km across): 3 hull lengths"
    if extent <= COASTAL_EXTENT:
        return CABLE, f"coastal (map {extent / 1000:.0f} km across): 1 cable"
    return NAUTICAL_MILE, f"offshore (map {extent / 1000:.0f} km across): 1 nautical mile"


def add_clearance_options(p: argparse.ArgumentParser) -> None:
    """``--clearance M|auto`` and ``--hull-length M`` of ``usvplan plan``."""
    p.add_argument("--clearance", metavar="M|auto",
                   help="plan the route to stand this far off the shore (m, or 0.1nm, "
                   "1cable; auto: by the map's scale) with usvplan.planning.standoff instead "
                   "of --planner, certified by exact geometry")  # fmt: skip
    p.add_argument("--hull-length", type=_geo.length_arg, default=5.0, metavar="M",
                   help="vessel length [m] (5): the route never comes nearer the shore than "
                   "half of it; 'auto' clearance in a harbour is 3 of them")  # fmt: skip


def clearance_obstacles(map_path: Any, grid: Any, frame: Any) -> tuple[Any, str]:
    """``(geometry [m] in the map frame, what it is)`` that a route's clearance is
    certified against: the coastline polygons when the map was made from them by
    ``usvplan coast`` (its ``.geo.json`` names the source and box), else ``None``
    (the blocked cells' squares)."""
    import json

    from usvplan.maps.coast import LAND_SOURCES, project_lonlat
    from usvplan.maps.georef import sidecar_path

    side = sidecar_path(map_path)
    if frame is None or not side.is_file():
        return None, "the map's blocked cells"
    meta = json.loads(side.read_text())
    source = next((k for k, v in LAND_SOURCES.items()
                   if v.description == meta.get("source") and v.polygons), None)  # fmt: skip
    box = meta.get("bounds_deg")
    if source is None or not isinstance(box, dict):
        return None, "the map's blocked cells"
    import shapely

    s, w, n, e = (float(box[k]) for k in ("south", "west", "north", "east"))
    pad = 0.05  # degrees beyond the box: land just outside it still counts
    windows = [(w - pad, s - pad, e + pad, n + pad)] if w < e else [
        (w - pad, s - pad, 180.0, n + pad), (-180.0, s - pad, e + pad, n + pad)]  # fmt: skip
    geoms = [g for win in windows for g in LAND_SOURCES[source].polygons(win)]
    rim = shapely.box(*grid.origin, grid.origin[0] + grid.width * grid.resolution,
                      grid.origin[1] + grid.height * grid.resolution).exterior  # fmt: skip
    land = shapely.union_all([*project_lonlat(geoms, frame), rim])
    return land, f"the {source} coastline polygons"


def plan_standoff(grid: Any, frame: Any, args: argparse.Namespace, export: Path | None) -> int:
    """``usvplan plan --clearance``: plan, certify, report, export; the exit status."""
    from usvplan.errors import ParameterError
    from usvplan.planning.standoff import StandoffParams, standoff_route

    if args.clearance == "auto":
        clearance, rule = default_clearance(grid, args.hull_length)
    else:
        clearance, rule = length_arg_checked(args.clearance, "--clearance"), "as asked"
    hull = 0.5 * args.hull_length
    if clearance < hull:
        raise ParameterError(f"--clearance: {clearance:g} m is less than the hull's half length "
                             f"{hull:g} m (--hull-length {args.hull_length:g})")  # fmt: skip
    obstacles, against = clearance_obstacles(args.map, grid, frame)
    params = StandoffParams(clearance=clearance, hull_radius=hull)
    route = standoff_route(grid, args.start, args.goal, params, obstacles)
    lines = [f"standoff: found, length {route.length:.6g} m, {len(route.path)} waypoints",
             f"  clearance {route.clearance:.1f} m certified against {against} (asked "
             f"{clearance:.1f} m: {rule}), nearest at "
             f"{where_xy(frame, route.nearest)}"]  # fmt: skip
    for short in route.shortfalls:
        lines.append(f"  short: {short.clearance:.1f} m of {clearance:.1f} m at "
                     f"{where_xy(frame, short.at)}, from {short.start:.0f} m to "
                     f"{short.end:.0f} m along the route")  # fmt: skip
    if export:
        from dataclasses import replace

        from usvplan.export import export_route

        radius = acceptance_radius(args, route.clearance, hull)
        params_out = replace(_geo.export_params(args), clearance=max(0.0, float(
            np.min(grid.clearance(route.path))) - 1e-6), acceptance_radius=radius)  # fmt: skip
        out = export_route(route.path, grid, frame, export, params_out, "standoff")
        lines.append(f"  exported {len(out.xy)} waypoints -> {export} (acceptance radius "
                     f"{radius:.1f} m)")  # fmt: skip
    if args.json:
        import json

        data = {"status": "found", "planner": "standoff", "length": route.length,
                "path": route.path.tolist(), "clearance_m": route.clearance,
                "clearance_requested_m": clearance, "clearance_rule": rule,
                "certified_against": against,
                "shortfalls": [{"clearance_m": f.clearance, "at": list(f.at), "from_m": f.start,
                                "to_m": f.end} for f in route.shortfalls]}  # fmt: skip
        if frame is not None:
            lat, lon = frame.to_geodetic(route.path[:, 0], route.path[:, 1])
            data["path_geo"] = [[float(a), float(b)] for a, b in zip(lat, lon, strict=True)]
            for f, item in zip(route.shortfalls, data["shortfalls"], strict=True):
                la, lo = frame.to_geodetic(np.array([f.at[0]]), np.array([f.at[1]]))
                item["at_geo"] = [float(la[0]), float(lo[0])]
        print(json.dumps(data))
    else:
        print("\n".join(lines))
    return 0


def length_arg_checked(text: str, option: str) -> float:
    """A length given to ``option`` [m], or a ParameterError naming the option."""
    from usvplan.errors import ParameterError

    try:
        return _geo.length_arg(text)
    except argparse.ArgumentTypeError as exc:
        raise ParameterError(f"{option}: {exc}") from None


def acceptance_radius(args: argparse.Namespace, clearance: float, hull: float) -> float:
    """The mission's waypoint acceptance radius [m]: ``--export-radius``, else the
    vessel's turning radius at cruise speed (``speed**2 / max_lateral_accel``), at
    least 2 m and at most the clearance kept less the hull's half length, so a turn
    begun that far before a corner cuts it by no more than the margin there."""
    if args.export_radius is not None:
        return float(args.export_radius)
    p = _geo.export_params(args)
    turn = p.speed**2 / p.max_lateral_accel
    return float(max(2.0, min(turn, clearance - hull)))


def where_xy(frame: Any, xy: tuple[float, float]) -> str:
    """A world point [m] for messages: its position when there is a frame."""
    if frame is None:
        return f"x {xy[0]:.1f} m, y {xy[1]:.1f} m"
    lat, lon = frame.to_geodetic(np.array([xy[0]]), np.array([xy[1]]))
    return _geo.describe((float(lat[0]), float(lon[0])))
