"""``usvplan ocean --start-geo LAT,LON --goal-geo LAT,LON``: an ocean route.

Plan a route from --start-geo to --goal-geo (LAT,LON in degrees, within 85 S-85 N) with
usvplan.planning.ocean.ocean_route on the full-resolution coastline of roaring-landmask (no
map file: the land data ship with the package); an end on land moves to the nearest open
water. The route is checked again on its own samples every 10 m on the point mask, and every
leg was tested against the land polygons exactly when the route was pulled taut (a leg that
meets land is reported); length, land check and timings are printed, and --export writes the
route with the exporters of `usvplan plan --export` (GPX, GeoJSON, QGC WPL 110 mission, by
suffix). Exit status: 0 found, 1 no path (said on stderr), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["HELP", "add_arguments", "run"]

HELP = "plan a route over the oceans between two latitude/longitude points"

DEFAULT_RADIUS = 10.0
"""Waypoint acceptance radius of an exported mission [m] when none is given."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan ocean``."""
    from usvplan.cli._geo import latlon_arg

    p.add_argument("--start-geo", type=latlon_arg, metavar="LAT,LON", required=True,
                   help="start [deg]")  # fmt: skip
    p.add_argument("--goal-geo", type=latlon_arg, metavar="LAT,LON", required=True,
                   help="goal [deg]")  # fmt: skip
    p.add_argument("--export", type=Path, metavar="FILE",
                   help="write the route: .gpx, .geojson, .rtz (ECDIS), .kml, "
                   ".waypoints/.mission (ArduPilot/QGroundControl)")  # fmt: skip
    p.add_argument("--export-speed", type=float, metavar="M/S", help="cruise speed (2 m/s)")
    p.add_argument("--export-radius", type=float, metavar="M",
                   help=f"waypoint acceptance radius [m] ({DEFAULT_RADIUS:g})")  # fmt: skip
    from usvplan.cli._legs import add_leg_options

    add_leg_options(p)  # --legs rhumb|geodesic, --leg-tolerance
    p.add_argument("--coarse-deg", type=float, metavar="DEG", help="coarse cell (0.05 degrees)")
    p.add_argument("--levels", type=int, metavar="N", help="lattice levels (4: down to ~5.5 m)")
    p.add_argument("--provider", choices=("Osm", "Gshhg"), help="coastline (Osm)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _params(args: argparse.Namespace) -> Any:
    from usvplan.params import from_mapping
    from usvplan.planning.ocean import OceanParams

    given = {"coarse_deg": args.coarse_deg, "levels": args.levels, "provider": args.provider}
    return from_mapping(OceanParams, {k: v for k, v in given.items() if v is not None})


def _export_params(args: argparse.Namespace) -> Any:
    from usvplan.cli._legs import with_leg_options
    from usvplan.export import ExportParams
    from usvplan.params import from_mapping

    given = {"speed": args.export_speed, "acceptance_radius": args.export_radius}
    params = from_mapping(
        ExportParams, {k: v for k, v in given.items() if v is not None}, "--export"
    )
    return with_leg_options(params, args)


def export_ocean_route(
    route: Any, out: Path, params: Any, clearance: float, provider: str = "Osm"
) -> Any:
    """Write ``route`` (an :class:`~usvplan.planning.ocean.OceanRoute`) with the
    exporter of ``out``'s suffix; returns the :class:`~usvplan.export.Route` written.

    The waypoints are the route's own (already pulled taut along geodesics and
    checked against land), its legs split until every reading agrees and the
    clearance certified under all of them against ``provider``'s land polygons
    (:func:`usvplan.export.write_route`); every leg at the cruise speed (ocean legs
    are long, their turns few); ``clearance`` [m] the route's own lower bound (the
    certified value replaces it); ``xy`` NaN: an ocean route has no map frame.
    """
    from usvplan.export import Route, write_route
    from usvplan.maps.landtiles import land_pieces

    n = len(route.lat)
    exported = Route(
        xy=np.full((n, 2), np.nan),
        lat=np.asarray(route.lat, float),
        lon=np.asarray(route.lon, float),
        speed=np.full(n, params.speed),
        length=float(route.length),
        clearance=float(clearance),
        acceptance_radius=float(params.acceptance_radius or DEFAULT_RADIUS),
        planner="ocean",
    )
    return write_route(exported, out, land_pieces(provider), params)


def run(args: argparse.Namespace) -> int:
    """Plan, check, print and export the route; return the exit status."""
    from usvplan.errors import InvalidQuery

    params = _params(args)  # bad values fail before the coastline loads
    export = None
    if args.export is not None:
        from usvplan.export import check_export_path

        export_params = _export_params(args)
        export = check_export_path(args.export)
    if args.start_geo == args.goal_geo:
        raise InvalidQuery("--start-geo and --goal-geo are the same point")
    from usvplan.maps.coast import _point_mask, land_samples
    from usvplan.maps.landtiles import land_pieces
    from usvplan.planning._geodesic import clearance_bound
    from usvplan.planning.ocean import ocean_route

    t0 = time.perf_counter()  # the coastline loads once per process: timed apart
    land_pieces(params.provider)
    _point_mask(params.provider).contains(0.0, 0.0)
    loads = time.perf_counter() - t0
    t0 = time.perf_counter()
    route = ocean_route(args.start_geo, args.goal_geo, params)
    times = {"total": time.perf_counter() - t0, **route.times, "load": loads}
    if not route.found:
        sys.stderr.write("usvplan: no path: no way over water between the two points "
                         "(a canal the coastline closes, a lake)\n")  # fmt: skip
        if args.json:
            print(json.dumps({"status": route.status, "times_s": times}))
        return 1
    t1 = time.perf_counter()
    lat, lon = route.lat, route.lon
    samples, count = land_samples(lat, lon, 10.0, params.provider)
    # every leg was tested against the land polygons when the route was pulled taut:
    # those that meet land are the route's own report, not tested again here
    legs = list(route.land_legs)
    times["check"] = time.perf_counter() - t1
    summary = {
        "status": route.status,
        "length_m": route.length,
        "waypoints": [[float(a), float(b)] for a, b in zip(lat, lon, strict=True)],
        "start_offset_m": route.start_offset,
        "goal_offset_m": route.goal_offset,
        "land_samples": samples,
        "samples": count,
        "land_legs": legs,
        "times_s": times,
    }
    if export is not None:
        t2 = time.perf_counter()
        clearance = 0.0 if legs else clearance_bound(lat, lon, land_pieces(params.provider))
        written = export_ocean_route(route, export, export_params, clearance, params.provider)
        times["export"] = time.perf_counter() - t2
        summary.update(export=str(export), clearance_m=written.clearance,
                       clearance_readings=list(written.readings), legs=written.legs,
                       exported_waypoints=len(written.lat))  # fmt: skip
    if args.json:
        print(json.dumps(summary))
    else:
        print(_text(summary))
    return 0


def _text(s: dict[str, Any]) -> str:
    t = s["times_s"]
    land = "no land" if not s["land_samples"] and not s["land_legs"] else "ON LAND"
    lines = [
        f"ocean: found, length {s['length_m'] / 1000:.3f} km, {len(s['waypoints'])} waypoints",
        f"  land check: {land} ({s['land_samples']} of {s['samples']} samples every 10 m on "
        f"land, {len(s['land_legs'])} legs meeting a land polygon)",
        f"  ends moved onto water: start {s['start_offset_m']:.0f} m, goal "
        f"{s['goal_offset_m']:.0f} m",
        f"  time {t['total']:.2f} s (coarse {t.get('coarse', 0):.2f}, refine "
        f"{t.get('refine', 0):.2f}, prune {t.get('prune', 0):.2f}), check {t['check']:.2f} s, "
        f"coastline loads {t['load']:.2f} s",
    ]
    if "export" in s:
        clear = s["clearance_m"]
        bound = f"{clear:.3g} m" if math.isfinite(clear) else "unbounded"
        lines.append(f"  exported -> {s['export']}: {s['exported_waypoints']} waypoints, legs "
                     f"{s['legs']}, clearance {bound} under every leg reading "
                     f"({', '.join(s['clearance_readings'])})")  # fmt: skip
    return "\n".join(lines)
