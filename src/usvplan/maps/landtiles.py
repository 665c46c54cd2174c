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
are cut once per machine (:mod:`usvplan.maps.landcache`), quadrant by quadrant,
into pieces of at most that many vertices, and their shorelines likewise (the cut
lines are not shoreline: the shoreline pieces are the polygon's own boundary cut by
the same quadrants). The pieces are found by the cache's tile index. Windows may
run east of 180 degrees (a lattice anchored west of the antimeridian): the parts
past 180 are looked up 360 degrees west and shifted back.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

__all__ = ["MAX_PIECE_VERTICES", "LandPieces", "land_pieces", "lattice_land"]

MAX_PIECE_VERTICES = 4000
"""Most vertices of one polygon piece (larger polygons are cut in quadrants)."""


class _PieceTree:
    """The two STRtree queries the planners use, over cached pieces read by tile:
    ``query(geoms, predicate="intersects" | "dwithin", distance=)`` and
    ``query_nearest(geoms, return_distance=True)``, with shapely's index conventions
    (tree indices are piece ids). Each geometry is asked of the STRtrees of the
    1-degree tiles its box (grown by ``distance``) meets; a tile's tree is built once."""

    def __init__(self, pieces: Any):
        self.pieces = pieces

    def _by_tile(self, bounds: np.ndarray) -> dict[int, np.ndarray]:
        rows, tiles = self.pieces.tiles_of(bounds)
        order = np.argsort(tiles, kind="stable")
        rows, tiles = rows[order], tiles[order]
        cuts = np.flatnonzero(np.diff(tiles)) + 1
        return {int(t[0]): r for t, r in zip(np.split(tiles, cuts), np.split(rows, cuts),
                                             strict=True) if len(t)}  # fmt: skip

    def query(self, geoms: Any, predicate: str | None = None, distance: float = 0.0) -> np.ndarray:
        import shapely

        scalar = isinstance(geoms, shapely.Geometry)
        arr = np.atleast_1d(np.asarray(geoms, dtype=object))
        # a distance per geometry, as shapely's STRtree takes it, or one for all
        pad = np.broadcast_to(np.asarray(distance if predicate == "dwithin" else 0.0, float),
                              arr.shape)  # fmt: skip
        bounds = shapely.bounds(arr) + np.column_stack([-pad, -pad, pad, pad])
        found = [np.zeros((2, 0), dtype=np.int64)]
        for tile, rows in self._by_tile(bounds).items():
            ids, tree = self.pieces.tile_tree(tile)
            if predicate == "dwithin":
                hit = tree.query(arr[rows], predicate="dwithin", distance=pad[rows])
            else:  # boxes, then (intersects) the prepared piece's own test
                hit = tree.query(arr[rows])
            if predicate == "intersects":
                keep = shapely.intersects(tree.geometries[hit[1]], arr[rows[hit[0]]])
                hit = hit[:, keep]
            found.append(np.vstack([rows[hit[0]], ids[hit[1]]]))
        pairs = np.unique(np.hstack(found), axis=1)  # a piece may lie in several tiles
        return pairs[1] if scalar else pairs

    def query_nearest(self, geoms: Any, return_distance: bool = True) -> Any:
        """The nearest piece of each geometry: asked of the tiles within ``r`` of its
        box, ``r`` growing until the nearest found lies within ``r`` (a piece outside
        those tiles is farther than ``r``)."""
        import shapely

        arr = np.atleast_1d(np.asarray(geoms, dtype=object))
        best = np.full(len(arr), np.inf)
        best_id = np.full(len(arr), -1, dtype=np.int64)
        todo, r = np.arange(len(arr)), 0.05
        while len(todo):
            bounds = shapely.bounds(arr[todo]) + np.array([-r, -r, r, r])
            for tile, rows in self._by_tile(bounds).items():
                ids, tree = self.pieces.tile_tree(tile)
                (i, k), d = tree.query_nearest(arr[todo[rows]], return_distance=True,
                                               all_matches=False)  # fmt: skip
                g = todo[rows[i]]
                closer = d < best[g]
                best[g[closer]], best_id[g[closer]] = d[closer], ids[k[closer]]
            if r >= 720.0:
                break
            todo = todo[~(best[todo] <= r)]
            r *= 4.0
        found = best_id >= 0
        index = np.vstack([np.flatnonzero(found), best_id[found]])
        return (index, best[found]) if return_distance else index


class LandPieces:
    """Polygon pieces, shoreline pieces (lines) and their trees (:class:`_PieceTree`),
    read from the on-disk cache of :mod:`usvplan.maps.landcache`."""

    def __init__(self, index: Any):
        self.index = index
        self.polygon_tree = _PieceTree(index.polygons)
        self.shore_tree = _PieceTree(index.shores)
        self.polygons = _PieceGeoms(index.polygons)


class _PieceGeoms:
    """The polygon pieces by id, read from the cache on demand: ``polygons[ids]`` is the
    array of pieces ``ids`` (the tree queries' indices), as an array of polygons would give."""

    def __init__(self, pieces: Any):
        self.pieces = pieces

    def __len__(self) -> int:
        return len(self.pieces)

    def __getitem__(self, ids: Any) -> np.ndarray:
        return self.pieces.geoms(np.atleast_1d(np.asarray(ids, dtype=np.int64)))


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
    """The provider's polygons and shorelines cut into small pieces, from the cache
    (:func:`usvplan.maps.landcache.land_index`: built once per machine, then read by
    box)."""
    from usvplan.maps.landcache import land_index

    return LandPieces(land_index(provider))


def _window_ids(pieces: Any, west: float, south: float, east: float,
                north: float) -> list[tuple[float, np.ndarray]]:  # fmt: skip
    """``(shift, ids)`` of the pieces meeting the window: those found 360 degrees away
    are to be shifted by ``-shift`` into it."""
    found = []
    for shift in (-360.0, 0.0, 360.0):
        a, b = max(west + shift, -180.0), min(east + shift, 180.0)
        if a < b:
            found.append((shift, pieces.ids_in_box(a, south, b, north)))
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
    transform = Affine(dlon, 0.0, west, 0.0, -dlat, north)

    def burn(geoms: np.ndarray, touched: bool) -> np.ndarray:
        if not len(geoms):
            return np.zeros(shape, dtype=bool)
        out = features.rasterize(
            ((g, 1) for g in geoms), out_shape=shape, transform=transform,
            all_touched=touched, dtype="uint8",
        )  # fmt: skip
        return out[::-1].astype(bool)

    def split_tiny(pieces_set: Any) -> tuple[np.ndarray, np.ndarray]:
        """The window's pieces at least a cell wide or tall (decoded, shifted into
        the window), and a mask of the cells the bounding boxes of the others
        overlap (each meets at most 2 x 2 cells): those are never decoded.
        Rasterising tens of thousands of islets one by one costs seconds;
        an islet smaller than a cell never makes a cell all land."""
        mask = np.zeros(shape, dtype=bool)
        kept: list[Any] = []
        for shift, ids in _window_ids(pieces_set, west, south, east, north):
            b = np.array(pieces_set.bounds[ids], dtype=float).reshape(-1, 4)
            b[:, [0, 2]] -= shift
            tiny = (b[:, 2] - b[:, 0] < dlon) & (b[:, 3] - b[:, 1] < dlat)
            for xs, ys in ((0, 1), (2, 1), (0, 3), (2, 3)):
                ix = np.floor((b[tiny, xs] - west) / dlon).astype(int)
                iy = np.floor((b[tiny, ys] - south) / dlat).astype(int)
                ok = (ix >= 0) & (ix < cols) & (iy >= 0) & (iy < rows)
                mask[iy[ok], ix[ok]] = True
            geoms = pieces_set.geoms(ids[~tiny])
            if shift:
                geoms = shapely.transform(geoms, lambda c, s=shift: c - np.array([s, 0.0]))
            kept.extend(geoms)
        return np.asarray(kept, dtype=object), mask

    def clip(geoms: np.ndarray) -> np.ndarray:
        """The parts within a cell of the window: rasterising (and handing rasterio
        the coordinates of) a 20 000-vertex piece costs far more than the few
        vertices inside a small window; the cut lines lie outside the window."""
        cut = shapely.clip_by_rect(geoms, west - dlon, south - dlat, east + dlon, north + dlat)
        return cut[~shapely.is_empty(cut)]

    polys, islets = split_tiny(pieces.index.polygons)
    shores, small_shores = split_tiny(pieces.index.shores)
    polys, shores = clip(polys), clip(shores)
    if not all_land:
        return burn(np.concatenate([polys, shores]), True) | islets, None
    inside = burn(polys, False)
    shore = burn(shores, True)
    any_land = burn(polys, True) | shore | islets
    return any_land, inside & ~shore & ~small_shores
