"""``usvplan info MAP [--json]``: size, geometry and water regions of a map.

Print a map's size, resolution, origin, world extent, free and blocked cells and its
connected water regions (4-connected: moves without corner cutting).
"""

from __future__ import annotations

import argparse
import json
from typing import Any

__all__ = [
    "HELP",
    "add_arguments",
    "add_load_options",
    "load_options",
    "map_summary",
    "run",
]


def _origin_arg(text: str) -> tuple[float, float]:
    import math

    from usvplan.cli._args import split_pair

    x, y = split_pair(text, float, "X,Y in metres")
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f"origin must be finite, got {text!r}")
    return x, y


def add_load_options(parser: argparse.ArgumentParser) -> None:
    """Options that change how a map file is read (shared by ``info`` and ``convert``)."""
    parser.add_argument(
        "--resolution", type=float, metavar="R", help="cell side [m], replaces the file's"
    )
    parser.add_argument(
        "--origin",
        type=_origin_arg,
        metavar="X,Y",
        help="lower-left corner of cell (0, 0) [m], replaces the file's "
        "(negative values: --origin=-10,-5)",
    )
    parser.add_argument(
        "--unknown",
        choices=("blocked", "free"),
        help="what unknown cells become (ROS maps, transparent pixels); default blocked",
    )
    parser.add_argument(
        "--threshold",
        type=float,
        metavar="T",
        help="images: brightness in [0, 1] below which a pixel is blocked (default 0.5)",
    )
    parser.add_argument("--format", dest="in_format", help="input format, instead of the extension")


def load_options(args: argparse.Namespace) -> dict[str, Any]:
    """Keyword options for :func:`usvplan.maps.io.load_map` from parsed arguments."""
    names = {
        "resolution": "resolution",
        "origin": "origin",
        "unknown": "unknown",
        "threshold": "threshold",
        "in_format": "format",
    }
    return {
        key: getattr(args, attr) for attr, key in names.items() if getattr(args, attr) is not None
    }


def map_summary(grid: Any) -> dict[str, Any]:
    """Figures of a :class:`~usvplan.maps.GridMap`, as printed by ``usvplan info``.

    Regions are 4-connected (moves without corner cutting).

    Examples
    --------
    >>> from usvplan.maps import GridMap
    >>> s = map_summary(GridMap([[False, True, False], [False, True, True]], resolution=2.0))
    >>> s["free_cells"], s["regions"], s["largest_region_cells"], s["extent_m"]["x_max"]
    (3, 2, 2, 6.0)
    """
    import numpy as np

    labels, count = grid.free_regions()
    sizes = np.bincount(labels.ravel())[1:] if count else np.zeros(0, dtype=np.int64)
    cells = grid.width * grid.height
    free = int(cells - np.count_nonzero(grid.occupancy))
    ox, oy = grid.origin
    res = grid.resolution
    return {
        "width": grid.width,
        "height": grid.height,
        "resolution_m": res,
        "origin_m": [ox, oy],
        "extent_m": {
            "x_min": ox,
            "x_max": ox + grid.width * res,
            "y_min": oy,
            "y_max": oy + grid.height * res,
        },
        "cells": cells,
        "free_cells": free,
        "blocked_cells": cells - free,
        "free_fraction": free / cells,
        "regions": count,
        "region_connectivity": 4,
        "largest_region_cells": int(sizes.max()) if count else 0,
    }


HELP = "print size, resolution, free fraction and water regions of a map"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan info``."""
    p.add_argument("map", help="map file (.map, .yaml, .png/.pgm, .txt, .npy)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead")
    add_load_options(p)


def _num(value: float) -> str:
    return f"{value:.10g}"


def run(args: argparse.Namespace) -> int:
    """Load the map and print its summary."""
    from usvplan.maps.io import detect_format, load_map

    options = load_options(args)
    fmt = detect_format(args.map, options.get("format"))
    summary = {
        "file": str(args.map),
        "format": fmt.name,
        **map_summary(load_map(args.map, **options)),
    }
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    ext = summary["extent_m"]
    largest = summary["largest_region_cells"]
    share = 100.0 * largest / summary["free_cells"] if summary["free_cells"] else 0.0
    lines = [
        f"file:        {summary['file']} ({fmt.name}: {fmt.description})",
        f"size:        {summary['width']} x {summary['height']} cells (W x H)",
        f"resolution:  {_num(summary['resolution_m'])} m/cell",
        f"origin:      ({_num(ext['x_min'])}, {_num(ext['y_min'])}) m "
        "(lower-left corner of cell (0, 0))",
        f"extent:      x {_num(ext['x_min'])} .. {_num(ext['x_max'])} m, "
        f"y {_num(ext['y_min'])} .. {_num(ext['y_max'])} m "
        f"({_num(ext['x_max'] - ext['x_min'])} m x {_num(ext['y_max'] - ext['y_min'])} m)",
        f"free:        {summary['free_cells']} cells ({100.0 * summary['free_fraction']:.2f} %)",
        f"blocked:     {summary['blocked_cells']} cells",
        f"regions:     {summary['regions']} connected water regions "
        "(4-connected: moves without corner cutting)",
        f"largest:     {largest} cells ({share:.2f} % of the free cells)",
    ]
    print("\n".join(lines))
    return 0
