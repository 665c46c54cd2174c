"""Plain images as maps (PNG, PGM, BMP, ...): dark pixels are blocked.

Pixels are read with Pillow (PGM headers with ``#`` comment lines are handled) and
reduced to a brightness in ``[0, 1]``: grey levels divided by full scale (255, or
65535 for 16-bit images), colour images by their luminance (ITU-R 601-2,
``0.299 R + 0.587 G + 0.114 B``). A pixel is blocked when its brightness is below
``threshold`` (default 0.5). Fully transparent pixels (alpha 0) are *unknown*, and
unknown cells are blocked unless ``unknown="free"``. The image's top row is the
map's top (``y = H-1``). Resolution and origin are not stored (load options).
"""

from __future__ import annotations

import io
import os
import warnings
from pathlib import Path

import numpy as np

from usvplan._atomic import atomic_write_bytes
from usvplan.errors import MapFormatError, ParameterError
from usvplan.maps.formats._common import MAX_CELLS, check_cells, check_unit_interval
from usvplan.maps.grid import GridMap

__all__ = [
    "IMAGE_SUFFIXES",
    "UNKNOWN_CHOICES",
    "check_unknown",
    "encode_image",
    "load_pixels",
    "read_image",
    "write_image",
]

IMAGE_SUFFIXES = (".png", ".pgm", ".pbm", ".ppm", ".bmp", ".gif", ".tif", ".tiff", ".jpg", ".jpeg")
"""Extensions read as plain images (JPEG is read but never written: it is lossy)."""
_LOSSY = (".jpg", ".jpeg")
UNKNOWN_CHOICES = ("blocked", "free")
"""How unknown cells (transparent pixels, ROS unknown values) become occupancy."""

_SIXTEEN_BIT = 65535.0


def check_unknown(unknown: object) -> bool:
    """``True`` if unknown cells are blocked; :class:`ParameterError` on a bad value."""
    if unknown not in UNKNOWN_CHOICES:
        raise ParameterError(f"unknown must be one of {UNKNOWN_CHOICES}, got {unknown!r}")
    return unknown == "blocked"


def load_pixels(path: str | os.PathLike[str]) -> tuple[np.ndarray, np.ndarray]:
    """Brightness in ``[0, 1]`` and transparency of every pixel, top row first.

    Returns
    -------
    brightness : numpy.ndarray, shape (H, W), float64
        0 = black, 1 = white (luminance for colour images).
    transparent : numpy.ndarray, shape (H, W), bool
        ``True`` where alpha is 0 (all ``False`` without an alpha channel).

    Raises
    ------
    MapFormatError
        Not an image Pillow can decode, truncated, empty, or float/32-bit pixel
        values outside full scale (the pixel is named).
    """
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            # maps up to MAX_CELLS pixels are legitimate (coastlines): no warning on
            # stderr; larger ones are refused by check_cells before Pillow decodes them
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            # verify() walks the chunks and their CRCs: a PNG cut after its pixel data
            # still decodes, but it is a damaged file and is refused as one
            with Image.open(path) as im:  # reads the header only: bound the size first
                check_cells(im.width, im.height, path)
                im.verify()
            with Image.open(path) as im:
                im.load()
                return _pixels_of(im, path)
    except Image.DecompressionBombError as exc:
        raise MapFormatError(
            f"image too large: more than MAX_CELLS = {MAX_CELLS} pixels ({exc})", path
        ) from None
    except UnidentifiedImageError:
        raise MapFormatError("not an image file that Pillow can read", path) from None
    except (FileNotFoundError, IsADirectoryError, PermissionError):
        raise
    except (OSError, SyntaxError, ValueError) as exc:
        if isinstance(exc, MapFormatError):
            raise
        raise MapFormatError(f"truncated or corrupt image: {exc}", path) from None


def _pixels_of(im: object, path: object) -> tuple[np.ndarray, np.ndarray]:
    mode = im.mode  # type: ignore[attr-defined]
    if im.width == 0 or im.height == 0:  # type: ignore[attr-defined]
        raise MapFormatError("empty image (no pixels)", path)
    if mode == "P":
        im = im.convert("RGBA" if "transparency" in im.info else "RGB")  # type: ignore[attr-defined]
        mode = im.mode  # type: ignore[attr-defined]
    transparent = np.zeros((im.height, im.width), dtype=bool)  # type: ignore[attr-defined]
    if mode in ("LA", "RGBA", "PA", "La", "RGBa"):
        transparent = np.asarray(im.getchannel("A")) == 0  # type: ignore[attr-defined]
    if mode == "1":
        values = np.asarray(im, dtype=np.float64)
    elif mode in ("I", "F") or mode.startswith("I;"):
        values = np.asarray(im, dtype=np.float64)
        scale = 1.0 if mode == "F" else _SIXTEEN_BIT
        bad = ~((values >= 0) & (values <= scale))
        if bad.any():
            row, col = (int(v) for v in np.argwhere(bad)[0])
            raise MapFormatError(
                f"pixel value {values[row, col].item()!r} outside [0, {scale:g}]",
                path,
                pixel=(col, row),
            )
        values = values / scale
    else:
        grey = im if mode == "L" else im.convert("L")  # type: ignore[attr-defined]
        values = np.asarray(grey, dtype=np.float64) / 255.0
    return values, transparent


def read_image(
    path: str | os.PathLike[str], *, threshold: float = 0.5, unknown: str = "blocked"
) -> GridMap:
    """Read a plain image: blocked where brightness < ``threshold`` (dark = blocked).

    Parameters
    ----------
    path : str or os.PathLike
        Any image Pillow reads (PNG, PGM, BMP, GIF, TIFF, JPEG).
    threshold : float
        Brightness in ``[0, 1]`` (fraction of full scale) below which a pixel is blocked.
    unknown : {"blocked", "free"}
        What fully transparent pixels become.

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from PIL import Image
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "m.png"
    >>> Image.fromarray(np.array([[0, 255, 100]], dtype=np.uint8)).save(p)
    >>> read_image(p).occupancy.astype(int).tolist()
    [[1, 0, 1]]
    >>> read_image(p, threshold=0.3).occupancy.astype(int).tolist()
    [[1, 0, 0]]
    """
    try:
        threshold = check_unit_interval(threshold, "threshold")
    except MapFormatError as exc:
        raise ParameterError(str(exc)) from None
    unknown_blocked = check_unknown(unknown)
    brightness, transparent = load_pixels(path)
    blocked = brightness < threshold
    blocked[transparent] = unknown_blocked
    return GridMap(blocked[::-1])


def encode_image(pixels: np.ndarray, suffix: str, path: object = None) -> bytes:
    """Encode an 8-bit greyscale ``(H, W)`` array (top row first) with Pillow."""
    from PIL import Image

    suffix = suffix.lower()
    formats = Image.registered_extensions()
    if suffix in _LOSSY:
        raise MapFormatError("JPEG is lossy and would change the map; write PNG or PGM", path)
    if suffix not in formats:
        raise MapFormatError(f"Pillow cannot write {suffix!r} images", path)
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels, dtype=np.uint8), mode="L").save(
        buffer, format=formats[suffix]
    )
    return buffer.getvalue()


def write_image(grid: GridMap, path: str | os.PathLike[str]) -> None:
    """Write ``grid`` as an 8-bit greyscale image: 0 (black) blocked, 255 (white) free.

    The top row of the image is ``y = H-1``. Resolution and origin are not stored.
    Written atomically.
    """
    pixels = np.where(grid.occupancy[::-1], 0, 255).astype(np.uint8)
    atomic_write_bytes(path, encode_image(pixels, Path(path).suffix, path))
