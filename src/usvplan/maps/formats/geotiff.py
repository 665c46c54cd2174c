"""GeoTIFF maps through ``rasterio`` (optional dependency ``usvplan[geo]``).

Band 1 holds the occupancy: non-zero = blocked, 0 = free; a pixel equal to the
band's nodata value is unknown (blocked unless ``unknown="free"``). The affine
transform gives the resolution (square pixels, no rotation; anything else is
refused) and the origin (the lower-left corner [m]); the CRS, if any, is read by
:func:`usvplan.maps.georef.load_frame`. Written files are single-band ``uint8``
(1 = blocked, 0 = free), LZW-compressed, with the CRS given to :func:`write_geotiff`.

A TIFF without a georeference (no CRS, identity transform), or any TIFF where
rasterio is not installed, is read as a plain image (:func:`.image.read_image`:
dark = blocked), as before GeoTIFF support.
"""

from __future__ import annotations

import math
import os

import numpy as np

from usvplan._atomic import atomic_write_bytes
from usvplan.errors import MapFormatError
from usvplan.maps.formats.image import check_unknown, read_image
from usvplan.maps.grid import GridMap

__all__ = ["GEOTIFF_SUFFIXES", "read_geotiff", "read_geotiff_crs", "write_geotiff"]

GEOTIFF_SUFFIXES = (".tif", ".tiff")


def _open(path: str | os.PathLike[str]):
    import warnings

    import rasterio
    from rasterio.errors import NotGeoreferencedWarning, RasterioIOError

    warnings.filterwarnings("ignore", category=NotGeoreferencedWarning)

    if not os.path.exists(path):
        raise FileNotFoundError(2, "No such file or directory", str(path))
    try:
        return rasterio.open(path)
    except RasterioIOError as exc:
        raise MapFormatError(f"not a readable GeoTIFF: {exc}", path) from None


def read_geotiff(path: str | os.PathLike[str], *, unknown: str = "blocked") -> GridMap:
    """Read band 1 of a GeoTIFF as an occupancy grid (non-zero = blocked).

    Raises
    ------
    MapFormatError
        Not a raster, rotated or non-square pixels, or no band.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "g.tif"
    >>> g = GridMap(np.eye(2, dtype=bool), resolution=50.0, origin=(1000.0, 2000.0))
    >>> write_geotiff(g, p, crs="EPSG:32610")
    >>> read_geotiff(p) == g, read_geotiff_crs(p)
    (True, 'EPSG:32610')
    """
    blocked_unknown = check_unknown(unknown)
    try:
        import rasterio  # noqa: F401
    except ImportError:  # pragma: no cover - depends on the installation
        return read_image(path, unknown=unknown)
    with _open(path) as ds:
        if ds.crs is None and ds.transform.is_identity:
            return read_image(path, unknown=unknown)
        if ds.count < 1:
            raise MapFormatError("the raster has no band", path)
        t = ds.transform
        if t.b != 0.0 or t.d != 0.0:
            raise MapFormatError("rotated rasters are not supported", path)
        if not math.isclose(abs(t.a), abs(t.e), rel_tol=1e-9) or t.a <= 0:
            raise MapFormatError(f"pixels must be square, got {t.a} x {abs(t.e)}", path)
        band = ds.read(1)
        nodata = ds.nodata
    values = band if t.e < 0 else band[::-1]  # now top row first
    unknown_cells = (
        (np.isnan(values) if nodata is not None and math.isnan(nodata) else values == nodata)
        if nodata is not None
        else np.zeros(values.shape, dtype=bool)
    )
    with np.errstate(invalid="ignore"):
        blocked = (values != 0) & ~unknown_cells
    blocked |= unknown_cells & blocked_unknown
    bottom = t.f + t.e * values.shape[0] if t.e < 0 else t.f
    return GridMap(blocked[::-1], resolution=float(t.a), origin=(float(t.c), float(bottom)))


def read_geotiff_crs(path: str | os.PathLike[str]) -> str | None:
    """The file's CRS as ``EPSG:n`` where it has one, else WKT; ``None`` if absent."""
    with _open(path) as ds:
        crs = ds.crs
    if crs is None:
        return None
    epsg = crs.to_epsg()
    return f"EPSG:{epsg}" if epsg is not None else crs.to_wkt()


def write_geotiff(grid: GridMap, path: str | os.PathLike[str], *, crs: str | None = None) -> None:
    """Write ``grid`` as a one-band ``uint8`` GeoTIFF (1 = blocked), atomically."""
    from rasterio.io import MemoryFile
    from rasterio.transform import Affine

    h, res = grid.height, grid.resolution
    transform = Affine(res, 0.0, grid.origin[0], 0.0, -res, grid.origin[1] + h * res)
    profile = {
        "driver": "GTiff",
        "width": grid.width,
        "height": h,
        "count": 1,
        "dtype": "uint8",
        "transform": transform,
        "compress": "lzw",
    }
    if crs is not None:
        profile["crs"] = crs
    with MemoryFile() as memory:
        with memory.open(**profile) as ds:
            ds.write(grid.occupancy[::-1].astype(np.uint8), 1)
        data = memory.read()
    atomic_write_bytes(path, data)
