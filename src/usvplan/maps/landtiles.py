"""Land masks of latitude/longitude lattices, for ocean-scale grids at any detail.

:func:`lattice_land` burns the full-resolution coastline polygons of a
``roaring-landmask`` provider into a window of a regular latitude/longitude lattice
(cells ``dlon x dlat`` degrees) and returns two masks per cell:

``any``
    some part of the cell is land (``rasterio.features.rasterize(all_touched=True)``
    of the polygons and of the shoreline);
``all``
    the whole cell is land: its centre is inside a polygon and no shoreline passes
    through it. A cell that is not ``all`` land holds some water, so a canal or
    strait narrower than the cell keeps its cells open at a coarse level.

Burning a window of a continent-sized polygon costs time in proportion to its
vertices times the window's rows, so the few polygons with more than
:data:`MAX_PIECE_VERTICES` vertices (Eurasia, Africa, the Americas, Antarctica...)
are cut once per process, quadrant by quadrant, into pieces of at most that many
vertices, and their shorelines likewise (the cut lines are not shoreline: the
shoreline pieces are the polygon's own boundary cut by the same quadrants). The
pieces are found with an STRtree. Windows may run east of 180 degrees (a lattice
anchored west of the antimeridian): the parts past 180 are looked up 360 degrees
west and shifted back.
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import numpy as np

__all__ = ["MAX_PIECE_VERTICES", "LandPieces", "land_pieces", "lattice_land"]

MAX_PIECE_VERTICES = 4000
"""Most vertices of one polygon piece (larger polygons are cut in quadrants)."""


class LandPieces(NamedTuple):
    """Polygon pieces, shoreline pieces (lines) and an STRtree over each."""

    polygons: np.ndarray
    polygon_tree: Any
    shores: np.ndarray
    shore_tree: Any


def _split(geom: Any, box: tuple[float, float, float, float], out: list[Any]) -> None:
    """Append the quadrant pieces of ``geom`` (inside ``box``) to ``out``."""
    import shapely

    if shapely.get_num_coordinates(geom) <= MAX_PIECE_VERTICES:
        out.append(geom)
        return
    west, south, east, north = box
    mx, my = 0.5 * (west + east), 0.5 * (south + north)
    for quad in ((west, south, mx, my), (mx, south, east, my), (west, my, mx, north),
                 (mx, my, east, north)):  # fmt: skip
        part = shapely.clip_by_rect(geom, *quad)
        if not part.is_empty:
            _split(part, quad, out)


@functools.lru_cache(maxsize=2)
def land_pieces(provider: str = "Osm") -> LandPieces:
    """The provider's polygons and shorelines cut into small pieces (once per process;
    ~2.5 s on top of loading the polygons)."""
    import shapely

    from usvplan.maps.coast import _polygon_index

    geoms, _ = _polygon_index(provider)
    big = shapely.get_num_coordinates(geoms) > MAX_PIECE_VERTICES
    polygons: list[Any] = list(geoms[~big])
    shores: list[Any] = list(shapely.boundary(geoms[~big]))
    for geom in geoms[big]:
        _split(geom, geom.bounds, polygons)
        _split(shapely.boundary(geom), geom.bounds, shores)
    poly_arr = np.asarray(polygons, dtype=object)
    shore_arr = np.asarray(shores, dtype=object)
    return LandPieces(poly_arr, shapely.STRtree(poly_arr), shore_arr, shapely.STRtree(shore_arr))


def _window_geoms(tree: Any, geoms: np.ndarray, west: float, south: float, east: float,
                  north: float) -> list[Any]:  # fmt: skip
    """Pieces meeting the window, those found 360 degrees away shifted into it."""
    import shapely

    found: list[Any] = []
    for shift in (-360.0, 0.0, 360.0):
        a, b = max(west + shift, -180.0), min(east + shift, 180.0)
        if a >= b:
            continue
        hits = geoms[tree.query(shapely.box(a, south, b, north))]
        if shift:
            hits = shapely.transform(hits, lambda c, s=shift: c - np.array([s, 0.0]))
        found.extend(hits)
    return found


def lattice_land(
    west: float,
    south: float,
    dlon: float,
    dlat: float,
    shape: tuple[int, int],
    provider: str = "Osm",
    all_land: bool = True,
) -> tuple[np.ndarray, np.ndarray | None]:
    """``(any_land, all_land)`` masks ``[row, col]`` (row 0 = south) of a lattice window
    (``all_land`` ``None`` when not asked for: one rasterisation instead of three).

    Parameters
    ----------
    west, south : float
        The window's south-west corner [deg]; ``west`` may exceed 180 (east of the
        antimeridian, continuing the lattice).
    dlon, dlat : float
        Cell size [deg].
    shape : (int, int)
        ``(rows, cols)``.
    provider : str
        ``"Osm"`` or ``"Gshhg"``.

    Examples
    --------
    The Strait of Gibraltar at Tarifa in 0.05-degree cells: no cell is all land,
    while Tarifa's cells are partly land. Not a doctest, because the first call
    loads the coastline polygons (seconds); ``tests/planning/test_ocean.py`` runs
    such calls::

        any_land, all_land = lattice_land(-5.75, 35.85, 0.05, 0.05, (4, 4))
    """
    import shapely
    from rasterio import features
    from rasterio.transform import Affine

    rows, cols = shape
    east, north = west + cols * dlon, south + rows * dlat
    pieces = land_pieces(provider)
    polys = _window_geoms(pieces.polygon_tree, pieces.polygons, west, south, east, north)
    shores = _window_geoms(pieces.shore_tree, pieces.shores, west, south, east, north)
    transform = Affine(dlon, 0.0, west, 0.0, -dlat, north)

    def burn(geoms: np.ndarray, touched: bool) -> np.ndarray:
        if not len(geoms):
            return np.zeros(shape, dtype=bool)
        out = features.rasterize(
            ((g, 1) for g in geoms), out_shape=shape, transform=transform,
            all_touched=touched, dtype="uint8",
        )  # fmt: skip
        return out[::-1].astype(bool)

    def split_tiny(geoms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Geometries at least a cell wide or tall, and a mask of the cells the
        bounding boxes of the others overlap (each meets at most 2 x 2 cells).
        Rasterising tens of thousands of islets one by one costs seconds;
        an islet smaller than a cell never makes a cell all land."""
        mask = np.zeros(shape, dtype=bool)
        if not len(geoms):
            return geoms, mask
        b = shapely.bounds(geoms)
        tiny = (b[:, 2] - b[:, 0] < dlon) & (b[:, 3] - b[:, 1] < dlat)
        for xs, ys in ((0, 1), (2, 1), (0, 3), (2, 3)):
            ix = np.floor((b[tiny, xs] - west) / dlon).astype(int)
            iy = np.floor((b[tiny, ys] - south) / dlat).astype(int)
            ok = (ix >= 0) & (ix < cols) & (iy >= 0) & (iy < rows)
            mask[iy[ok], ix[ok]] = True
        return geoms[~tiny], mask

    def clip(geoms: np.ndarray) -> np.ndarray:
        """The parts within a cell of the window: rasterising (and handing rasterio
        the coordinates of) a 20 000-vertex piece costs far more than the few
        vertices inside a small window; the cut lines lie outside the window."""
        cut = shapely.clip_by_rect(geoms, west - dlon, south - dlat, east + dlon, north + dlat)
        return cut[~shapely.is_empty(cut)]

    polys, islets = split_tiny(np.asarray(polys, dtype=object))
    shores, small_shores = split_tiny(np.asarray(shores, dtype=object))
    polys, shores = clip(polys), clip(shores)
    if not all_land:
        return burn(np.concatenate([polys, shores]), True) | islets, None
    inside = burn(polys, False)
    shore = burn(shores, True)
    any_land = burn(polys, True) | shore | islets
    return any_land, inside & ~shore & ~small_shores
