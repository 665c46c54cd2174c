"""``usvplan coast --south S --west W --north N --east E --resolution M OUT``.

Rasterise a coastline (default: the OpenStreetMap polygons shipped by roaring-landmask) on a
metric grid over a latitude/longitude box (west > east crosses the antimeridian; at most 180
degrees wide) and save it in any map format. A cell is blocked when more than
--land-fraction of it is land (0: any part). The frame goes to OUT's stem + '.geo.json' (and
into a ROS YAML or GeoTIFF itself).
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["HELP", "add_arguments", "run"]


HELP = "build a land/water map of any place from a coastline data set"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan coast``."""
    from usvplan.geo import PROJECTIONS
    from usvplan.maps.coast import LAND_SOURCES

    for side in ("south", "west", "north", "east"):
        p.add_argument(f"--{side}", type=float, required=True, help=f"{side} bound [deg]")
    p.add_argument("--resolution", type=float, required=True, help="cell side [m]")
    p.add_argument("--source", default="osm", help=f"land data: {', '.join(LAND_SOURCES)}")
    p.add_argument("--land-fraction", type=float, default=0.0, help="0 = any part (default)")
    p.add_argument("--samples", type=int, default=4, help="sub-samples per cell side (1-16)")
    p.add_argument("--projection", default="auto", help=f"auto, {', '.join(PROJECTIONS)}")
    p.add_argument("out", type=Path, help="map file to write (.yaml, .tif, .map, .png, .npy)")


def run(args: argparse.Namespace) -> int:
    """Build, save and describe the map."""
    from usvplan.maps.coast import LAND_SOURCES, coast_grid
    from usvplan.maps.georef import check_geo_map_target, save_geo_map

    bounds = (args.south, args.west, args.north, args.east)
    check_geo_map_target(args.out)  # before the land data are loaded and rasterised
    grid, frame = coast_grid(
        bounds,
        args.resolution,
        source=args.source,
        land_fraction=args.land_fraction,
        samples=args.samples,
        projection=args.projection,
    )
    meta = {
        "bounds_deg": dict(zip(("south", "west", "north", "east"), bounds, strict=True)),
        "resolution_m": args.resolution,
        "source": LAND_SOURCES[args.source].description,
        "data_licence": LAND_SOURCES[args.source].licence,
        "land_fraction": args.land_fraction,
    }
    save_geo_map(grid, frame, args.out, **meta)
    print(f"{grid.width} x {grid.height} cells, {grid.free_fraction:.1%} water -> {args.out}")
    return 0
