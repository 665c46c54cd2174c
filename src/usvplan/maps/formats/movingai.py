"""Moving AI Lab grid benchmark files: ``.map`` grids and ``.scen`` query lists.

Format (Sturtevant, "Benchmarks for Grid-Based Pathfinding", 2012)::

    type octile
    height H
    width W
    map
    <H rows of W characters>

``.`` ``G`` and ``S`` are passable; every other character (``@`` ``O`` ``T`` ``W``
...) is blocked. The file's first row is the top of the map: it becomes ``y = H-1``
(usvplan's ``y`` is up, see :mod:`usvplan.maps.grid`). A ``.scen`` file lists
queries ``bucket map width height start_x start_y goal_x goal_y optimal_length``
(tab-separated, after a ``version`` line) in the same top-down rows; :func:`read_scen`
converts them to usvplan cells ``(x, H-1-y_file)``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan.errors import MapFormatError
from usvplan.maps.formats._common import check_cells, read_lines
from usvplan.maps.grid import GridMap

__all__ = [
    "PASSABLE",
    "MovingAIScenario",
    "read_movingai_map",
    "read_scen",
    "write_movingai_map",
    "write_scen",
]

PASSABLE = frozenset(".GS")
"""Characters of passable cells; every other character is blocked."""

_HEADER_KEYS = ("type", "height", "width")


def _parse_header(lines: list[str], path: object) -> tuple[int, int, int]:
    """Return ``(height, width, index of the first map row)``."""
    values: dict[str, str] = {}
    for number, raw in enumerate(lines, start=1):
        text = raw.strip()
        if text == "map":
            missing = [key for key in _HEADER_KEYS if key not in values]
            if missing:
                raise MapFormatError(
                    f"header lacks {', '.join(missing)} before 'map'", path, line=number
                )
            height, width = int(values["height"]), int(values["width"])
            check_cells(width, height, path, line=number)  # before any row array is made
            return height, width, number
        parts = text.split()
        if len(parts) != 2 or parts[0] not in _HEADER_KEYS:
            raise MapFormatError(
                f"expected a header line 'type octile', 'height H', 'width W' or 'map', "
                f"got {raw[:40]!r}",
                path,
                line=number,
            )
        key, value = parts
        if key in values:
            raise MapFormatError(f"header key {key!r} given twice", path, line=number)
        if key == "type" and value != "octile":
            raise MapFormatError(f"map type must be 'octile', got {value!r}", path, line=number)
        if key != "type" and not (value.isascii() and value.isdigit() and int(value) > 0):
            raise MapFormatError(
                f"{key} must be a positive integer, got {value!r}", path, line=number
            )
        values[key] = value
    raise MapFormatError(
        "truncated header: no 'map' line (expected type/height/width/map)",
        path,
        line=len(lines) + 1,
    )


def read_movingai_map(path: str | os.PathLike[str]) -> GridMap:
    """Read a Moving AI ``.map`` file (resolution 1 m, origin (0, 0)).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.map`` file.

    Returns
    -------
    GridMap
        ``occupancy[y, x]`` with ``y = H-1-row`` (the file's first row is the top).

    Raises
    ------
    MapFormatError
        Bad or truncated header, a row of the wrong width, too few or too many rows;
        the message names the file and the line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "tiny.map"
    >>> _ = p.write_text("type octile\\nheight 2\\nwidth 3\\nmap\\n@..\\n.T.\\n")
    >>> g = read_movingai_map(p)
    >>> g.occupancy.astype(int).tolist()  # row 0 = bottom = the file's last row
    [[0, 1, 0], [1, 0, 0]]
    """
    lines = read_lines(path)
    height, width, first = _parse_header(lines, path)
    rows = lines[first : first + height]
    for offset, row in enumerate(rows):
        row = row.rstrip(" \t")
        rows[offset] = row
        if len(row) != width:
            cut = len(row) < width and first + offset + 1 == len(lines)
            raise MapFormatError(
                f"row {offset} has {len(row)} characters, the header says width {width}"
                + (" (file truncated?)" if cut else ""),
                path,
                line=first + 1 + offset,
            )
    if len(rows) < height:
        raise MapFormatError(
            f"truncated map: {len(rows)} of {height} rows after 'map'",
            path,
            line=len(lines) + 1,
        )
    for offset, extra in enumerate(lines[first + height :]):
        if extra.strip():
            raise MapFormatError(
                f"unexpected text after the {height} map rows: {extra[:40]!r}",
                path,
                line=first + height + 1 + offset,
            )
    codes = np.frombuffer(
        "".join(rows).encode("latin-1", errors="replace"), dtype=np.uint8
    ).reshape(height, width)
    passable = np.isin(codes, np.frombuffer("".join(sorted(PASSABLE)).encode(), dtype=np.uint8))
    return GridMap(~passable[::-1])


def write_movingai_map(grid: GridMap, path: str | os.PathLike[str], *, blocked: str = "@") -> None:
    """Write ``grid`` as a Moving AI ``.map`` (``.`` free, ``blocked`` char elsewhere).

    Resolution and origin are not stored (the format has none). Written atomically.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "out.map"
    >>> write_movingai_map(GridMap([[True, False]]), p)
    >>> print(p.read_text(), end="")
    type octile
    height 1
    width 2
    map
    @.
    """
    if len(blocked) != 1 or blocked in PASSABLE or not blocked.isprintable() or blocked == " ":
        raise MapFormatError(
            f"blocked character must be one printable non-passable character, got {blocked!r}"
        )
    occ = grid.occupancy[::-1]
    table = np.array([ord("."), ord(blocked)], dtype=np.uint8)
    body = table[occ.astype(np.uint8)]
    rows = "\n".join(r.tobytes().decode("ascii") for r in body)
    text = f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n{rows}\n"
    atomic_write_text(path, text)


@dataclass(frozen=True)
class MovingAIScenario:
    """One query of a Moving AI ``.scen`` file, in usvplan cells (y up).

    Attributes
    ----------
    index : int
        0-based position among the file's scenarios (the ``version`` line excluded).
    bucket : int
        The file's difficulty bucket.
    map_name : str
        The map file named by the scenario (as written in the file).
    width, height : int
        Map size [cells] stated by the scenario.
    start, goal : tuple of int
        ``(x, y)`` cells with ``y = height-1-y_file`` (converted from the file's top-down rows).
    optimal : float
        Optimal 8-connected length [cells], diagonal sqrt(2), no corner cutting.
    """

    index: int
    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal: float


_SCEN_FIELDS = (
    "bucket",
    "map",
    "width",
    "height",
    "start_x",
    "start_y",
    "goal_x",
    "goal_y",
    "optimal_length",
)


def _scen_int(text: str, name: str, path: object, line: int, low: int = 0) -> int:
    try:
        value = int(text)
    except ValueError:
        raise MapFormatError(f"{name} must be an integer, got {text!r}", path, line=line) from None
    if value < low:
        raise MapFormatError(f"{name} must be >= {low}, got {value}", path, line=line)
    return value


def _parse_scen_line(
    raw: str, index: int, path: object, line: int, height: int | None, width: int | None
) -> MovingAIScenario:
    fields = raw.split("\t")
    if len(fields) != len(_SCEN_FIELDS):
        raise MapFormatError(
            f"expected {len(_SCEN_FIELDS)} tab-separated fields ({' '.join(_SCEN_FIELDS)}), "
            f"got {len(fields)}",
            path,
            line=line,
        )
    bucket = _scen_int(fields[0], "bucket", path, line)
    w = _scen_int(fields[2], "width", path, line, low=1)
    h = _scen_int(fields[3], "height", path, line, low=1)
    if height is not None and h != height:
        raise MapFormatError(
            f"scenario height {h} differs from the map's {height}", path, line=line
        )
    if width is not None and w != width:
        raise MapFormatError(f"scenario width {w} differs from the map's {width}", path, line=line)
    coords = [_scen_int(fields[k], _SCEN_FIELDS[k], path, line) for k in range(4, 8)]
    for k, value in enumerate(coords):
        limit = w if k % 2 == 0 else h
        if value >= limit:
            raise MapFormatError(
                f"{_SCEN_FIELDS[4 + k]} {value} is outside the {w}x{h} map", path, line=line
            )
    try:
        optimal = float(fields[8])
    except ValueError:
        optimal = math.nan
    if not math.isfinite(optimal) or optimal < 0:
        raise MapFormatError(
            f"optimal_length must be a finite number >= 0, got {fields[8]!r}", path, line=line
        )
    sx, sy, gx, gy = coords
    return MovingAIScenario(
        index=index,
        bucket=bucket,
        map_name=fields[1],
        width=w,
        height=h,
        start=(sx, h - 1 - sy),
        goal=(gx, h - 1 - gy),
        optimal=optimal,
    )


def read_scen(
    path: str | os.PathLike[str], height: int | None = None, *, width: int | None = None
) -> list[MovingAIScenario]:
    """Read a Moving AI ``.scen`` file; coordinates converted to usvplan cells (y up).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.scen`` file.
    height, width : int, optional
        The map's size [cells]; when given, every scenario's height (width) column
        must equal it. The y flip always uses the scenario's own height column.

    Returns
    -------
    list of MovingAIScenario
        In file order; ``start``/``goal`` are ``(x, height-1-y_file)``.

    Raises
    ------
    MapFormatError
        Missing ``version`` line, a line without 9 tab-separated fields, a field that
        is not a number, a coordinate outside the stated width/height, a size that
        differs from ``height``/``width``; the message names the file and the line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "q.scen"
    >>> _ = p.write_text("version 1\\n0\\tm.map\\t4\\t3\\t0\\t0\\t3\\t2\\t3.82842712\\n")
    >>> s = read_scen(p, height=3)[0]
    >>> s.start, s.goal, s.optimal
    ((0, 2), (3, 0), 3.82842712)
    """
    lines = read_lines(path)
    if not lines:
        raise MapFormatError("empty file: expected a 'version' line", path, line=1)
    head = lines[0].split()
    if len(head) != 2 or head[0] != "version" or not _is_number(head[1]):
        raise MapFormatError(
            f"expected 'version N' on the first line, got {lines[0][:40]!r}", path, line=1
        )
    scenarios: list[MovingAIScenario] = []
    for number, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        scenarios.append(_parse_scen_line(raw, len(scenarios), path, number, height, width))
    return scenarios


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def write_scen(scenarios: list[MovingAIScenario], path: str | os.PathLike[str]) -> None:
    """Write ``scenarios`` as a ``.scen`` file (``version 1``; y converted back top-down).

    ``read_scen(path)`` returns the same scenarios (indices renumbered in order).
    Written atomically.
    """
    out = ["version 1"]
    for s in scenarios:
        sy = s.height - 1 - s.start[1]
        gy = s.height - 1 - s.goal[1]
        out.append(
            f"{s.bucket}\t{s.map_name}\t{s.width}\t{s.height}\t{s.start[0]}\t{sy}\t"
            f"{s.goal[0]}\t{gy}\t{s.optimal!r}"
        )
    atomic_write_text(Path(path), "\n".join(out) + "\n")
