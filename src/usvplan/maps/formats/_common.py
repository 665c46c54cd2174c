"""Helpers shared by the map-format readers: reading text, checking numbers."""

from __future__ import annotations

import math
import os
from pathlib import Path

from usvplan.errors import MapFormatError

__all__ = ["check_origin", "check_resolution", "check_unit_interval", "read_lines"]


def read_lines(path: str | os.PathLike[str]) -> list[str]:
    """The lines of a text file without line ends (``\\n`` or ``\\r\\n``).

    UTF-8, or Latin-1 if that fails, so that any byte can be reported by the
    caller instead of failing with a decoding error; every valid map file is ASCII.
    """
    data = Path(path).read_bytes()
    try:
        return data.decode("utf-8-sig").splitlines()  # a leading BOM is dropped
    except UnicodeDecodeError:
        return data.decode("latin-1").splitlines()


def _finite_number(value: object) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def check_resolution(
    value: object, path: object = None, *, line: int | None = None, what: str = "resolution"
) -> float:
    """``value`` as a finite float > 0 [m/cell], else :class:`MapFormatError`."""
    number = _finite_number(value)
    if number is None or number <= 0.0:
        raise MapFormatError(
            f"{what} must be a finite number > 0 [m/cell], got {value!r}", path, line=line
        )
    return number


def check_origin(
    value: object, path: object = None, *, line: int | None = None, what: str = "origin"
) -> tuple[float, float]:
    """``value`` as a pair of finite floats [m], else :class:`MapFormatError`."""
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != 2:
        raise MapFormatError(f"{what} must be [x, y] in metres, got {value!r}", path, line=line)
    pair = tuple(_finite_number(v) for v in value)
    if None in pair:
        raise MapFormatError(f"{what} must be two finite numbers, got {value!r}", path, line=line)
    return pair  # type: ignore[return-value]


def check_unit_interval(
    value: object, what: str, path: object = None, *, line: int | None = None
) -> float:
    """``value`` as a float in ``[0, 1]``, else :class:`MapFormatError` naming ``what``."""
    number = _finite_number(value)
    if number is None or not 0.0 <= number <= 1.0:
        raise MapFormatError(f"{what} must be a number in [0, 1], got {value!r}", path, line=line)
    return number
