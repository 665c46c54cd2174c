"""``usvplan convert MAP OUT``: convert a map between formats (chosen by extension).

Read MAP and write it as OUT; both formats follow from the extensions (.map Moving AI, .yaml
ROS map_server + .pgm, .png/.pgm image, .txt text grid, .npy). The output is written
atomically.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from usvplan.cli.info import add_load_options, load_options

__all__ = ["HELP", "add_arguments", "run"]


HELP = "convert a map between formats"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan convert``."""
    p.add_argument("map", help="input map file")
    p.add_argument("out", help="output file (.map, .yaml, .png, .pgm, .txt, .npy)")
    add_load_options(p)
    p.add_argument("--to", dest="out_format", help="output format, instead of the extension")


def _check_outputs(source: Path, in_format: str, out: Path, out_format: str) -> None:
    """Every file ``convert`` writes must be a regular file and not the map being read.

    A ROS output also writes ``OUT.pgm``: ``convert harbour.pgm harbour.yaml`` would
    otherwise replace the original (greyscale) image with its thresholded copy.
    Devices (``/dev/full``), FIFOs and the input itself (also via a link) are refused.
    """
    from usvplan._atomic import check_source, check_target

    check_source(source)
    inputs = [source]
    if in_format == "ros":  # its image is an input too: `convert a.yaml b.yaml` with image b.pgm
        from usvplan.maps.formats.rosmap import image_of

        inputs.append(image_of(source))
    written = [out, out.with_suffix(".pgm")] if out_format == "ros" else [out]
    for target in written:
        check_target(target, inputs=inputs)


def run(args: argparse.Namespace) -> int:
    """Load ``args.map`` and save it as ``args.out``; print what was written."""
    from usvplan.maps.io import detect_format, load_map, save_map

    out_format = detect_format(args.out, args.out_format)
    in_format = detect_format(args.map, args.in_format).name
    _check_outputs(Path(args.map), in_format, Path(args.out), out_format.name)  # before any work
    grid = load_map(args.map, **load_options(args))
    save_map(grid, args.out, format=out_format.name)
    note = ""
    if not out_format.stores_geometry and (grid.resolution != 1.0 or grid.origin != (0.0, 0.0)):
        note = (
            f"; resolution {grid.resolution:g} m and origin ({grid.origin[0]:g}, "
            f"{grid.origin[1]:g}) m are not stored in this format"
        )
    print(f"wrote {args.out} ({out_format.name}, {grid.width} x {grid.height} cells){note}")
    return 0
