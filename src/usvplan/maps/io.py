"""Load and save maps in every supported format, chosen by file extension.

The :data:`FORMATS` registry maps a format name to its :class:`MapFormat` (reader,
writer, file extensions); :func:`load_map` and :func:`save_map` dispatch through it,
looked up when called (no if/elif chains, no table frozen at import: a format
registered later, ``FORMATS.register(name, MapFormat(...))``, is found by its
extension). :func:`map_from_spec` reads the ``map:``
entry of a scenario file (a path, a file with options, or inline rows).

Conventions common to all formats (details in ``docs/formats.md``): files that
store rows top-down (Moving AI, text, images, ROS PGM) are flipped so that the
file's first row is ``y = H-1``; ``.npy`` stores :attr:`GridMap.occupancy` as is
(row index = y). Formats without resolution and origin give 1 m and (0, 0);
the ``resolution`` and ``origin`` options replace those of any format.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from usvplan._atomic import check_source
from usvplan.errors import MapFormatError, ParameterError, ScenarioError
from usvplan.maps.formats import (
    check_origin,
    check_resolution,
    geotiff,
    image,
    movingai,
    npy,
    rosmap,
    text,
)
from usvplan.maps.grid import GridMap, as_gridmap
from usvplan.registry import Registry

__all__ = [
    "FORMATS",
    "MapFormat",
    "detect_format",
    "formats",
    "load_map",
    "map_from_spec",
    "save_map",
]


@dataclass(frozen=True)
class MapFormat:
    """One map format: its name, extensions, reader and writer.

    ``read(path, **options) -> GridMap`` and ``write(grid, path, **options)``; the
    keyword-only parameters of each are the format's options.
    """

    name: str
    suffixes: tuple[str, ...]
    read: Callable[..., GridMap]
    write: Callable[..., None]
    stores_geometry: bool
    description: str
    priority: int = 0  # wins an extension another format reads too

    def read_options(self) -> tuple[str, ...]:
        """Names of the options :func:`load_map` accepts for this format."""
        return _keyword_names(self.read)

    def write_options(self) -> tuple[str, ...]:
        """Names of the options :func:`save_map` accepts for this format."""
        return _keyword_names(self.write)


MOVINGAI_FORMAT = MapFormat(
    "movingai",
    (".map",),
    movingai.read_movingai_map,
    movingai.write_movingai_map,
    False,
    "Moving AI benchmark grid (.map)",
)
ROS_FORMAT = MapFormat(
    "ros",
    (".yaml", ".yml"),
    rosmap.read_ros_map,
    rosmap.write_ros_map,
    True,
    "ROS map_server YAML + PGM/PNG image",
)
IMAGE_FORMAT = MapFormat(
    "image",
    image.IMAGE_SUFFIXES,
    image.read_image,
    image.write_image,
    False,
    "plain image, dark = blocked",
)
TEXT_FORMAT = MapFormat(
    "text",
    (".txt",),
    text.read_text_grid,
    text.write_text_grid,
    False,
    "text grid, '#'/'.' or '1'/'0'",
)
NPY_FORMAT = MapFormat(
    "npy",
    (".npy",),
    npy.read_npy,
    npy.write_npy,
    False,
    "NumPy array of GridMap.occupancy (row index = y)",
)
GEOTIFF_FORMAT = MapFormat(
    "geotiff",
    geotiff.GEOTIFF_SUFFIXES,  # before "image": a .tif is a GeoTIFF (or, without one, an image)
    geotiff.read_geotiff,
    geotiff.write_geotiff,
    True,
    "GeoTIFF band 1, non-zero = blocked, with its CRS (rasterio)",
    priority=1,
)


FORMATS = Registry(
    "map format",
    {
        # name: "module:MapFormat" — kept sorted; a new format is one file + one line here
        "geotiff": "usvplan.maps.io:GEOTIFF_FORMAT",
        "image": "usvplan.maps.io:IMAGE_FORMAT",
        "movingai": "usvplan.maps.io:MOVINGAI_FORMAT",
        "npy": "usvplan.maps.io:NPY_FORMAT",
        "ros": "usvplan.maps.io:ROS_FORMAT",
        "text": "usvplan.maps.io:TEXT_FORMAT",
    },
)
"""Every supported format, by name (``FORMATS.register(name, MapFormat(...))`` from outside)."""


def formats() -> list[MapFormat]:
    """Every registered :class:`MapFormat`, by name (looked up now: a plug-in counts)."""
    return [FORMATS.get(name) for name in FORMATS.names()]


def _by_suffix() -> dict[str, MapFormat]:
    """Extension -> format, from the registry as it is now; where two formats read one
    extension the higher ``priority`` wins (a ``.tif`` is a GeoTIFF, read as a plain
    image only by ``format="image"``)."""
    table: dict[str, MapFormat] = {}
    for fmt in formats():
        for suffix in fmt.suffixes:
            if suffix not in table or fmt.priority > table[suffix].priority:
                table[suffix] = fmt
    return table


def _keyword_names(function: Callable[..., Any]) -> tuple[str, ...]:
    params = inspect.signature(function).parameters.values()
    return tuple(p.name for p in params if p.kind is inspect.Parameter.KEYWORD_ONLY)


def detect_format(path: str | os.PathLike[str], format: str | None = None) -> MapFormat:
    """The :class:`MapFormat` named ``format``, or the one of ``path``'s extension.

    Examples
    --------
    >>> detect_format("coast.yaml").name, detect_format("a.PNG").name
    ('ros', 'image')
    >>> detect_format("a.bin")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    usvplan.errors.MapFormatError: a.bin: unknown map format '.bin' (known: .bmp, ...
    """
    if format is not None:
        if format not in FORMATS:
            known = ", ".join(FORMATS.names())
            raise ParameterError(f"unknown map format {format!r} (known: {known})")
        return FORMATS.get(format)
    suffix = Path(path).suffix.lower()
    table = _by_suffix()
    if suffix not in table:
        known = ", ".join(sorted(table))
        raise MapFormatError(f"unknown map format {suffix or '(none)'!r} (known: {known})", path)
    return table[suffix]


def _check_options(fmt: MapFormat, options: Mapping[str, Any], allowed: tuple[str, ...]) -> None:
    for name in options:
        if name not in allowed:
            listed = ", ".join(allowed) or "none"
            raise ParameterError(
                f"option {name!r} does not apply to the {fmt.name} format (its options: {listed})"
            )


def load_map(
    path: str | os.PathLike[str],
    *,
    format: str | None = None,
    resolution: float | None = None,
    origin: tuple[float, float] | None = None,
    **options: Any,
) -> GridMap:
    """Load a map from any supported file.

    Parameters
    ----------
    path : str or os.PathLike
        The map file; its extension picks the format (see :data:`FORMATS`).
    format : str, optional
        A format name that overrides the extension.
    resolution : float, optional
        Cell side [m]; replaces the file's (default 1 m for formats without one).
    origin : (float, float), optional
        Lower-left corner [m] of cell (0, 0); replaces the file's (default (0, 0)).
    **options
        Format options, e.g. ``unknown="free"`` (ROS, images), ``threshold=0.3`` (images).

    Returns
    -------
    GridMap

    Raises
    ------
    MapFormatError
        The file is malformed (the message names the file and line or pixel), or
        larger than :data:`~usvplan.maps.formats._common.MAX_CELLS` cells (refused
        from its header, before the pixels are read).
    ParameterError
        An option unknown to the format, a bad resolution/origin option, or a
        path that is not a regular file (a device, FIFO or socket).
    OSError
        The file cannot be read.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "g.txt"
    >>> _ = p.write_text("..#\\n...\\n")
    >>> load_map(p, resolution=2.0, origin=(10, 0))
    GridMap(3x2, resolution=2, origin=(10, 0), free=0.833)
    """
    fmt = detect_format(path, format)
    _check_options(fmt, options, fmt.read_options())
    check_source(path)  # a FIFO would block, /dev/zero never ends: regular files only
    grid = fmt.read(path, **options)
    return _with_geometry(grid, resolution, origin)


def _with_geometry(
    grid: GridMap, resolution: object | None, origin: object | None, where: str = "option "
) -> GridMap:
    if resolution is None and origin is None:
        return grid
    try:
        res = grid.resolution if resolution is None else check_resolution(resolution)
        org = grid.origin if origin is None else check_origin(origin)
    except MapFormatError as exc:
        raise ParameterError(f"{where}{exc}") from None
    return GridMap(grid.occupancy, res, org)


def save_map(
    grid: GridMap, path: str | os.PathLike[str], *, format: str | None = None, **options: Any
) -> None:
    """Write ``grid`` to ``path`` (format from the extension), atomically.

    Formats without resolution/origin (Moving AI, text, images, ``.npy``) drop them;
    ROS YAML keeps both. ``.yaml`` also writes the image beside it (``NAME.pgm``).

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> g = GridMap(np.eye(3, dtype=bool), resolution=0.5, origin=(1.0, 2.0))
    >>> save_map(g, d / "eye.yaml")
    >>> sorted(p.name for p in d.iterdir())
    ['eye.pgm', 'eye.yaml']
    >>> load_map(d / "eye.yaml") == g
    True
    """
    fmt = detect_format(path, format)
    _check_options(fmt, options, fmt.write_options())
    fmt.write(as_gridmap(grid), path, **options)


_SPEC_GEOMETRY = ("resolution", "origin")


def map_from_spec(spec: object, base_dir: str | os.PathLike[str], where: str = "map") -> GridMap:
    """The map of a scenario file's ``map:`` entry.

    Parameters
    ----------
    spec : str or mapping
        - a path (relative to ``base_dir``) of a map in any supported format;
        - ``{file: path, resolution: m, origin: [x, y], format: name, **format options}``;
        - ``{rows: ["..#..", ...], resolution: m, origin: [x, y]}``: an inline text
          grid, top row first (``#``/``.`` or ``1``/``0``, see :mod:`.formats.text`).
    base_dir : str or os.PathLike
        Folder that relative paths are resolved against (the scenario file's folder).
    where : str
        Name of the field in messages.

    Raises
    ------
    ScenarioError
        A malformed entry; the message names the field (``map.rows[3]: ...``).
    MapFormatError
        The referenced file is malformed (names the file and line).

    Examples
    --------
    >>> g = map_from_spec({"rows": ["..#", "..."], "resolution": 0.5}, ".")
    >>> g.occupancy.astype(int).tolist(), g.resolution
    ([[0, 0, 0], [0, 0, 1]], 0.5)
    >>> map_from_spec({"rows": ["..#", ".x."]}, ".")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    usvplan.errors.ScenarioError: map.rows[1]: column 2: bad character 'x' ...
    """
    if isinstance(spec, str | os.PathLike):
        return _load_spec_file(spec, {}, base_dir, where)
    if not isinstance(spec, Mapping):
        raise ScenarioError(
            f"{where}: expected a file path or a mapping with 'file' or 'rows', "
            f"got {type(spec).__name__}"
        )
    sources = [key for key in ("file", "rows") if key in spec]
    if len(sources) != 1:
        raise ScenarioError(
            f"{where}: give exactly one of 'file' or 'rows', got {sources or 'none'}"
        )
    geometry = {key: spec[key] for key in _SPEC_GEOMETRY if key in spec}
    _check_spec_geometry(geometry, where)
    if sources[0] == "rows":
        _reject_unknown_keys(spec, ("rows", *_SPEC_GEOMETRY), where)
        grid = _rows_to_grid(spec["rows"], where)
        return _with_geometry(grid, geometry.get("resolution"), geometry.get("origin"))
    path = spec["file"]
    if not isinstance(path, str) or not path.strip():
        raise ScenarioError(f"{where}.file: expected a file path (string), got {path!r}")
    fmt_name = spec.get("format")
    if fmt_name is not None and fmt_name not in FORMATS:
        raise ScenarioError(
            f"{where}.format: unknown map format {fmt_name!r} (known: {', '.join(FORMATS.names())})"
        )
    try:
        fmt = detect_format(path, fmt_name)
    except MapFormatError as exc:
        raise ScenarioError(f"{where}.file: {exc}") from None
    _reject_unknown_keys(spec, ("file", "format", *_SPEC_GEOMETRY, *fmt.read_options()), where)
    options = {k: v for k, v in spec.items() if k != "file"}
    return _load_spec_file(path, options, base_dir, f"{where}.file")


def _reject_unknown_keys(spec: Mapping, allowed: tuple[str, ...], where: str) -> None:
    for key in spec:
        if key not in allowed:
            raise ScenarioError(f"{where}.{key}: unknown key (allowed: {', '.join(allowed)})")


def _check_spec_geometry(geometry: Mapping[str, object], where: str) -> None:
    checks = {"resolution": check_resolution, "origin": check_origin}
    for key, value in geometry.items():
        try:
            checks[key](value)
        except MapFormatError as exc:
            raise ScenarioError(f"{where}.{key}: {exc}") from None


def _rows_to_grid(rows: object, where: str) -> GridMap:
    if not isinstance(rows, list | tuple) or not rows:
        raise ScenarioError(f"{where}.rows: expected a non-empty list of strings, got {rows!r}")
    try:
        return GridMap(text.rows_to_occupancy(rows))
    except text.RowError as exc:
        column = f"column {exc.column}: " if exc.column is not None else ""
        raise ScenarioError(f"{where}.rows[{exc.row}]: {column}{exc}") from None


def _load_spec_file(
    path: str | os.PathLike[str], options: dict[str, Any], base_dir: object, field: str
) -> GridMap:
    full = Path(base_dir) / Path(path)
    try:
        return load_map(full, **options)
    except ParameterError as exc:
        raise ScenarioError(f"{field}: {exc}") from None
    except OSError as exc:
        raise ScenarioError(f"{field}: cannot read {full}: {exc.strerror or exc}") from None
