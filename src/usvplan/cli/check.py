"""``usvplan check ROUTE --map MAP``: is a route file clear of land, however it is read?

Read a route (GPX, RTZ, GeoJSON, KML, QGC WPL 110 .waypoints/.mission, by suffix) and
judge it against land under each reading of its legs: as geodesics, as rhumb lines
(straight on a Mercator chart, as chart plotters and ECDIS draw them), as straight
lines in a local flat frame at each leg (as an autopilot steers) and as straight
lines in latitude/longitude (plotting tools). For each reading: the least clearance
[m] and where (lat/lon), or the metres on land, where the first crossing is and
which legs cross. MAP is `osm` or `gshhg` (the full-resolution coastline polygons of
roaring-landmask that `usvplan ocean` plans on; the first load takes 10-40 s), a
vector chart or land-polygon file (.geojson, .gpkg, .shp, S-57 .000; land as in
`usvplan chart`) or a geo-referenced grid map (any map usvplan reads with a frame,
as `usvplan coast` writes: its blocked cells are the land). Exit status: 0 clear under
every reading checked, 1 on land under one or more, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

__all__ = ["HELP", "add_arguments", "land_of", "run"]

HELP = "judge a route file against the coastline under every reading of its legs"

CHART_SUFFIXES = (".geojson", ".json", ".gpkg", ".shp", ".000", ".fgb")
"""MAP files read as vector land polygons (the rest as grid maps)."""

PROVIDERS = {"osm": "Osm", "gshhg": "Gshhg"}


def _readings(text: str) -> tuple[str, ...]:
    from usvplan.export.legs import READINGS

    names = tuple(t.strip() for t in text.split(",") if t.strip())
    bad = [n for n in names if n not in READINGS]
    if bad or not names:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected readings from {', '.join(READINGS)} (comma-separated)"
        )
    return names


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan check``."""
    from usvplan.export.legs import READINGS

    p.add_argument("route", type=Path, help="route file: .gpx .rtz .geojson .kml .waypoints")
    p.add_argument("--map", required=True, metavar="MAP",
                   help="osm, gshhg, a chart (.geojson .gpkg .shp .000), a geo map")  # fmt: skip
    p.add_argument("--readings", type=_readings, default=READINGS, metavar="R,R",
                   help=f"leg readings to judge ({','.join(READINGS)})")  # fmt: skip
    p.add_argument("--spacing", type=float, default=250.0, metavar="M",
                   help="longest chord of a reading [m] (250)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print one JSON object")


def land_of(spec: str) -> Any:
    """The land polygons of MAP (see the module's help)."""
    from usvplan.errors import ParameterError

    if spec.lower() in PROVIDERS:
        from usvplan.maps.landtiles import land_pieces

        return land_pieces(PROVIDERS[spec.lower()])
    path = Path(spec)
    if not path.is_file():
        raise ParameterError(f"--map: {spec} is neither osm, gshhg nor a file")
    from usvplan.export.certify import grid_land, polygon_land

    if path.suffix.lower() in CHART_SUFFIXES:
        from usvplan.maps.chart import read_chart

        return polygon_land(read_chart(path).land)
    from usvplan.cli._geo import map_frame
    from usvplan.maps.io import load_map

    grid = load_map(path)
    return grid_land(grid, map_frame(path, "--map"))


def _place(point: Any) -> str | None:
    if point is None:
        return None
    lat, lon = point
    return f"{abs(lat):.5f} {'N' if lat >= 0 else 'S'} {abs(lon):.5f} {'E' if lon >= 0 else 'W'}"


def run(args: argparse.Namespace) -> int:
    """Read, judge, print; 0 clear, 1 on land."""
    from usvplan.errors import ParameterError
    from usvplan.export.certify import certify
    from usvplan.export.readers import read_route

    if not args.spacing > 0 or args.spacing > 100_000:
        raise ParameterError(f"--spacing: {args.spacing} m, expected 0 < M <= 100000")
    route = read_route(args.route)  # a bad file fails before the land loads
    t0 = time.perf_counter()
    land = land_of(args.map)
    loaded = time.perf_counter() - t0
    cert = certify(route.lat, route.lon, land, args.readings, args.spacing)
    summary = {
        "route": str(args.route),
        "waypoints": len(route.lat),
        "legs_declared": route.legs,
        "map": args.map,
        "clear": not cert.on_land,
        "readings": {
            name: {
                "clear": not c.on_land,
                "clearance_m": c.clearance,
                "near": list(c.near) if c.near else None,
                "land_m": c.land_m,
                "land_at": list(c.land_at) if c.land_at else None,
                "land_legs": list(c.land_legs),
            }
            for name, c in cert.checks.items()
        },
        "times_s": {"load": loaded, "check": time.perf_counter() - t0 - loaded},
    }
    print(json.dumps(summary) if args.json else _text(summary))
    return 0 if summary["clear"] else 1


def _text(s: dict[str, Any]) -> str:
    declared = s["legs_declared"] or "not declared"
    lines = [f"check {s['route']}: {s['waypoints']} waypoints, legs {declared}, map {s['map']}"]
    width = max(len(n) for n in s["readings"])
    for name, r in s["readings"].items():
        if r["clear"]:
            c = r["clearance_m"]
            metres = f"{c:.2f}" if c >= 1.0 else f"{c:.3g}"  # a 4 mm clearance is not 0.00
            what = f"clear, least clearance {metres} m at {_place(r['near'])}"
        else:
            legs = ", ".join(str(k) for k in r["land_legs"][:8])
            more = " ..." if len(r["land_legs"]) > 8 else ""
            what = (f"ON LAND {r['land_m']:.1f} m, first at {_place(r['land_at'])} "
                    f"(legs from waypoint {legs}{more})")  # fmt: skip
        lines.append(f"  {name:<{width}}  {what}")
    bad = [n for n, r in s["readings"].items() if not r["clear"]]
    lines.append("  verdict: " + ("clear under every reading" if not bad else
                                   f"on land read as {', '.join(bad)}"))  # fmt: skip
    return "\n".join(lines)
