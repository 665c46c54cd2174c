"""Vector charts to grids: land and depth polygons through pyogrio/GDAL and shapely.

Any vector file GDAL reads (GeoJSON, Shapefile, GeoPackage, IHO S-57 ENC cells
``.000``, ...) in any CRS. Which features count:

- files with several layers (S-57, GeoPackage): layer ``LNDARE`` is land; layers
  ``DEPARE`` (depth areas) and ``DRGARE`` (dredged areas) are water whose shallowest
  depth is the attribute ``DRVAL1`` [m] (negative: dries at low water);
- a file with one layer: depth areas if it has a ``DRVAL1`` column, else land.

With ``min_depth`` [m] (the vessel's draught plus a margin) a depth area with
``DRVAL1 < min_depth`` (or no ``DRVAL1``) is blocked, and where a chart has depth
areas, any place they do not cover is blocked too (not surveyed). Polygons are
rasterised with :func:`usvplan.maps.coast.rasterise_land` (``rasterio.features``;
a cell is blocked when any part of it is blocked, or above ``land_fraction``).
Point and line features (soundings, depth contours) are ignored. The grid lies on
:func:`usvplan.geo.frame_for_box` of the chart's extent (or the ``bounds`` given).
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from usvplan.errors import MapFormatError, ParameterError
from usvplan.geo import GeoFrame, frame_for_box
from usvplan.maps.coast import MAX_CELLS, project_lonlat, rasterise_land
from usvplan.maps.grid import GridMap

__all__ = ["DEPTH_LAYERS", "LAND_LAYERS", "Chart", "chart_grid", "read_chart"]

LAND_LAYERS = ("LNDARE",)
DEPTH_LAYERS = ("DEPARE", "DRGARE")


@dataclasses.dataclass(frozen=True)
class Chart:
    """Polygons of a chart in WGS-84 (lon, lat): land, and depth areas with ``DRVAL1``."""

    land: list[Any]
    depth_areas: list[Any]
    drval1: np.ndarray  # [m], NaN where the attribute is missing

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(south, west, north, east)`` [deg] of every polygon."""
        import shapely

        geoms = [*self.land, *self.depth_areas]
        if not geoms:
            raise MapFormatError("the chart has no land or depth polygons")
        west, south, east, north = shapely.total_bounds(np.asarray(geoms, dtype=object))
        return float(south), float(west), float(north), float(east)


def _polygons_wgs84(path: str | os.PathLike[str], layer: str | None, column: str | None):
    """Polygons of a layer in lon/lat and the values of ``column`` (NaN if absent)."""
    import pyogrio
    import shapely
    from pyproj import CRS, Transformer

    columns = [column] if column else []
    meta, _, wkb, fields = pyogrio.raw.read(path, layer=layer, columns=columns)
    geoms = shapely.from_wkb(wkb) if wkb is not None else np.array([], dtype=object)
    values = (
        np.asarray(fields[0], dtype=float)
        if column and len(fields)
        else np.full(len(geoms), np.nan)
    )
    crs = meta.get("crs")
    if crs and not CRS.from_user_input(crs).equals(CRS.from_epsg(4326), ignore_axis_order=True):
        to_wgs84 = Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
        geoms = shapely.transform(geoms, lambda c: np.column_stack(to_wgs84.transform(*c.T)))
    kind = shapely.get_type_id(geoms)
    polygonal = (kind == 3) | (kind == 6)  # Polygon, MultiPolygon
    return list(geoms[polygonal]), values[polygonal]


def read_chart(path: str | os.PathLike[str]) -> Chart:
    """Read the land and depth polygons of a vector chart (see the module docstring).

    Raises
    ------
    MapFormatError
        GDAL cannot read the file, or it has no layer usvplan knows.
    """
    import pyogrio
    from pyogrio.errors import DataSourceError

    if not os.path.exists(path):
        raise FileNotFoundError(2, "No such file or directory", str(path))
    from usvplan.limits import check_file_size

    check_file_size(path, "MAX_CHART_BYTES", MapFormatError)  # before GDAL opens it
    try:
        layers = [str(name) for name, _ in pyogrio.list_layers(path)]
    except DataSourceError as exc:
        raise MapFormatError(f"not a vector chart GDAL reads: {exc}", path) from None
    _check_feature_counts(path, layers)
    land, depth, drval = [], [], []
    if len(layers) == 1:
        columns = [c.upper() for c in pyogrio.read_info(path, layer=layers[0])["fields"]]
        if "DRVAL1" in columns:
            name = pyogrio.read_info(path, layer=layers[0])["fields"][columns.index("DRVAL1")]
            geoms, values = _polygons_wgs84(path, layers[0], str(name))
            depth, drval = geoms, [values]
        else:
            land = _polygons_wgs84(path, layers[0], None)[0]
    else:
        by_name = {name.upper(): name for name in layers}
        for wanted in LAND_LAYERS:
            if wanted in by_name:
                land += _polygons_wgs84(path, by_name[wanted], None)[0]
        for wanted in DEPTH_LAYERS:
            if wanted in by_name:
                geoms, values = _polygons_wgs84(path, by_name[wanted], "DRVAL1")
                depth += geoms
                drval.append(values)
        if not any(name in by_name for name in (*LAND_LAYERS, *DEPTH_LAYERS)):
            known = ", ".join((*LAND_LAYERS, *DEPTH_LAYERS))
            raise MapFormatError(f"no chart layer ({known}) among {layers}", path)
    values = np.concatenate(drval) if drval else np.zeros(0)
    return Chart(land=land, depth_areas=depth, drval1=values)


def _check_feature_counts(path: str | os.PathLike[str], layers: list[str]) -> None:
    """Refuse a chart layer above :data:`usvplan.limits.MAX_CHART_FEATURES` from its
    feature count (GDAL's header or index), before any geometry is read."""
    import pyogrio

    from usvplan.limits import check_count

    wanted = {name.upper() for name in (*LAND_LAYERS, *DEPTH_LAYERS)}
    for layer in layers:
        if len(layers) == 1 or layer.upper() in wanted:
            count = pyogrio.read_info(path, layer=layer)["features"]
            where = f"{os.fspath(path)}: layer {layer}"
            check_count(where, count, "MAX_CHART_FEATURES", "features", MapFormatError)


def chart_grid(
    chart: Chart,
    resolution: float,
    *,
    min_depth: float | None = None,
    bounds: Sequence[float] | None = None,
    land_fraction: float = 0.0,
    projection: str = "auto",
) -> tuple[GridMap, GeoFrame]:
    """Occupancy grid of a :class:`Chart`: land and water shallower than ``min_depth``.

    Parameters
    ----------
    chart : Chart
    resolution : float
        Cell side [m].
    min_depth : float, optional
        Least depth [m] the vessel needs; ``None`` ignores depths (land only).
    bounds : (south, west, north, east), optional
        The box [deg]; default the chart's extent.
    land_fraction : float
        A cell is blocked when more than this fraction of it is blocked (0 = any part).
    projection : str
        ``"auto"`` or a :data:`usvplan.geo.PROJECTIONS` name.

    Examples
    --------
    >>> import shapely
    >>> land = [shapely.box(0.0, 0.0, 0.001, 0.002)]  # lon/lat degrees
    >>> deep = [shapely.box(0.001, 0.0, 0.002, 0.002), shapely.box(0.002, 0.0, 0.003, 0.002)]
    >>> chart = Chart(land, deep, np.array([10.0, 1.0]))
    >>> g, _ = chart_grid(chart, 111.32, min_depth=2.0, land_fraction=0.5)
    >>> g.occupancy.astype(int).tolist()  # land, 10 m deep, 1 m deep
    [[1, 0, 1], [1, 0, 1]]
    >>> chart_grid(chart, 111.32, land_fraction=0.5)[0].occupancy.astype(int).tolist()
    [[1, 0, 0], [1, 0, 0]]
    """
    if not (isinstance(resolution, int | float) and math.isfinite(resolution) and resolution > 0):
        raise ParameterError(f"resolution: must be a finite number > 0 [m], got {resolution!r}")
    if min_depth is not None and not (
        isinstance(min_depth, int | float) and math.isfinite(min_depth)
    ):
        raise ParameterError(f"min_depth: must be a finite number [m], got {min_depth!r}")
    south, west, north, east = bounds if bounds is not None else chart.bounds
    frame = frame_for_box(south, west, north, east, projection)
    xs, ys = frame.to_local(np.array([south, north, south, north]), np.array([west, east] * 2))
    x0, y0 = float(xs.min()), float(ys.min())
    nx = max(1, math.ceil((float(xs.max()) - x0) / resolution - 1e-9))
    ny = max(1, math.ceil((float(ys.max()) - y0) / resolution - 1e-9))
    if nx * ny > MAX_CELLS:
        raise ParameterError(f"resolution: {nx} x {ny} cells exceed {MAX_CELLS}")
    blocked_geoms = list(chart.land)
    if min_depth is not None:
        shallow = ~(chart.drval1 >= min_depth)  # NaN (no DRVAL1) counts as shallow
        blocked_geoms += [g for g, s in zip(chart.depth_areas, shallow, strict=True) if s]
    projected = _project(blocked_geoms, frame)
    blocked = rasterise_land(projected, (ny, nx), (x0, y0), resolution, land_fraction)
    if min_depth is not None and chart.depth_areas:
        surveyed = rasterise_land(
            _project(chart.depth_areas, frame), (ny, nx), (x0, y0), resolution, 0.5, 4
        )
        uncovered = ~surveyed & ~rasterise_land(
            _project(list(chart.land), frame), (ny, nx), (x0, y0), resolution, 0.5, 4
        )
        blocked |= uncovered
    return GridMap(blocked, resolution=resolution, origin=(x0, y0)), frame


def _project(geoms: list[Any], frame: GeoFrame) -> list[Any]:
    return project_lonlat(geoms, frame) if geoms else []
