"""Plain text grids: one line per row, top row first.

``.`` and ``0`` are free; ``#``, ``@``, ``1``, ``T`` and ``X`` are blocked. Spaces and
tabs between cells are ignored (so ``0 1 1 0``, as ``numpy.savetxt(fmt="%d")`` writes
it, is the row ``0110``); a space is *not* a free cell. Blank lines before and after
the grid are ignored. Any other character is an error naming its line and column.
The file's first row is the top of the map (``y = H-1``); resolution and origin are
not stored (load options, default 1 m and (0, 0)).
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan.errors import MapFormatError
from usvplan.maps.formats._common import read_lines, read_text_bytes
from usvplan.maps.grid import GridMap

__all__ = [
    "BLOCKED_CHARS",
    "FREE_CHARS",
    "RowError",
    "read_text_grid",
    "rows_to_occupancy",
    "write_text_grid",
]

FREE_CHARS = ".0"
"""Characters of free cells."""
BLOCKED_CHARS = "#@1TX"
"""Characters of blocked cells."""

_CODE = np.full(256, -1, dtype=np.int8)
_CODE[np.frombuffer(FREE_CHARS.encode(), dtype=np.uint8)] = 0
_CODE[np.frombuffer(BLOCKED_CHARS.encode(), dtype=np.uint8)] = 1


class RowError(ValueError):
    """A bad row of a text grid; ``row`` is the 0-based row, ``column`` 1-based or None."""

    def __init__(self, row: int, column: int | None, message: str) -> None:
        super().__init__(message)
        self.row = row
        self.column = column


def rows_to_occupancy(rows: Sequence[str]) -> np.ndarray:
    """Occupancy ``(H, W)`` bool (row 0 = bottom) from text rows given top row first.

    Raises
    ------
    RowError
        A row with a character that is not a cell code, or of another width than
        the first row; no rows at all (``row`` -1).

    Examples
    --------
    >>> rows_to_occupancy(["#..", "..#"]).astype(int).tolist()
    [[0, 0, 1], [1, 0, 0]]
    >>> rows_to_occupancy(["1 0", "0 0"]).astype(int).tolist()
    [[0, 0], [1, 0]]
    """
    if len(rows) == 0:
        raise RowError(-1, None, "empty map: no rows")
    cells: list[np.ndarray] = []
    for index, row in enumerate(rows):
        if not isinstance(row, str):
            raise RowError(index, None, f"row must be a string, got {type(row).__name__}")
        codes = _row_codes(row, index)
        if len(codes) == 0:
            raise RowError(index, None, "empty row inside the grid")
        if cells and len(codes) != len(cells[0]):
            raise RowError(
                index, None, f"row has {len(codes)} cells, the first row has {len(cells[0])}"
            )
        cells.append(codes)
    return np.array(cells[::-1], dtype=bool)


def _row_codes(row: str, index: int) -> np.ndarray:
    raw = np.frombuffer(row.encode("utf-32-le"), dtype=np.uint32)
    keep = (raw != ord(" ")) & (raw != ord("\t"))
    points = raw[keep]
    valid = points < 256
    codes = np.full(points.shape, -1, dtype=np.int8)
    codes[valid] = _CODE[points[valid]]
    bad = np.flatnonzero(codes < 0)
    if bad.size:
        column = int(np.flatnonzero(keep)[bad[0]]) + 1
        char = row[column - 1]
        raise RowError(
            index,
            column,
            f"bad character {char!r} (free: {' '.join(FREE_CHARS)}; "
            f"blocked: {' '.join(BLOCKED_CHARS)})",
        )
    return codes


def read_text_grid(path: str | os.PathLike[str]) -> GridMap:
    """Read a text grid (resolution 1 m, origin (0, 0)); the first line is the top row.

    Raises
    ------
    MapFormatError
        No rows, a bad character (line and column named), rows of unequal width,
        a blank line inside the grid.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "g.txt"
    >>> _ = p.write_text("..#\\n#..\\n")
    >>> read_text_grid(p).occupancy.astype(int).tolist()
    [[1, 0, 0], [0, 0, 1]]
    """
    grid = _read_plain_grid(path)
    if grid is not None:
        return grid
    lines = read_lines(path)
    filled = [k for k, line in enumerate(lines) if line.strip()]
    if not filled:
        raise MapFormatError("empty map: no rows", path, line=1)
    first, last = filled[0], filled[-1]
    try:
        occupancy = rows_to_occupancy(lines[first : last + 1])
    except RowError as exc:
        where = f"column {exc.column}: " if exc.column is not None else ""
        raise MapFormatError(f"{where}{exc}", path, line=first + exc.row + 1) from None
    return GridMap(occupancy)


# bytes of a file that the whole-array reader takes: cell codes, blanks, line ends
_PLAIN = np.zeros(256, dtype=bool)
_PLAIN[np.frombuffer(f"{FREE_CHARS}{BLOCKED_CHARS} \t\n\r".encode(), dtype=np.uint8)] = True


def _read_plain_grid(path: str | os.PathLike[str]) -> GridMap | None:
    """:func:`read_text_grid` of a file of cell codes, blanks and line ends only, on
    whole arrays (a row at a time costs 20 us: 100 s for a 10 MB map of one cell per
    row); ``None`` for any other file, which the row-by-row reader reports on."""
    data = read_text_bytes(path)
    if data.startswith(b"\xef\xbb\xbf"):  # the UTF-8 BOM that read_lines drops
        data = data[3:]
    raw = np.frombuffer(data, dtype=np.uint8)
    if not _PLAIN[raw].all():
        return None
    if b"\r" in data:  # CRLF and a lone CR end a line, as for str.splitlines
        raw = np.frombuffer(data.replace(b"\r\n", b"\n").replace(b"\r", b"\n"), np.uint8)
    codes = _CODE[raw]
    is_cell = codes >= 0
    ends = np.flatnonzero(raw == ord("\n"))
    if len(raw) and raw[-1] != ord("\n"):
        ends = np.append(ends, len(raw))  # the last line has no line end
    starts = np.r_[0, ends[:-1] + 1]
    cumulative = np.r_[0, np.cumsum(is_cell)]
    counts = cumulative[ends] - cumulative[starts]
    filled = np.flatnonzero(counts)
    if not len(filled):
        raise MapFormatError("empty map: no rows", path, line=1)
    first, last = int(filled[0]), int(filled[-1])
    rows = counts[first : last + 1]
    bad = np.flatnonzero(rows != rows[0])
    if len(bad):
        row = int(bad[0])
        message = (
            "empty row inside the grid"
            if rows[row] == 0
            else f"row has {rows[row]} cells, the first row has {rows[0]}"
        )
        raise MapFormatError(message, path, line=first + row + 1)
    cells = codes[starts[first] : ends[last]][is_cell[starts[first] : ends[last]]]
    return GridMap(cells.reshape(len(rows), int(rows[0]))[::-1].astype(bool))


def write_text_grid(
    grid: GridMap, path: str | os.PathLike[str], *, blocked: str = "#", free: str = "."
) -> None:
    """Write ``grid`` as a text grid, top row first (resolution and origin are not stored).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "g.txt"
    >>> write_text_grid(GridMap([[True, False], [False, False]]), p)
    >>> print(p.read_text(), end="")
    ..
    #.
    """
    if len(blocked) != 1 or blocked not in BLOCKED_CHARS:
        raise MapFormatError(f"blocked must be one of {BLOCKED_CHARS!r}, got {blocked!r}")
    if len(free) != 1 or free not in FREE_CHARS:
        raise MapFormatError(f"free must be one of {FREE_CHARS!r}, got {free!r}")
    table = np.array([ord(free), ord(blocked)], dtype=np.uint8)
    body = table[grid.occupancy[::-1].astype(np.uint8)]
    atomic_write_text(path, "".join(r.tobytes().decode("ascii") + "\n" for r in body))
