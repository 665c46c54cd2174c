"""``usvplan ocean --start-geo LAT,LON --goal-geo LAT,LON``: an ocean route.

Plan a route from --start-geo to --goal-geo (LAT,LON in degrees, within 85 S-85 N, e.g.
-33.85,151.25 or '33 51.0 S, 151 15.0 E') with usvplan.planning.ocean.ocean_route on the
full-resolution coastline of roaring-landmask (no map file: the land data ship with the
package); an end on land moves to the nearest open water, at most --snap (1 nm) away, else
it is refused. The route is checked again on its own samples every 10 m on the point mask,
and every leg was tested against the land polygons exactly when the route was pulled taut (a
leg that meets land is reported); length, land check and timings are printed, and --export
writes the route with the exporters of `usvplan plan --export` (GPX, GeoJSON, QGC WPL 110
mission, by suffix). Exit status: 0 found, 1 no path (said on stderr), 2 bad input.
"""

from __future__ import annotations

import argparse
import dataclasses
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
    from usvplan.cli._geo import add_geo_endpoints

    add_geo_endpoints(p, required=True, snap_default="default 1 nm = 1852 m")
    p.add_argument("--export", type=Path, metavar="FILE",
                   help="write the route: .gpx, .geojson, .rtz (ECDIS), .kml, "
                   ".waypoints/.mission (ArduPilot/QGroundControl)")  # fmt: skip
    from usvplan.cli._geo import speed_arg

    p.add_argument("--export-speed", type=speed_arg, metavar="M/S",
                   help="cruise speed (2 m/s; or 4kn)")  # fmt: skip
    p.add_argument("--export-radius", type=float, metavar="M",
                   help=f"waypoint acceptance radius [m] ({DEFAULT_RADIUS:g})")  # fmt: skip
    from usvplan.cli._geo import length_arg

    p.add_argument("--clearance", type=length_arg, metavar="M",
                   help="report where the route comes nearer land than this ([m], or 0.5nm; "
                   "default 1 nm, offshore): a certified lower bound, leg by leg")  # fmt: skip
    from usvplan.cli._legs import add_leg_options

    add_leg_options(p)  # --legs rhumb|geodesic, --leg-tolerance
    p.add_argument("--coarse-deg", type=float, metavar="DEG", help="coarse cell (0.05 degrees)")
    p.add_argument("--levels", type=int, metavar="N", help="lattice levels (4: down to ~5.5 m)")
    p.add_argument("--provider", choices=("Osm", "Gshhg"), help="coastline (Osm)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _params(args: argparse.Namespace) -> Any:
    from usvplan.params import from_mapping
    from usvplan.planning.ocean import OceanParams

    given = {"coarse_deg": args.coarse_deg, "levels": args.levels, "provider": args.provider,
             "snap_m": args.snap}  # fmt: skip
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
    from usvplan.cli import _compile_notice

    _compile_notice.install()  # a first run compiles the kernels: say so on a terminal
    from usvplan.errors import InvalidQuery

    params = _params(args)  # bad values fail before the coastline loads
    export = None
    if args.export is not None:
        from usvplan.export import check_export_path

        export_params = _export_params(args)
        export = check_export_path(args.export)
    if args.start_geo == args.goal_geo:
        raise InvalidQuery("--start-geo and --goal-geo are the same point")
    from usvplan.planning.ocean import check_ends

    check_ends(args.start_geo, args.goal_geo)  # before the coastline is opened (or built)
    from usvplan.cli._geo import echo_ends

    echo_ends(args)
    from usvplan.maps.coast import _point_mask, land_samples
    from usvplan.maps.landtiles import land_pieces
    from usvplan.marine import NAUTICAL_MILE
    from usvplan.planning.geodesic import shortfalls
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
    t2 = time.perf_counter()
    requested = args.clearance if args.clearance is not None else NAUTICAL_MILE
    bound, short = shortfalls(lat, lon, requested, land_pieces(params.provider))
    clearance = 0.0 if legs else bound
    times["clearance"] = time.perf_counter() - t2
    summary.update(clearance_m=clearance, clearance_requested_m=requested,
                   shortfalls=[dataclasses.asdict(f) for f in short])  # fmt: skip
    if export is not None:
        t2 = time.perf_counter()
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
    from usvplan.cli._geo import describe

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
    clear = s["clearance_m"]
    bound = f">= {clear:.0f} m" if math.isfinite(clear) else "unbounded"
    lines.append(f"  clearance {bound} (a certified lower bound), asked "
                 f"{s['clearance_requested_m']:.0f} m; ocean routes are not yet planned to it: "
                 f"{len(s['shortfalls'])} stretches nearer")  # fmt: skip
    for f in s["shortfalls"]:
        lines.append(f"    {f['clearance']:.0f} m at {describe((f['lat'], f['lon']))}, "
                     f"{f['start'] / 1000:.2f}-{f['end'] / 1000:.2f} km along")  # fmt: skip
    if "export" in s:
        lines.append(f"  exported -> {s['export']}: {s['exported_waypoints']} waypoints, legs "
                     f"{s['legs']}, clearance {bound} under every leg reading "
                     f"({', '.join(s['clearance_readings'])})")  # fmt: skip
    return "\n".join(lines)
