"""The number of cells of a scenario's ``map:`` entry, from the file's header alone.

A batch validates every scenario before its first run, which loads every map in
full: 50 scenarios naming maps of 100 million cells each read for minutes before
anything is said. :func:`check_map_total` adds up the maps' sizes from their
headers (image dimensions, the Moving AI ``height``/``width`` lines, the ``.npy``
shape, the GeoTIFF's raster size; a text map's byte count bounds its cells) and
refuses a set above :data:`usvplan.limits.MAX_BATCH_CELLS` before any is loaded.
A header that cannot be read counts 0 cells: the map's own loader then reports it.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

__all__ = ["check_map_total", "map_cells"]


def map_cells(spec: object, base_dir: str | os.PathLike[str]) -> int:
    """Cells of the map a ``map:`` entry names (an upper bound for text maps; 0 if unknown).

    Examples
    --------
    >>> map_cells({"rows": ["..#", "..."]}, ".")
    6
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "big.map"
    >>> _ = p.write_text("type octile\\nheight 20000\\nwidth 30000\\nmap\\n")
    >>> map_cells("big.map", p.parent)
    600000000
    """
    if isinstance(spec, Mapping) and isinstance(spec.get("rows"), list | tuple):
        return sum(len(row) for row in spec["rows"] if isinstance(row, str))
    name = spec.get("file") if isinstance(spec, Mapping) else spec
    if not isinstance(name, str | os.PathLike):
        return 0
    fmt = spec.get("format") if isinstance(spec, Mapping) else None
    try:
        return _file_cells(Path(base_dir) / Path(name), fmt)
    except Exception:  # any damage: the loader names it when the map is read
        return 0


def _file_cells(path: Path, fmt: object) -> int:
    from usvplan.maps.io import detect_format

    kind = detect_format(path, fmt if isinstance(fmt, str) else None).name
    if not path.is_file():
        return 0
    if kind == "image":
        from PIL import Image

        with Image.open(path) as im:  # the header only
            return im.width * im.height
    if kind == "ros":
        from usvplan.maps.formats.rosmap import image_of

        return _file_cells(image_of(path), "image")
    if kind == "movingai":
        with open(path, encoding="latin-1") as handle:
            head = dict(line.split(None, 1) for line in (next(handle) for _ in range(3)))
        return int(head["height"]) * int(head["width"])
    if kind == "npy":
        readers = {
            (1, 0): np.lib.format.read_array_header_1_0,
            (2, 0): np.lib.format.read_array_header_2_0,
        }
        with open(path, "rb") as handle:
            shape = readers[np.lib.format.read_magic(handle)](handle)[0]
        return int(np.prod(shape, dtype=object))
    if kind == "geotiff":
        import rasterio

        with rasterio.open(path) as raster:
            return raster.width * raster.height
    return path.stat().st_size  # text: at most one cell a byte


def check_map_total(scenarios: Iterable[tuple[str, object, str | os.PathLike[str]]]) -> None:
    """Refuse scenarios ``(where, map spec, base folder)`` whose maps have more than
    :data:`~usvplan.limits.MAX_BATCH_CELLS` cells together, naming the one that
    passes the limit, from the headers alone (before any map is loaded).

    Raises
    ------
    ScenarioError
        ``"{where}: map: {total} cells over the scenarios so far, at most ..."``.
    """
    from usvplan.limits import check_count

    total = 0
    for where, spec, base_dir in scenarios:
        total += map_cells(spec, base_dir)
        check_count(f"{where}: map", total, "MAX_BATCH_CELLS", "cells over the scenarios so far")
