"""``usvplan chart FILE --out MAP [--resolution M] [--min-depth D]``: a vector chart to a map.

Read land (LNDARE) and depth areas (DEPARE/DRGARE with DRVAL1) from a GeoJSON, Shapefile,
GeoPackage or S-57 ENC cell (.000) through GDAL and rasterise them on a metric grid; with
--min-depth, water shallower than D metres (and water no depth area covers) is blocked. The
frame goes to MAP's stem + '.geo.json'.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["HELP", "add_arguments", "run"]


HELP = "rasterise a vector chart (land and depth areas) into a map"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan chart``."""
    p.add_argument("chart", type=Path, help="vector chart file")
    p.add_argument("--out", type=Path, required=True, help="map file to write (.yaml, .tif, ...)")
    p.add_argument("--resolution", type=float, default=50.0, help="cell side [m] (default 50)")
    p.add_argument("--min-depth", type=float, help="least depth the vessel needs [m]")
    p.add_argument("--land-fraction", type=float, default=0.0, help="0 = any part (default)")
    p.add_argument("--projection", default="auto", help="auto, tmerc, utm or eqc")


def run(args: argparse.Namespace) -> int:
    """Read, rasterise, save and describe."""
    from usvplan.maps.chart import chart_grid, read_chart
    from usvplan.maps.georef import check_geo_map_target, save_geo_map

    check_geo_map_target(args.out)
    chart = read_chart(args.chart)
    grid, frame = chart_grid(
        chart,
        args.resolution,
        min_depth=args.min_depth,
        land_fraction=args.land_fraction,
        projection=args.projection,
    )
    meta = {
        "chart": str(args.chart),
        "resolution_m": args.resolution,
        "min_depth_m": args.min_depth,
        "land_polygons": len(chart.land),
        "depth_areas": len(chart.depth_areas),
    }
    save_geo_map(grid, frame, args.out, **meta)
    print(
        f"{grid.width} x {grid.height} cells, {grid.free_fraction:.1%} navigable "
        f"({len(chart.land)} land polygons, {len(chart.depth_areas)} depth areas) -> {args.out}"
    )
    return 0
