"""``usvplan coast --south S --west W --north N --east E --resolution M OUT``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``coast`` sub-command."""
    p = sub.add_parser(
        "coast",
        help="build a land/water map of any place from the GLOBE land mask",
        description="Sample the GLOBE 30-arc-second land mask (package global-land-mask) on a "
        "metric grid over a latitude/longitude box and save it in any map format; the "
        "georeference goes to OUT's stem + '.geo.json'.",
    )
    for side in ("south", "west", "north", "east"):
        p.add_argument(f"--{side}", type=float, required=True, help=f"{side} bound [deg]")
    p.add_argument("--resolution", type=float, required=True, help="cell side [m]")
    p.add_argument("out", type=Path, help="map file to write (.yaml, .map, .png, .txt, .npy)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build, save and describe the map."""
    from usvplan._atomic import atomic_write_text, check_target
    from usvplan.maps.coast import coast_grid
    from usvplan.maps.io import detect_format, save_map

    bounds = (args.south, args.west, args.north, args.east)
    geo_path = args.out.with_name(args.out.stem + ".geo.json")
    detect_format(args.out)  # an unknown extension fails before the land mask is loaded
    for target in (args.out, geo_path):  # before the land mask is sampled, not after
        check_target(target)
    grid, frame = coast_grid(bounds, args.resolution)
    save_map(grid, args.out)
    geo = {
        "bounds_deg": {"south": args.south, "west": args.west, "north": args.north,
                       "east": args.east},
        "frame": {"lat0": frame.lat0, "lon0": frame.lon0, "projection": "local tangent plane"},
        "resolution_m": args.resolution,
        "source": "GLOBE 30-arc-second land mask (global-land-mask, MIT)",
    }  # fmt: skip
    atomic_write_text(geo_path, json.dumps(geo, indent=2) + "\n")
    print(f"{grid.width} x {grid.height} cells, {grid.free_fraction:.1%} water -> {args.out}")
    return 0
