"""A spatially indexed on-disk cache of the roaring-landmask land polygons.

Decoding the OSM polygons that ship inside the ``roaring-landmask`` wheel (its
``Shapes.wkb``, 154 MB of WKB) and building their full-resolution point mask cost
25-50 s and 1.5-2.5 GB in every process. The first use builds, once per machine
and data version, a cache of the polygons cut into pieces of at most
:data:`~usvplan.maps.landtiles.MAX_PIECE_VERTICES` vertices (and the shoreline
pieces, the polygons' own boundaries cut likewise), with a progress bar:

``pieces.wkb``, ``shores.wkb``
    the pieces' WKB, one after the other;
``*.offsets.npy``, ``*.bounds.npy``
    where each piece's WKB starts, and its bounding box (west, south, east, north);
``*.tiles.npy``, ``*.tile_ids.npy``
    a 1-degree tile index (compressed rows: the pieces whose box meets each tile);
``manifest.json``
    the source (package version, file size and SHA-256 of the wheel's
    ``roaring_landmask`` library, where the data are), the piece counts.

Later processes memory-map these files and decode only the pieces that the boxes
they ask about meet (:class:`LandIndex`). The cache lives in
``platformdirs.user_cache_dir("usvplan")`` or in ``$USVPLAN_CACHE_DIR`` when set
(tests use that); a cache whose source does not match the installed package is
rebuilt. Files are written to a temporary folder and moved into place whole.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["CACHE_ENV", "LandIndex", "cache_dir", "is_current", "land_index"]

CACHE_ENV = "USVPLAN_CACHE_DIR"
"""Environment variable naming the cache folder (default: the user's cache dir)."""

FORMAT = 1
"""Version of the cache's layout (a change rebuilds every cache)."""

_TILE = 1.0  # degrees per tile side of the index
_NX, _NY = int(360 / _TILE), int(180 / _TILE)


def cache_dir() -> Path:
    """The cache's root folder: ``$USVPLAN_CACHE_DIR`` or the user's cache directory."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env)
    import platformdirs

    return Path(platformdirs.user_cache_dir("usvplan"))


def _source(provider: str) -> dict[str, Any]:
    """What identifies the source data without reading it: version, library file, size."""
    import importlib.metadata

    import roaring_landmask

    library = next(Path(roaring_landmask.__file__).parent.glob("roaring_landmask*.so"), None)
    library = library or Path(roaring_landmask.__file__)
    return {
        "package": "roaring-landmask",
        "version": importlib.metadata.version("roaring-landmask"),
        "provider": provider,
        "file": library.name,
        "size": library.stat().st_size,
        "format": FORMAT,
    }


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 22), b""):
            digest.update(block)
    return digest.hexdigest()


class _PieceSet:
    """One memory-mapped set of pieces (polygons or shore lines) with its tile index."""

    def __init__(self, folder: Path, name: str):
        self.blob = np.memmap(folder / f"{name}.wkb", dtype=np.uint8, mode="r")
        self.offsets = np.load(folder / f"{name}.offsets.npy", mmap_mode="r")
        self.bounds = np.load(folder / f"{name}.bounds.npy", mmap_mode="r")
        self.tiles = np.load(folder / f"{name}.tiles.npy", mmap_mode="r")
        self.tile_ids = np.load(folder / f"{name}.tile_ids.npy", mmap_mode="r")
        self._decoded: dict[int, Any] = {}
        self._tile_trees: dict[int, tuple[np.ndarray, Any]] = {}

    def __len__(self) -> int:
        return len(self.bounds)

    def ids_in_box(self, west: float, south: float, east: float, north: float) -> np.ndarray:
        """Sorted ids of the pieces whose bounding box meets the box [deg]."""
        x0 = max(0, int(np.floor((west + 180.0) / _TILE)))
        x1 = min(_NX - 1, int(np.floor((east + 180.0) / _TILE)))
        y0 = max(0, int(np.floor((south + 90.0) / _TILE)))
        y1 = min(_NY - 1, int(np.floor((north + 90.0) / _TILE)))
        if x0 > x1 or y0 > y1:
            return np.zeros(0, dtype=np.int64)
        rows = [
            self.tile_ids[self.tiles[y * _NX + x0] : self.tiles[y * _NX + x1 + 1]]
            for y in range(y0, y1 + 1)
        ]
        ids = np.concatenate(rows)
        if x1 > x0 or y1 > y0:  # a piece is listed in every tile it meets: once each
            seen = np.zeros(len(self.bounds), dtype=bool)
            seen[ids] = True
            ids = np.flatnonzero(seen)
        b = self.bounds[ids]
        hit = (b[:, 0] <= east) & (b[:, 2] >= west) & (b[:, 1] <= north) & (b[:, 3] >= south)
        return ids[hit]

    def geoms(self, ids: np.ndarray) -> np.ndarray:
        """The pieces ``ids`` as shapely geometries (decoded once, then kept)."""
        import shapely

        ids = np.asarray(ids, dtype=np.int64).ravel()
        missing = [int(i) for i in ids if int(i) not in self._decoded]
        if missing:
            view, off = self._view, self.offsets
            raw = [view[off[i] : off[i + 1]].tobytes() for i in missing]
            for i, g in zip(missing, shapely.from_wkb(raw), strict=True):
                self._decoded[i] = g
        out = np.empty(len(ids), dtype=object)
        out[:] = [self._decoded[int(i)] for i in ids]
        return out

    def tile_tree(self, tile: int) -> tuple[np.ndarray, Any]:
        """``(ids, STRtree)`` of the pieces of one 1-degree tile (``y * 360 + x``),
        built on first use and kept (tree index ``k`` is piece ``ids[k]``)."""
        import shapely

        found = self._tile_trees.get(tile)
        if found is None:
            ids = np.asarray(self.tile_ids[self.tiles[tile] : self.tiles[tile + 1]])
            geoms = self.geoms(ids)
            shapely.prepare(geoms)  # point and line tests against a piece use its index
            found = self._tile_trees[tile] = (ids, shapely.STRtree(geoms))
        return found

    def tiles_of(self, bounds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(row, tile)`` pairs: the non-empty tiles each box ``bounds[row]`` (west,
        south, east, north [deg]) meets."""
        b = np.asarray(bounds, dtype=float).reshape(-1, 4)
        x0 = np.clip(np.floor((b[:, 0] + 180.0) / _TILE), 0, _NX - 1).astype(np.int64)
        x1 = np.clip(np.floor((b[:, 2] + 180.0) / _TILE), 0, _NX - 1).astype(np.int64)
        y0 = np.clip(np.floor((b[:, 1] + 90.0) / _TILE), 0, _NY - 1).astype(np.int64)
        y1 = np.clip(np.floor((b[:, 3] + 90.0) / _TILE), 0, _NY - 1).astype(np.int64)
        width, height = x1 - x0 + 1, y1 - y0 + 1
        counts = width * height
        rows = np.repeat(np.arange(len(b), dtype=np.int64), counts)
        k = np.arange(rows.size, dtype=np.int64) - np.repeat(np.cumsum(counts) - counts, counts)
        tile = (y0[rows] + k // width[rows]) * _NX + x0[rows] + k % width[rows]
        full = self.tiles[tile + 1] > self.tiles[tile]
        return rows[full], tile[full]

    @property
    def _view(self) -> memoryview:
        return memoryview(self.blob)


class LandIndex:
    """The cached polygon and shoreline pieces of one provider, read by box."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.manifest = json.loads((folder / "manifest.json").read_text())
        self.polygons = _PieceSet(folder, "pieces")
        self.shores = _PieceSet(folder, "shores")

    def polygons_in_box(self, west: float, south: float, east: float, north: float) -> np.ndarray:
        """Polygon pieces whose bounding box meets the box (west < east in [-180, 180])."""
        return self.polygons.geoms(self.polygons.ids_in_box(west, south, east, north))

    def shores_in_box(self, west: float, south: float, east: float, north: float) -> np.ndarray:
        """Shoreline pieces whose bounding box meets the box."""
        return self.shores.geoms(self.shores.ids_in_box(west, south, east, north))


def _tile_index(bounds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Compressed rows ``(starts, ids)``: tile ``t = y * 360 + x`` holds the pieces
    ``ids[starts[t]:starts[t + 1]]`` (each piece in every tile its box meets)."""
    x0 = np.clip(np.floor((bounds[:, 0] + 180.0) / _TILE), 0, _NX - 1).astype(np.int64)
    x1 = np.clip(np.floor((bounds[:, 2] + 180.0) / _TILE), 0, _NX - 1).astype(np.int64)
    y0 = np.clip(np.floor((bounds[:, 1] + 90.0) / _TILE), 0, _NY - 1).astype(np.int64)
    y1 = np.clip(np.floor((bounds[:, 3] + 90.0) / _TILE), 0, _NY - 1).astype(np.int64)
    width, height = x1 - x0 + 1, y1 - y0 + 1
    counts = width * height  # tiles each piece's box meets
    ids = np.repeat(np.arange(len(bounds), dtype=np.int64), counts)
    k = np.arange(ids.size, dtype=np.int64) - np.repeat(np.cumsum(counts) - counts, counts)
    tile = (y0[ids] + k // width[ids]) * _NX + x0[ids] + k % width[ids]
    order = np.argsort(tile, kind="stable")
    starts = np.searchsorted(tile[order], np.arange(_NX * _NY + 1))
    return starts.astype(np.int64), ids[order]


def _write_set(folder: Path, name: str, geoms: list[Any]) -> None:
    import shapely

    arr = np.asarray(geoms, dtype=object)
    wkb = shapely.to_wkb(arr)
    sizes = np.fromiter((len(w) for w in wkb), dtype=np.int64, count=len(wkb))
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    with (folder / f"{name}.wkb").open("wb") as f:
        for w in wkb:
            f.write(w)
    bounds = shapely.bounds(arr).astype(np.float64)
    np.save(folder / f"{name}.offsets.npy", offsets)
    np.save(folder / f"{name}.bounds.npy", bounds)
    starts, ids = _tile_index(bounds)
    np.save(folder / f"{name}.tiles.npy", starts)
    np.save(folder / f"{name}.tile_ids.npy", ids)


def _build(provider: str, target: Path, source: dict[str, Any]) -> None:
    """Decode the provider's polygons, cut them into pieces, write the cache."""
    import roaring_landmask
    import shapely
    from tqdm import tqdm

    from usvplan.maps.landtiles import MAX_PIECE_VERTICES, _split

    sys.stderr.write(
        f"usvplan: building the {provider} coastline cache in {target.parent} (once per "
        "machine and data version; later runs read only what they need)\n"
    )
    which = getattr(roaring_landmask.LandmaskProvider, provider)
    with tqdm(total=3, desc="decoding the land polygons", unit="step", file=sys.stderr) as bar:
        raw = roaring_landmask.Shapes.new(which).wkb(which)
        bar.update()
        geoms = shapely.get_parts(shapely.from_wkb(raw))
        bar.update()
        del raw
        big = shapely.get_num_coordinates(geoms) > MAX_PIECE_VERTICES
        bar.update()
    polygons: list[Any] = list(geoms[~big])
    shores: list[Any] = list(shapely.boundary(geoms[~big]))
    for geom in tqdm(geoms[big], desc="cutting the large polygons", file=sys.stderr):
        _split(geom, geom.bounds, polygons)
        _split(shapely.boundary(geom), geom.bounds, shores)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".building-", dir=target.parent))
    try:
        with tqdm(total=2, desc="writing the cache", unit="set", file=sys.stderr) as bar:
            _write_set(staging, "pieces", polygons)
            bar.update()
            _write_set(staging, "shores", shores)
            bar.update()
        library = Path(roaring_landmask.__file__).parent / source["file"]
        manifest = {**source, "sha256": _sha256(library), "polygons": len(polygons),
                    "shores": len(shores), "source_polygons": len(geoms)}  # fmt: skip
        (staging / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
        if target.exists():
            shutil.rmtree(target)
        os.replace(staging, target)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)


_INDEXES: dict[str, LandIndex] = {}


def is_current(manifest: Path, source: dict[str, Any]) -> bool:
    """Whether the cache of ``manifest`` was built from ``source`` (same package
    version, library file and size, provider and cache format)."""
    try:
        known = json.loads(manifest.read_text())
    except (OSError, ValueError):
        return False
    return isinstance(known, dict) and all(known.get(k) == v for k, v in source.items())


def land_index(provider: str = "Osm") -> LandIndex:
    """The cached pieces of ``provider`` ("Osm" or "Gshhg"), built on first use."""
    key = f"{provider}|{cache_dir()}"
    if key in _INDEXES:
        return _INDEXES[key]
    source = _source(provider)
    target = cache_dir() / f"land-{provider.lower()}-v{FORMAT}"
    if not is_current(target / "manifest.json", source):
        _build(provider, target, source)
    _INDEXES[key] = LandIndex(target)
    return _INDEXES[key]
