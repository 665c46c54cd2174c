"""The coastline cache: its source checksum, and everything read from it against the
polygons decoded from roaring-landmask's wheel itself (the ground truth: the cache
must change nothing but the time).

The wheel is decoded once for this module (tens of seconds: what every process paid
before the cache); the cache is built once per machine in the tests' cache folder
(tests/conftest.py sets $USVPLAN_CACHE_DIR).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import json
import os
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("roaring_landmask", reason="optional dependency usvplan[geo] not installed")
shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")
pytest.importorskip("rasterio", reason="optional dependency usvplan[geo] not installed")

from usvplan.maps import coast  # noqa: E402
from usvplan.maps.coast import LandSource, _point_mask, _polygon_index, coast_grid  # noqa: E402
from usvplan.maps.landcache import _source, cache_dir, is_current, land_index  # noqa: E402
from usvplan.maps.landtiles import land_pieces  # noqa: E402


@pytest.fixture(scope="module")
def source():
    """The wheel's polygons and their STRtree, decoded without the cache."""
    return _polygon_index("Osm")


def test_the_cache_lives_where_the_environment_says_and_names_its_source():
    index = land_index("Osm")
    assert index.folder.parent == Path(os.environ["USVPLAN_CACHE_DIR"]) == cache_dir()
    manifest = json.loads((index.folder / "manifest.json").read_text())
    import roaring_landmask

    library = Path(roaring_landmask.__file__).parent / manifest["file"]
    assert manifest["sha256"] == hashlib.sha256(library.read_bytes()).hexdigest()
    assert manifest["size"] == library.stat().st_size
    assert manifest["version"] == importlib.metadata.version("roaring-landmask")
    assert manifest["polygons"] == len(index.polygons) >= manifest["source_polygons"]


def test_a_cache_of_other_data_is_not_current(tmp_path):
    src = _source("Osm")
    manifest = tmp_path / "manifest.json"
    assert not is_current(manifest, src)  # none
    manifest.write_text(json.dumps({**src, "sha256": "x"}))
    assert is_current(manifest, src)
    for key, other in (("version", "0.0.1"), ("size", 1), ("format", -1), ("provider", "Gshhg")):
        manifest.write_text(json.dumps({**src, key: other}))
        assert not is_current(manifest, src), key
    manifest.write_text("{not json")
    assert not is_current(manifest, src)


def _uncached(provider, window, geoms_tree):
    geoms, tree = geoms_tree
    hits = geoms[tree.query(shapely.box(*window))]
    clipped = shapely.clip_by_rect(hits, *window)
    return [g for g in clipped if not g.is_empty]


@pytest.mark.parametrize(
    ("box", "resolution", "land_fraction"),
    [
        ((50.70, -1.40, 50.88, -1.12), 50.0, 0.0),  # the Solent, 20 km x 20 km
        ((59.80, 10.50, 59.92, 10.78), 50.0, 0.5),  # Oslofjord
        ((-33.90, 151.18, -33.80, 151.32), 100.0, 1.0),  # Sydney Heads
        ((40.0, 26.1, 40.3, 26.5), 100.0, 0.0),  # the Dardanelles
    ],
)
def test_grids_are_those_of_the_wheel_polygons_cell_for_cell(
    source, monkeypatch, box, resolution, land_fraction
):
    polygons = functools.partial(_uncached, "Osm", geoms_tree=source)
    monkeypatch.setitem(coast.LAND_SOURCES, "uncached", LandSource("wheel", polygons=polygons))
    before, _ = coast_grid(box, resolution, source="uncached", land_fraction=land_fraction)
    after, _ = coast_grid(box, resolution, source="osm", land_fraction=land_fraction)
    assert 0 < after.free_fraction < 1
    assert np.array_equal(before.occupancy, after.occupancy)


def test_point_test_and_nearest_agree_with_the_wheel_polygons(source):
    geoms, tree = source
    rng = np.random.default_rng(7)
    lon = rng.uniform(-1.40, -1.12, 4000)  # the Solent: shore everywhere
    lat = rng.uniform(50.70, 50.88, 4000)
    # ground truth: the wheel's polygons meeting the box, cut to the box grown by a
    # degree (every distance below is under a degree, so the cut changes none)
    near = geoms[tree.query(shapely.box(-2.4, 49.7, -0.12, 51.88))]
    near = shapely.clip_by_rect(near, -2.4, 49.7, -0.12, 51.88)
    expected = np.zeros(lon.size, dtype=bool)
    for g in near:
        expected |= shapely.intersects_xy(g, lon, lat)
    assert 0 < expected.sum() < lon.size
    assert np.array_equal(_point_mask("Osm").contains_many(lon, lat), expected)
    ends = np.stack([np.column_stack([lon[:30], lat[:30]]),
                     np.column_stack([lon[30:60], lat[30:60]])], axis=1)  # fmt: skip
    lines = shapely.linestrings(ends)
    d_expected = np.min([shapely.distance(line, near) for line in lines], axis=1)
    (rows, _), d = land_pieces("Osm").polygon_tree.query_nearest(lines, return_distance=True)
    assert rows.tolist() == list(range(30))
    assert np.allclose(d, d_expected, rtol=0, atol=1e-12)
    crossing = [bool(shapely.intersects(line, near).any()) for line in lines]
    ours = land_pieces("Osm").polygon_tree.query(lines, predicate="intersects")
    assert sorted(set(ours[0].tolist())) == [k for k in range(30) if crossing[k]]
    assert 0 < sum(crossing) < 30
    # dwithin with one distance per line, as shapely's STRtree takes it
    # (half the distance for the even lines: found only if they meet land; a hair more for odd)
    reach = np.where(np.arange(30) % 2 == 0, 0.5 * d_expected, d_expected + 1e-6)
    within = land_pieces("Osm").polygon_tree.query(lines, predicate="dwithin", distance=reach)
    expected_within = [k for k in range(30) if d_expected[k] <= reach[k]]
    assert sorted(set(within[0].tolist())) == expected_within
    assert 0 < len(expected_within) < 30
