"""NumPy ``.npy`` files holding :attr:`GridMap.occupancy` as is.

The array is 2-D, ``array[y, x]``, row 0 = the *bottom* row (``y`` up, no flip:
unlike the image-like formats, ``.npy`` stores usvplan's own array). Boolean
arrays, or numbers that are all 0 or 1, are accepted; ``True``/1 = blocked.
Resolution and origin are not stored (load options, default 1 m and (0, 0)).
"""

from __future__ import annotations

import io
import os

import numpy as np

from usvplan._atomic import atomic_write_bytes
from usvplan.errors import MapFormatError
from usvplan.maps.formats._common import MAX_CELLS
from usvplan.maps.grid import GridMap

__all__ = ["read_npy", "write_npy"]


def _check_header_size(path: str | os.PathLike[str]) -> None:
    """Refuse an array of more than :data:`MAX_CELLS` elements from its header, unread."""
    readers = {
        (1, 0): np.lib.format.read_array_header_1_0,
        (2, 0): np.lib.format.read_array_header_2_0,
    }
    with open(path, "rb") as handle:
        reader = readers.get(np.lib.format.read_magic(handle))
        if reader is None:  # a newer version: np.load reports what it makes of it
            return
        shape = reader(handle)[0]
    cells = int(np.prod(shape, dtype=object))
    if cells > MAX_CELLS:
        raise MapFormatError(
            f"array of shape {shape} has {cells} elements, above the limit of {MAX_CELLS} "
            "cells (MAX_CELLS: the clearance field alone takes 8 bytes a cell)",
            path,
        )


def read_npy(path: str | os.PathLike[str]) -> GridMap:
    """Read a 2-D boolean (or 0/1) ``.npy`` array, ``array[y, x]``, True = blocked.

    Raises
    ------
    MapFormatError
        Not a ``.npy`` file, pickled objects, not 2-D, empty, or a value other
        than 0/1 (the element ``[y, x]`` is named).

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "g.npy"
    >>> np.save(p, np.array([[0, 1], [0, 0]]))
    >>> read_npy(p).is_free((1, 0)), read_npy(p).is_free((1, 1))
    (False, True)
    """
    try:
        _check_header_size(path)
        array = np.load(path, allow_pickle=False)
    except (FileNotFoundError, IsADirectoryError, PermissionError, MapFormatError):
        raise
    except Exception as exc:
        # np.load parses the header with tokenize/ast: a damaged one raises
        # ValueError, EOFError, SyntaxError, tokenize.TokenError, MemoryError, ...
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise MapFormatError(f"not a readable .npy array: {reason}", path) from None
    if not isinstance(array, np.ndarray) or array.ndim != 2:
        shape = getattr(array, "shape", None)
        raise MapFormatError(f"expected a 2-D array, got shape {shape}", path)
    if array.size == 0:
        raise MapFormatError(f"empty map: shape {array.shape}", path)
    if array.dtype != bool:
        if not (np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)):
            raise MapFormatError(f"expected a boolean or 0/1 array, got dtype {array.dtype}", path)
        bad = (array != 0) & (array != 1)
        if bad.any():
            y, x = (int(v) for v in np.argwhere(bad)[0])
            raise MapFormatError(
                f"element [y={y}, x={x}] is {array[y, x].item()!r}; cells must be 0/1 or bool", path
            )
    return GridMap(array.astype(bool))


def write_npy(grid: GridMap, path: str | os.PathLike[str]) -> None:
    """Save ``grid.occupancy`` (bool, ``[y, x]``, row 0 = bottom) as ``.npy``, atomically."""
    buffer = io.BytesIO()
    np.save(buffer, np.asarray(grid.occupancy, dtype=bool), allow_pickle=False)
    atomic_write_bytes(path, buffer.getvalue())
