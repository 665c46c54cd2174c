"""GeoTIFF maps and georeferenced saves: what the files hold, read by rasterio and YAML."""

import json

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

rasterio = pytest.importorskip("rasterio", reason="optional dependency usvplan[geo] not installed")

from usvplan.geo import LocalFrame, utm_frame  # noqa: E402
from usvplan.maps.georef import load_frame, save_geo_map  # noqa: E402
from usvplan.maps.grid import GridMap  # noqa: E402
from usvplan.maps.io import load_map, save_map  # noqa: E402


@settings(max_examples=25, deadline=None)
@given(
    st.integers(1, 12),
    st.integers(1, 12),
    st.integers(0, 2**32 - 1),
    st.floats(0.5, 200),
    st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)),
)
def test_geotiff_round_trip_and_raw_contents(tmp_path_factory, w, h, seed, res, origin):
    occ = np.random.default_rng(seed).random((h, w)) < 0.3
    grid = GridMap(occ, resolution=res, origin=origin)
    path = tmp_path_factory.mktemp("tif") / "m.tif"
    save_map(grid, path, crs="EPSG:32610")
    back = load_map(path)  # the file stores the top edge: the bottom comes back to 1 ulp
    assert np.array_equal(back.occupancy, occ) and back.resolution == res
    assert back.origin == pytest.approx(origin, rel=1e-12, abs=1e-9)
    with rasterio.open(path) as ds:  # the file itself: top row first, 1 = blocked
        assert ds.crs.to_epsg() == 32610
        assert np.array_equal(ds.read(1), occ[::-1].astype(np.uint8))
        assert ds.transform.c == origin[0] and ds.transform.a == res
        assert ds.transform.f == pytest.approx(origin[1] + h * res)


def test_geotiff_nodata_is_unknown_and_rotation_is_refused(tmp_path):
    from rasterio.transform import Affine

    path = tmp_path / "n.tif"
    band = np.array([[0, 255], [3, 0]], dtype=np.uint8)
    profile = dict(driver="GTiff", width=2, height=2, count=1, dtype="uint8", nodata=255)
    with rasterio.open(path, "w", transform=Affine(10, 0, 0, 0, -10, 20), **profile) as ds:
        ds.write(band, 1)
    assert load_map(path).occupancy[::-1].astype(int).tolist() == [[0, 1], [1, 0]]
    assert load_map(path, unknown="free").occupancy[::-1].astype(int).tolist() == [[0, 0], [1, 0]]
    rotated = tmp_path / "r.tif"
    with rasterio.open(rotated, "w", transform=Affine(10, 1, 0, 0, -10, 20), **profile) as ds:
        ds.write(band, 1)
    with pytest.raises(ValueError, match="rotated"):
        load_map(rotated)


def test_plain_tiff_images_are_still_images(tmp_path):
    path = tmp_path / "plain.tif"
    Image.fromarray(np.array([[0, 255], [255, 255]], dtype=np.uint8)).save(path)
    assert load_map(path).occupancy[::-1].astype(int).tolist() == [[1, 0], [0, 0]]


@pytest.mark.parametrize("suffix", [".yaml", ".tif", ".npy"])
def test_saved_frames_read_back(tmp_path, suffix):
    grid = GridMap(np.eye(3, dtype=bool), resolution=5.0, origin=(-7.5, 2.5))
    frame = LocalFrame(37.8, -122.5)
    save_geo_map(grid, frame, tmp_path / f"m{suffix}", source="test")
    assert load_frame(tmp_path / f"m{suffix}") == frame
    side = json.loads((tmp_path / "m.geo.json").read_text())
    assert side["frame"]["type"] == "tmerc" and side["source"] == "test"
    assert load_map(tmp_path / f"m{suffix}").occupancy.tolist() == grid.occupancy.tolist()


def test_ros_yaml_and_geotiff_carry_the_frame_without_the_side_file(tmp_path):
    grid = GridMap(np.eye(3, dtype=bool), resolution=5.0, origin=(500000.0, 4e6))
    save_geo_map(grid, utm_frame(37.8, -122.5), tmp_path / "u.yaml")
    save_geo_map(grid, utm_frame(37.8, -122.5), tmp_path / "u.tif")
    (tmp_path / "u.geo.json").unlink()
    doc = yaml.safe_load((tmp_path / "u.yaml").read_text())
    assert doc["geo_frame"] == {"type": "utm", "crs": "EPSG:32610"}
    assert doc["resolution"] == 5.0 and doc["image"] == "u.pgm"  # map_server keys intact
    assert load_frame(tmp_path / "u.yaml").crs == "EPSG:32610"
    assert load_frame(tmp_path / "u.tif").crs == "EPSG:32610"
    save_map(grid, tmp_path / "plain.yaml")
    assert load_frame(tmp_path / "plain.yaml") is None
