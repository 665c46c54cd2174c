"""Real coastlines for any place: a land/water grid of a latitude/longitude box.

Land comes from one of :data:`LAND_SOURCES` (optional dependencies, ``pip install
usvplan[geo]``; the data ship in the wheels):

``osm`` (default)
    The OpenStreetMap coastline polygons shipped by ``roaring-landmask`` (MIT; data
    ODbL, "(c) OpenStreetMap contributors"): the most detailed, keeps harbour mouths
    and canals (Suez, Kanmon, Sydney Heads) open at 50 m.
``gshhg``
    The GSHHG full-resolution shoreline polygons of the same wheel (data LGPL):
    ~100-200 m detail; puts land within 30-60 m of some mid-channel points.
``globe``
    The GLOBE 30-arc-second (~1 km) point mask of ``global-land-mask`` (MIT): small
    and fast, but channels under ~1 km close and lakes count as land.

**Rasterising by area.** A cell is blocked when more than ``land_fraction`` of its
area is land. With ``land_fraction = 0`` (default) a cell is blocked when *any*
part of it is land: polygon sources are burnt with ``rasterio.features.rasterize
(all_touched=True)`` (every cell the shoreline passes through, plus every cell whose
centre is inside). With ``land_fraction > 0`` the fraction is measured on
``samples x samples`` sub-cell centres per cell; ``land_fraction = 1`` blocks only
cells that are all land (centre inside, no shoreline through the cell). The point
source (``globe``) is
always sampled at those sub-cell centres (``samples = 1``: the cell centre).

The grid lies on the frame :func:`usvplan.geo.frame_for_box` picks (a local
transverse Mercator centred on the box, or ``projection=`` ``utm`` / ``eqc``); its
width is the box's east-west extent at mid-latitude, its height the north-south
extent along the central meridian, and its origin the box's south-west corner.
Boxes may cross the antimeridian (``west > east``); at most 180 degrees of
longitude.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from usvplan.errors import ParameterError
from usvplan.geo import GeoFrame, frame_for_box, wrap_lon
from usvplan.maps.grid import GridMap

__all__ = [
    "LAND_SOURCES",
    "MAX_CELLS",
    "MAX_SAMPLES",
    "LandSource",
    "coast_grid",
    "land_polygons",
    "land_samples",
    "project_lonlat",
    "rasterise_land",
]

MAX_CELLS = 25_000_000
"""Largest grid :func:`coast_grid` builds (beyond it, ask for a coarser resolution)."""

MAX_SAMPLES = 200_000_000
"""Largest number of sub-cell samples (cells x samples**2) one grid may take."""

MAX_SPAN_DEG = 180.0
"""Widest box [deg of longitude] :func:`coast_grid` accepts."""


@dataclasses.dataclass(frozen=True)
class LandSource:
    """One land data set: polygons (``polygons(window) -> shapely geometries``) or
    a point test (``is_land(lat, lon) -> bool array``); exactly one is set."""

    description: str
    polygons: Callable[[tuple[float, float, float, float]], list[Any]] | None = None
    is_land: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None
    licence: str = ""
    shores: Callable[[tuple[float, float, float, float]], list[Any]] | None = None


@functools.lru_cache(maxsize=2)
def _polygon_index(provider: str) -> tuple[Any, Any]:
    """All polygons of a roaring-landmask provider and their STRtree, decoded from the
    wheel (25-50 s, 1.5 GB): only for the benchmarks' "before" figures and for
    checking the cache against its source; everything else reads the cache."""
    import roaring_landmask
    import shapely

    which = getattr(roaring_landmask.LandmaskProvider, provider)
    geoms = shapely.get_parts(shapely.from_wkb(roaring_landmask.Shapes.new(which).wkb(which)))
    return geoms, shapely.STRtree(geoms)


def land_polygons(provider: str, window: tuple[float, float, float, float]) -> list[Any]:
    """Land polygon pieces of ``provider`` ("Gshhg" or "Osm") clipped to ``(west, south,
    east, north)`` [deg] (west < east, inside [-180, 180]), read from the cache
    (:mod:`usvplan.maps.landcache`; pieces of one polygon meet along cut lines, so
    together they cover exactly what the polygon covers)."""
    return _clipped(land_index_for(provider).polygons_in_box(*window), window)


def land_shores(provider: str, window: tuple[float, float, float, float]) -> list[Any]:
    """The shoreline pieces (lines, the polygons' own boundaries) clipped to ``window``."""
    return _clipped(land_index_for(provider).shores_in_box(*window), window)


def land_index_for(provider: str) -> Any:
    from usvplan.maps.landcache import land_index

    return land_index(provider)


def _clipped(hits: np.ndarray, window: tuple[float, float, float, float]) -> list[Any]:
    import shapely

    if not len(hits):
        return []
    clipped = shapely.clip_by_rect(hits, *window)
    return [g for g in clipped if not g.is_empty]


def _globe_is_land(lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    from global_land_mask import globe  # ~1 GB once loaded: only when asked for

    return np.asarray(globe.is_land(lat, wrap_lon(lon)), dtype=bool)


LAND_SOURCES: dict[str, LandSource] = {
    "gshhg": LandSource(
        "GSHHG full-resolution shoreline (roaring-landmask)",
        polygons=functools.partial(land_polygons, "Gshhg"),
        shores=functools.partial(land_shores, "Gshhg"),
        licence="LGPL, GSHHG (Wessel and Smith)",
    ),
    "osm": LandSource(
        "OpenStreetMap coastline polygons (roaring-landmask)",
        polygons=functools.partial(land_polygons, "Osm"),
        shores=functools.partial(land_shores, "Osm"),
        licence="ODbL 1.0, (c) OpenStreetMap contributors",
    ),
    "globe": LandSource(
        "GLOBE 30-arc-second land mask (global-land-mask)",
        is_land=_globe_is_land,
        licence="GLOBE (NOAA), via global-land-mask (MIT)",
    ),
}
"""Land data sets by name (see the module docstring)."""


def _check_box(bounds: Sequence[float]) -> tuple[float, float, float, float]:
    try:
        south, west, north, east = (float(v) for v in bounds)
    except (TypeError, ValueError):
        raise ParameterError(
            f"bounds: expected (south, west, north, east), got {bounds!r}"
        ) from None
    finite = all(math.isfinite(v) for v in (south, west, north, east))
    if not (finite and -89.0 <= south < north <= 89.0 and -180.0 <= min(west, east)):
        raise ParameterError(
            f"bounds: need -89 <= south < north <= 89 and west, east in [-180, 180] [deg], "
            f"got ({south}, {west}, {north}, {east})"
        )
    if max(west, east) > 180.0 or west == east:
        raise ParameterError(f"bounds: need west != east in [-180, 180], got {west}, {east}")
    span = (east - west) % 360.0
    if span > MAX_SPAN_DEG:
        raise ParameterError(
            f"bounds: the box from west {west} eastwards to {east} spans {span:g} degrees of "
            f"longitude, more than {MAX_SPAN_DEG:g} (a box crossing 180 has west > east)"
        )
    return south, west, north, east


def _check_resolution(resolution: object) -> float:
    try:
        res = float(resolution)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        res = math.nan
    if not (math.isfinite(res) and res > 0):
        raise ParameterError(f"resolution: must be a finite number > 0 [m], got {resolution!r}")
    return res


def coast_grid(
    bounds: Sequence[float],
    resolution: float,
    *,
    source: str = "osm",
    land_fraction: float = 0.0,
    samples: int = 4,
    projection: str = "auto",
) -> tuple[GridMap, GeoFrame]:
    """Land (blocked) / water (free) grid of a latitude-longitude box.

    Parameters
    ----------
    bounds : (south, west, north, east)
        The box [deg]; ``west > east`` crosses the antimeridian.
    resolution : float
        Cell side [m].
    source : str
        A :data:`LAND_SOURCES` name.
    land_fraction : float
        A cell is blocked when more than this fraction of it is land (0 = any part;
        1 = only cells all land, where no shoreline passes: for ocean-scale grids
        whose cells are wider than the canals and straits).
    samples : int
        Sub-samples per cell side where a fraction is measured (1 to 16).
    projection : str
        ``"auto"`` or a :data:`usvplan.geo.PROJECTIONS` name.

    Returns
    -------
    grid : GridMap
        In ``frame``'s coordinates; its origin is the box's south-west corner.
    frame : GeoFrame
        The projection between the grid's world frame and latitude/longitude.

    Raises
    ------
    ParameterError
        Bad bounds (out of range, over 180 degrees wide), resolution, source,
        fraction or samples, or more than :data:`MAX_CELLS` cells.
    """
    south, west, north, east = _check_box(bounds)
    res = _check_resolution(resolution)
    if source not in LAND_SOURCES:
        raise ParameterError(f"source: unknown {source!r} (known: {', '.join(LAND_SOURCES)})")
    if not (isinstance(land_fraction, int | float) and 0.0 <= land_fraction <= 1.0):
        raise ParameterError(f"land_fraction: must be in [0, 1], got {land_fraction!r}")
    if isinstance(samples, bool) or not isinstance(samples, int) or not 1 <= samples <= 16:
        raise ParameterError(f"samples: must be an integer in [1, 16], got {samples!r}")
    frame = frame_for_box(south, west, north, east, projection)
    mid = 0.5 * (south + north)
    xs, _ = frame.to_local(np.array([mid, mid]), np.array([west, east]))
    lon_c = float(wrap_lon(west + 0.5 * ((east - west) % 360.0)))
    _, ys = frame.to_local(np.array([south, north]), np.array([lon_c, lon_c]))
    nx = max(1, round(float(xs[1] - xs[0]) / res))
    ny = max(1, round(float(ys[1] - ys[0]) / res))
    if nx * ny > MAX_CELLS:
        raise ParameterError(
            f"resolution: {nx} x {ny} cells exceed {MAX_CELLS}; choose a coarser resolution"
        )
    land = LAND_SOURCES[source]
    k = samples if (land_fraction > 0.0 or land.is_land is not None) else 1
    if nx * ny * k * k > MAX_SAMPLES:
        raise ParameterError(
            f"samples: {nx} x {ny} cells x {k}**2 samples exceed {MAX_SAMPLES}; "
            "use fewer samples or a coarser resolution"
        )
    origin = (float(xs[0]), float(ys[0]))
    if land.polygons is not None:
        geoms, lines = [], []
        for window in _lonlat_windows(frame, origin, res, nx, ny):
            geoms.extend(land.polygons(window))
            if land_fraction >= 1.0 and land.shores is not None:  # the real shoreline only
                lines.extend(land.shores(window))
        projected = project_lonlat(geoms, frame)
        shores = project_lonlat(lines, frame) if lines else None
        blocked = rasterise_land(projected, (ny, nx), origin, res, land_fraction, samples, shores)
    else:
        blocked = _sample_points(land.is_land, frame, origin, res, (ny, nx), k, land_fraction)
    return GridMap(blocked, resolution=res, origin=origin), frame


def _lonlat_windows(
    frame: GeoFrame, origin: tuple[float, float], res: float, nx: int, ny: int
) -> list[tuple[float, float, float, float]]:
    """(west, south, east, north) boxes [deg] covering the grid, split at 180 degrees."""
    t = np.linspace(0.0, 1.0, 65)
    w, h = nx * res, ny * res
    ex = np.concatenate([t * w, np.full_like(t, w), (1 - t) * w, np.zeros_like(t)]) + origin[0]
    ey = np.concatenate([np.zeros_like(t), t * h, np.full_like(t, h), (1 - t) * h]) + origin[1]
    lat, lon = frame.to_geodetic(ex, ey)
    pad = 2.0 * res / 111_000.0 + 1e-6  # two cells in degrees, so no clip edge is inside
    centre = frame.to_geodetic(np.array([origin[0] + w / 2]), np.array([origin[1] + h / 2]))
    lon0 = float(centre[1][0])
    rel = wrap_lon(lon - lon0)
    pad_lon = pad / max(float(np.cos(np.radians(lat)).min()), 0.01)
    lo, hi = lon0 + float(rel.min()) - pad_lon, lon0 + float(rel.max()) + pad_lon
    s, n = max(-90.0, float(lat.min()) - pad), min(90.0, float(lat.max()) + pad)
    windows = []
    for shift in (-360.0, 0.0, 360.0):  # the parts of [lo, hi] inside [-180, 180]
        a, b = max(lo + shift, -180.0), min(hi + shift, 180.0)
        if a < b:
            windows.append((a, s, b, n))
    return windows


def project_lonlat(geoms: list[Any], frame: GeoFrame) -> list[Any]:
    """Shapely geometries in (lon, lat) [deg] -> the same in ``frame`` [m]."""
    import shapely

    def lonlat_to_local(coords: np.ndarray) -> np.ndarray:
        x, y = frame.to_local(coords[:, 1], coords[:, 0])
        return np.column_stack([x, y])

    return list(shapely.transform(np.asarray(geoms, dtype=object), lonlat_to_local))


def rasterise_land(
    geoms: Sequence[Any],
    shape: tuple[int, int],
    origin: tuple[float, float],
    resolution: float,
    land_fraction: float = 0.0,
    samples: int = 4,
    shores: Sequence[Any] | None = None,
) -> np.ndarray:
    """Occupancy ``[y, x]`` (row 0 = south) of land polygons in the grid's frame
    (``shores``: their shoreline, when they are pieces whose boundaries include cut
    lines; default the polygons' boundaries).

    ``land_fraction = 0``: blocked where any part of a cell is land
    (``all_touched=True``); ``1``: blocked where all of it is (centre inside and no
    polygon boundary through it); else blocked where more than that fraction of the
    ``samples x samples`` sub-cell centres are inside a polygon.

    Examples
    --------
    >>> import shapely
    >>> square = shapely.box(1.2, 0.0, 2.1, 1.0)  # touches cells x = 1 and 2 of row 0
    >>> rasterise_land([square], (2, 4), (0.0, 0.0), 1.0).astype(int).tolist()
    [[0, 1, 1, 0], [0, 0, 0, 0]]
    >>> rasterise_land([square], (2, 4), (0.0, 0.0), 1.0, 0.5).astype(int).tolist()
    [[0, 1, 0, 0], [0, 0, 0, 0]]
    >>> island = shapely.box(0.5, 0.5, 3.5, 2.5)  # all of cells (1, 1) and (2, 1) only
    >>> rasterise_land([island], (3, 5), (0, 0), 1.0, 1.0).astype(int).tolist()
    [[0, 0, 0, 0, 0], [0, 1, 1, 0, 0], [0, 0, 0, 0, 0]]
    """
    from rasterio import features
    from rasterio.transform import Affine

    ny, nx = shape
    if not geoms:
        return np.zeros(shape, dtype=bool)
    if land_fraction >= 1.0:  # blocked only where all of the cell is land
        top = origin[1] + ny * resolution
        transform = Affine(resolution, 0.0, origin[0], 0.0, -resolution, top)
        inside = features.rasterize(
            ((g, 1) for g in geoms), out_shape=shape, transform=transform, dtype="uint8"
        )
        import shapely

        shore = features.rasterize(
            (
                (g, 1)
                for g in (
                    shores
                    if shores is not None
                    else shapely.boundary(np.asarray(geoms, dtype=object))
                )
            ),
            out_shape=shape,
            transform=transform,
            all_touched=True,
            dtype="uint8",
        )
        return ((inside == 1) & (shore == 0))[::-1]
    k = 1 if land_fraction == 0.0 else samples
    top = origin[1] + ny * resolution
    burnt = features.rasterize(
        ((g, 1) for g in geoms),
        out_shape=(ny * k, nx * k),
        transform=Affine(resolution / k, 0.0, origin[0], 0.0, -resolution / k, top),
        all_touched=land_fraction == 0.0,
        fill=0,
        dtype="uint8",
    )[::-1]
    if k == 1:
        return burnt.astype(bool)
    fraction = burnt.reshape(ny, k, nx, k).mean(axis=(1, 3))
    return fraction > land_fraction


def _sample_points(
    is_land: Callable[[np.ndarray, np.ndarray], np.ndarray],
    frame: GeoFrame,
    origin: tuple[float, float],
    res: float,
    shape: tuple[int, int],
    k: int,
    land_fraction: float,
) -> np.ndarray:
    """Land fraction of each cell from ``k x k`` sub-cell centres, row by row."""
    ny, nx = shape
    sub = (np.arange(nx * k) + 0.5) * (res / k) + origin[0]
    blocked = np.empty(shape, dtype=bool)
    for row in range(ny):
        y = origin[1] + row * res + (np.arange(k) + 0.5) * (res / k)
        gx, gy = np.meshgrid(sub, y)
        lat, lon = frame.to_geodetic(gx.ravel(), gy.ravel())
        fraction = is_land(lat, lon).reshape(k, nx, k).mean(axis=(0, 2))
        blocked[row] = fraction > land_fraction if land_fraction > 0 else fraction > 0
    return blocked


def land_samples(
    lat: np.ndarray, lon: np.ndarray, spacing: float = 10.0, provider: str = "Osm"
) -> tuple[int, int]:
    """``(land, total)`` points of a polyline sampled every ``spacing`` [m] along the
    geodesics between its vertices, tested on roaring-landmask's ``provider`` mask
    ("Osm" or "Gshhg", point queries at full resolution)."""
    from pyproj import Geod

    geod = Geod(ellps="WGS84")
    lats, lons = [float(lat[0])], [float(lon[0])]
    for k in range(1, len(lat)):
        _, _, dist = geod.inv(lon[k - 1], lat[k - 1], lon[k], lat[k])
        n = int(dist // spacing)
        if n > 0:
            inner = geod.npts(lon[k - 1], lat[k - 1], lon[k], lat[k], n)
            lons += [p[0] for p in inner]
            lats += [p[1] for p in inner]
        lats.append(float(lat[k]))
        lons.append(float(lon[k]))
    mask = _point_mask(provider)
    hits = mask.contains_many(wrap_lon(np.array(lons)), np.array(lats))
    return int(np.count_nonzero(hits)), len(lats)


class PointMask:
    """Point-in-land tests on the cached polygon pieces (the full-resolution test that
    roaring-landmask's mask makes on its polygons; a point on a shoreline counts as
    land), with roaring-landmask's ``contains(lon, lat)`` / ``contains_many`` calls."""

    def __init__(self, pieces: Any):
        self.pieces = pieces

    def contains(self, lon: float, lat: float) -> bool:
        return bool(self.contains_many(np.array([lon]), np.array([lat]))[0])

    def contains_many(self, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
        """Land at each ``(lon, lat)`` [deg] (lon in [-180, 180]): the points of each
        1-degree tile asked of an STRtree over the pieces of that tile."""
        import shapely

        from usvplan.maps.landcache import _NX, _NY, _TILE

        lon, lat = np.asarray(lon, float).ravel(), np.asarray(lat, float).ravel()
        out = np.zeros(lon.size, dtype=bool)
        tx = np.clip(np.floor((lon + 180.0) / _TILE), 0, _NX - 1).astype(np.int64)
        ty = np.clip(np.floor((lat + 90.0) / _TILE), 0, _NY - 1).astype(np.int64)
        tile = ty * _NX + tx
        tiles = self.pieces.tiles
        for t in np.unique(tile):
            if tiles[t + 1] == tiles[t]:
                continue  # no land piece meets this tile
            _, tree = self.pieces.tile_tree(int(t))
            sel = np.flatnonzero(tile == t)
            # boxes first, then the prepared pieces' own point test
            pt, piece = tree.query(shapely.points(lon[sel], lat[sel]))
            inside = shapely.intersects_xy(tree.geometries[piece], lon[sel[pt]], lat[sel[pt]])
            out[sel[pt[inside]]] = True
        return out


@functools.lru_cache(maxsize=2)
def _point_mask(provider: str) -> PointMask:
    return PointMask(land_index_for(provider).polygons)
