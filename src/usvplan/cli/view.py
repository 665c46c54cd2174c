"""``usvplan view SOURCE [--out FILE] [--tiles URL]``: a run as one HTML page.

SOURCE is a run folder of `usvplan simulate` (a replay with a time slider: the vessel's
track and hull, the global and replanned paths, every obstacle and vessel moving, ship
domains and encounters when COLREGs ran, events and closest approaches, the summary),
a route file (.gpx, .geojson) or a folder of run folders (each run's view.html and an
index.html linking them). The page is self-contained (Leaflet and the data inlined) and
works offline; --tiles adds an online tile layer under a geo run (the page then needs
the network). Prints the files written.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["HELP", "add_arguments", "run"]

HELP = "write a self-contained HTML replay of a run, a route or a folder of runs"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan view``."""
    p.add_argument("source", type=Path, help="run folder, .gpx/.geojson route or folder of runs")
    p.add_argument("--out", type=Path, help="HTML file (default: view.html in the run folder)")
    p.add_argument(
        "--tiles",
        metavar="URL",
        help="online tile layer under a geo run, e.g. https://tile.openstreetmap.org/{z}/{x}/{y}.png",
    )


def run(args: argparse.Namespace) -> int:
    """Write the page(s) and print their paths."""
    from usvplan._atomic import check_source
    from usvplan.view.html import write_view

    if args.source.is_file():
        check_source(args.source)
    if args.tiles is not None and not all(k in args.tiles for k in ("{z}", "{x}", "{y}")):
        raise ValueError(
            f"--tiles: expected a URL template with {{z}}, {{x}} and {{y}}, got {args.tiles!r}"
        )
    for path in write_view(args.source, args.out, tiles=args.tiles):
        print(path)
    return 0
