"""Helpers shared by the map-format readers: reading text, checking numbers."""

from __future__ import annotations

import math
import os
from pathlib import Path

from usvplan._atomic import check_source
from usvplan.errors import MapFormatError

__all__ = [
    "MAX_CELLS",
    "MAX_TEXT_BYTES",
    "RESOLUTION_RANGE",
    "check_cells",
    "check_origin",
    "check_resolution",
    "check_unit_interval",
    "finite_number",
    "read_lines",
    "read_text_bytes",
    "shown_value",
]

MAX_CELLS = 2**27
"""Most cells of a map read from a file (134 217 728, e.g. 11 585 x 11 585).

Checked on the header (size fields, image dimensions, ``.npy`` shape) before any
pixel array is allocated. Why this many: the grid itself is 1 byte a cell, but
its clearance field is 8 bytes a cell (1 GiB here) and a grid planner keeps
several more per-cell arrays, so a larger map no longer fits in the memory of an
ordinary 8 GB machine. Below Pillow's own decompression-bomb limit (178 956 970
pixels), which therefore never fires first."""

MAX_TEXT_BYTES = 2**29
"""Largest text map or scenario list file read whole (512 MiB): ``MAX_CELLS``
characters with line ends, plus room for CRLF and headers."""

RESOLUTION_RANGE = (1e-6, 1e7)
"""Accepted cell sides [m]: a micrometre to 10 000 km. Anything outside is a unit
mistake, and it keeps ``origin + size * resolution`` and ``1 / resolution`` far
from overflow and underflow."""


def check_cells(width: int, height: int, path: object = None, *, line: int | None = None) -> None:
    """Raise :class:`MapFormatError` if a ``width`` x ``height`` map exceeds :data:`MAX_CELLS`.

    >>> check_cells(20000, 20000, "big.pgm")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    usvplan.errors.MapFormatError: big.pgm: 20000 x 20000 = 400000000 cells exceed ...
    """
    if width * height > MAX_CELLS:
        size = f"{width} x {height} = {width * height}"
        size = size if len(size) <= 60 else f"{len(str(width * height))}-digit number of"
        raise MapFormatError(
            f"{size} cells exceed the limit of {MAX_CELLS} "
            "(MAX_CELLS: the clearance field alone takes 8 bytes a cell)",
            path,
            line=line,
        )


def read_text_bytes(path: str | os.PathLike[str]) -> bytes:
    """The bytes of a text file, refused from its size above :data:`MAX_TEXT_BYTES`
    (and unless it is a regular file) before any is read."""
    size = check_source(path).stat().st_size  # a FIFO would block: regular files only
    if size > MAX_TEXT_BYTES:
        raise MapFormatError(
            f"{size} bytes exceed the limit of {MAX_TEXT_BYTES} for a text file "
            f"(MAX_TEXT_BYTES: a map of MAX_CELLS = {MAX_CELLS} cells is smaller)",
            path,
        )
    return Path(path).read_bytes()


def read_lines(path: str | os.PathLike[str]) -> list[str]:
    """The lines of a text file without line ends (``\\n`` or ``\\r\\n``).

    UTF-8, or Latin-1 if that fails, so that any byte can be reported by the
    caller instead of failing with a decoding error; every valid map file is ASCII.
    A file larger than :data:`MAX_TEXT_BYTES` is refused before it is read.
    """
    data = read_text_bytes(path)
    try:
        return data.decode("utf-8-sig").splitlines()  # a leading BOM is dropped
    except UnicodeDecodeError:
        return data.decode("latin-1").splitlines()


def shown_value(value: object, limit: int = 60) -> str:
    """``repr(value)`` for a message; longer than ``limit`` (>= 20), its first
    ``limit - 20`` characters and its length (a file's megabyte-long value stays one line).

    >>> shown_value([1.5, "x"]), shown_value("y" * 100, 30)
    ("[1.5, 'x']", "'yyyyyyyyy...(102 characters)")
    """
    shown = repr(value)
    if len(shown) <= limit:
        return shown
    return f"{shown[: limit - 20]}...({len(shown)} characters)"


def finite_number(value: object) -> float | None:
    """``value`` as a float if it is a finite real number (not a bool), else ``None``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        number = float(value)
    except OverflowError:  # an integer of hundreds of digits
        return None
    return number if math.isfinite(number) else None


def check_resolution(
    value: object, path: object = None, *, line: int | None = None, what: str = "resolution"
) -> float:
    """``value`` as a float in :data:`RESOLUTION_RANGE` [m/cell], else :class:`MapFormatError`.

    >>> check_resolution(10**400)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    usvplan.errors.MapFormatError: resolution must be a number in [1e-06, 1e+07] m/cell, got 1000...
    """
    number = finite_number(value)
    low, high = RESOLUTION_RANGE
    if number is None or not low <= number <= high:
        shown = shown_value(value, 40)
        raise MapFormatError(
            f"{what} must be a number in [{low:g}, {high:g}] m/cell, got {shown} "
            "(RESOLUTION_RANGE: a micrometre to 10 000 km)",
            path,
            line=line,
        )
    return number


def check_origin(
    value: object, path: object = None, *, line: int | None = None, what: str = "origin"
) -> tuple[float, float]:
    """``value`` as a pair of finite floats [m], else :class:`MapFormatError`."""
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != 2:
        raise MapFormatError(f"{what} must be [x, y] in metres, got {value!r}", path, line=line)
    pair = tuple(finite_number(v) for v in value)
    if None in pair:
        shown = shown_value(value)
        raise MapFormatError(f"{what} must be two finite numbers, got {shown}", path, line=line)
    return pair  # type: ignore[return-value]


def check_unit_interval(
    value: object, what: str, path: object = None, *, line: int | None = None
) -> float:
    """``value`` as a float in ``[0, 1]``, else :class:`MapFormatError` naming ``what``."""
    number = finite_number(value)
    if number is None or not 0.0 <= number <= 1.0:
        raise MapFormatError(f"{what} must be a number in [0, 1], got {value!r}", path, line=line)
    return number
