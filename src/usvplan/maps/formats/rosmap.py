"""ROS map_server maps: a YAML file naming an image (PGM or PNG) with its geometry.

YAML keys (as map_server): ``image`` (path relative to the YAML file), ``resolution``
[m/pixel], ``origin`` ``[x, y, yaw]`` (the lower-left pixel's corner [m], yaw [rad];
only yaw 0 is supported, a rotated map is refused), ``negate`` (0/1),
``occupied_thresh`` (default 0.65), ``free_thresh`` (default 0.196) and ``mode``
(``trinary`` default, ``scale`` or ``raw``). Other keys are ignored, as map_server does.

Pixels become occupancy as in map_server: with the brightness ``b`` in ``[0, 1]``
(luminance for colour images, see :mod:`.image`), ``p = 1 - b`` (``p = b`` with
``negate``); a pixel is occupied if ``p > occupied_thresh``, free if
``p < free_thresh``, otherwise unknown. ``trinary`` and ``scale`` classify the same
way (``scale``'s graded in-between values count as unknown for a boolean grid);
fully transparent pixels (alpha 0) are unknown in every mode (our choice: such a
pixel carries no information). ``raw`` reads the 8-bit value ``v`` as an
occupancy in percent: occupied if ``v > 100 * occupied_thresh``, free if
``v < 100 * free_thresh``, unknown otherwise and above 100. Unknown cells are
**blocked** unless ``unknown="free"``. The image's top row is the map's top.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from usvplan._atomic import atomic_write_bytes, atomic_write_text, check_target
from usvplan._yaml import load_yaml
from usvplan.errors import MapFormatError
from usvplan.maps.formats._common import (
    check_resolution,
    check_unit_interval,
    finite_number,
    shown_value,
)
from usvplan.maps.formats.image import check_unknown, encode_image, load_pixels
from usvplan.maps.grid import GridMap

__all__ = ["MODES", "image_of", "read_ros_map", "write_ros_map"]

MODES = ("trinary", "scale", "raw")
"""map_server image modes."""

_DEFAULTS = {"negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}
_REQUIRED = ("image", "resolution", "origin")
OCCUPIED_PIXEL = 0
"""Grey level written for blocked cells (p = 1)."""
FREE_PIXEL = 254
"""Grey level written for free cells (p = 0.0039, as map_saver writes)."""


def _parse_yaml(path: Path) -> tuple[dict, dict[str, int]]:
    """The YAML mapping and the 1-based line of each top-level key."""
    text = path.read_text(encoding="utf-8", errors="replace")
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = load_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise MapFormatError(f"bad YAML: {problem}", path, line=line) from None
    except RecursionError:  # PyYAML recurses once per nesting level: "[[[[..."
        raise MapFormatError("bad YAML: nested too deeply", path) from None
    if data is None:
        raise MapFormatError("empty YAML file: expected map_server keys", path, line=1)
    if not isinstance(data, dict):
        raise MapFormatError(
            f"expected a YAML mapping of map_server keys, got {type(data).__name__}", path, line=1
        )
    lines = {
        str(key.value): key.start_mark.line + 1
        for key, _ in getattr(node, "value", [])
        if isinstance(key, yaml.ScalarNode)
    }
    return data, lines


def image_of(path: str | os.PathLike[str]) -> Path:
    """The image file a map_server YAML file names (checked as :func:`read_ros_map` does).

    Writers use it to refuse overwriting the image of a map they read.
    """
    return _read_settings(Path(path)).image


def read_ros_map(path: str | os.PathLike[str], *, unknown: str = "blocked") -> GridMap:
    """Read a ROS map_server YAML file and its image.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.yaml`` file.
    unknown : {"blocked", "free"}
        What unknown cells (neither occupied nor free, or transparent) become.

    Returns
    -------
    GridMap
        With the YAML's resolution and origin (x, y).

    Raises
    ------
    MapFormatError
        Bad YAML, a missing or bad key (NaN/negative/zero resolution, thresholds
        outside [0, 1], non-zero yaw, unknown mode), a missing or corrupt image;
        the message names the YAML file and the key's line (or the image).

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from PIL import Image
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> Image.fromarray(np.array([[0, 205, 254]], dtype=np.uint8)).save(d / "m.pgm")
    >>> _ = (d / "m.yaml").write_text("image: m.pgm\\nresolution: 0.05\\norigin: [-1, 2, 0]\\n")
    >>> g = read_ros_map(d / "m.yaml")
    >>> g.occupancy.astype(int).tolist(), g.resolution, g.origin
    ([[1, 1, 0]], 0.05, (-1.0, 2.0))
    >>> read_ros_map(d / "m.yaml", unknown="free").occupancy.astype(int).tolist()
    [[1, 0, 0]]
    """
    unknown_blocked = check_unknown(unknown)
    meta = _read_settings(Path(path))
    brightness, transparent = load_pixels(meta.image)
    occupied, free = _classify(brightness, meta)
    unknown_cells = ~(occupied | free) | transparent
    blocked = (occupied & ~transparent) | (unknown_cells & unknown_blocked)
    try:
        return GridMap(blocked[::-1], meta.resolution, meta.origin)
    except MapFormatError as exc:  # e.g. origin + size x resolution overflows: name the file
        raise MapFormatError(str(exc), path) from None


@dataclass(frozen=True)
class _Settings:
    """The checked keys of a map_server YAML file."""

    image: Path
    resolution: float
    origin: tuple[float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str


def _read_settings(path: Path) -> _Settings:
    data, lines = _parse_yaml(path)
    for key in _REQUIRED:
        if key not in data:
            raise MapFormatError(f"missing key {key!r} (map_server needs {_REQUIRED})", path)
    settings = {**_DEFAULTS, **data}
    for key in ("resolution", "occupied_thresh", "free_thresh"):
        settings[key] = _yaml_float(settings[key])
    if isinstance(settings["origin"], list):
        settings["origin"] = [_yaml_float(v) for v in settings["origin"]]
    line = lines.get
    resolution = check_resolution(settings["resolution"], path, line=line("resolution"))
    origin = _origin(settings["origin"], path, line("origin"))
    negate = settings["negate"]
    if negate not in (0, 1) or isinstance(negate, float):
        raise MapFormatError(f"negate must be 0 or 1, got {negate!r}", path, line=line("negate"))
    occ_th, free_th = (
        check_unit_interval(settings[key], key, path, line=line(key))
        for key in ("occupied_thresh", "free_thresh")
    )
    if free_th > occ_th:
        raise MapFormatError(
            f"free_thresh {free_th} is above occupied_thresh {occ_th}",
            path,
            line=line("free_thresh"),
        )
    mode = settings["mode"]
    if mode not in MODES:
        raise MapFormatError(f"mode must be one of {MODES}, got {mode!r}", path, line=line("mode"))
    image = _image_path(settings["image"], path, line("image"))
    return _Settings(image, resolution, origin, bool(negate), occ_th, free_th, mode)


def _yaml_float(value: object) -> object:
    """YAML 1.1 reads ``1e-05`` (no dot) as a string; map_server reads it as a number."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def _origin(value: object, path: Path, line: int | None) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) not in (2, 3):
        raise MapFormatError(f"origin must be [x, y, yaw], got {value!r}", path, line=line)
    numbers = [finite_number(item) for item in value]
    if None in numbers:
        shown = shown_value(value)
        raise MapFormatError(f"origin must hold finite numbers, got {shown}", path, line=line)
    if len(numbers) == 3 and numbers[2] != 0.0:
        raise MapFormatError(
            f"origin yaw {numbers[2]} rad is not supported: usvplan grids are axis-aligned "
            "(rotate the image and set yaw to 0)",
            path,
            line=line,
        )
    return numbers[0], numbers[1]


def _image_path(value: object, path: Path, line: int | None) -> Path:
    if not isinstance(value, str) or not value.strip():
        raise MapFormatError(f"image must be a file name, got {value!r}", path, line=line)
    image = path.parent / Path(value).expanduser()
    if not image.is_file():
        raise MapFormatError(
            f"image file {value!r} not found (looked for {image})", path, line=line
        )
    return image


def _classify(brightness: np.ndarray, meta: _Settings) -> tuple[np.ndarray, np.ndarray]:
    """Boolean masks ``(occupied, free)``; cells in neither are unknown."""
    if meta.mode == "raw":
        value = np.rint(brightness * 255.0)
        if meta.negate:
            value = 255.0 - value
        known = value <= 100.0
        return (
            known & (value > 100.0 * meta.occupied_thresh),
            known & (value < 100.0 * meta.free_thresh),
        )
    p = brightness if meta.negate else 1.0 - brightness
    occupied = p > meta.occupied_thresh
    return occupied, (p < meta.free_thresh) & ~occupied


def write_ros_map(
    grid: GridMap, path: str | os.PathLike[str], *, image_format: str = "pgm"
) -> None:
    """Write ``grid`` as a map_server YAML file and an image beside it (``NAME.pgm``).

    Blocked cells are written 0, free cells 254 (trinary, ``negate: 0``,
    ``occupied_thresh: 0.65``, ``free_thresh: 0.25``), so that map_server and
    :func:`read_ros_map` read back the same grid, resolution and origin. The image
    is written before the YAML, each atomically; if the YAML cannot be written, a
    newly created image is removed again.
    """
    if image_format not in ("pgm", "png"):
        raise MapFormatError(f"image_format must be 'pgm' or 'png', got {image_format!r}", path)
    path = Path(path)
    image = path.with_suffix(f".{image_format}")
    if image == path:
        raise MapFormatError("the YAML file and its image would have the same name", path)
    pixels = np.where(grid.occupancy[::-1], OCCUPIED_PIXEL, FREE_PIXEL).astype(np.uint8)
    encoded = encode_image(pixels, image.suffix, image)
    doc = {
        "image": image.name,
        "mode": "trinary",
        "resolution": grid.resolution,
        "origin": [grid.origin[0], grid.origin[1], 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.25,
    }
    text = yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
    check_target(path)  # fail before the image is written, not after
    image_existed = image.exists()
    atomic_write_bytes(image, encoded)
    try:
        atomic_write_text(path, text)
    except BaseException:
        if not image_existed:  # no half map (an image without its YAML) left behind
            image.unlink(missing_ok=True)
        raise
