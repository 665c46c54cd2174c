"""Coast grids from the GLOBE mask agree with the independently made shared coast maps."""

import json

import numpy as np
import pytest

from usvplan.cli.main import main
from usvplan.errors import ParameterError
from usvplan.maps.coast import coast_grid
from usvplan.maps.io import load_map

pytest.importorskip("global_land_mask", reason="optional dependency usvplan[coast] not installed")


@pytest.mark.parametrize("name", ["oresund_500m", "gibraltar_strait_500m", "singapore_strait_500m"])
def test_matches_the_shared_globe_grids(shared_data, name):
    folder = shared_data / "coast" / "globe_land_mask"
    meta = json.loads((folder / f"{name}.json").read_text())
    b = meta["bounds_latlon"]
    box = (b["lat_min"], b["lon_min"], b["lat_max"], b["lon_max"])
    grid, frame = coast_grid(box, 500.0, source="globe", samples=1)  # centre sampling
    reference = load_map(folder / f"{name}.yaml")
    # The shared grids use a spherical Earth, we use WGS-84: a row more or less at most.
    assert abs(grid.height - reference.height) <= 1 and grid.width == reference.width
    h = min(grid.height, reference.height)
    agree = (grid.occupancy[:h] == reference.occupancy[:h]).mean()
    assert agree > 0.98
    assert frame.lat0 == pytest.approx(0.5 * (b["lat_min"] + b["lat_max"]))
    assert grid.origin[1] < 0.0  # origin at the south-west corner, frame at mid-latitude


def test_open_sea_and_land_cells():
    # Mid-Atlantic is water; the middle of the Sahara is land.
    sea, _ = coast_grid((30.0, -40.0, 30.1, -39.9), 2000.0, source="globe")
    desert, _ = coast_grid((23.0, 10.0, 23.1, 10.1), 2000.0, source="globe")
    assert sea.free_fraction == 1.0 and desert.free_fraction == 0.0


@pytest.mark.parametrize(
    ("bounds", "resolution", "needle"),
    [
        ((38.0, -122.6, 37.4, -122.0), 500.0, "south < north"),
        ((37.4, -122.0, 38.0, -122.6), 500.0, "spans 359.4 degrees"),
        ((37.4, -122.6, 38.0, -122.0), 0.0, "resolution"),
        ((37.4, -122.6, 38.0, -122.0), 1.0, "exceed"),
        ((37.4, -122.6, 38.0, -122.0), "fine", "resolution"),
        ((37.4, -122.6, 38.0, -122.0), float("nan"), "resolution"),
        ((37.4, -122.6, 38.0), 500.0, "bounds"),
    ],
)
def test_bad_requests_are_parameter_errors(bounds, resolution, needle):
    with pytest.raises(ParameterError, match=needle.split()[0]):
        coast_grid(bounds, resolution)


def test_cli_writes_map_and_georeference(tmp_path, capsys):
    out = tmp_path / "atlantic.yaml"
    argv = ["coast", "--south", "30", "--west", "-40", "--north", "30.1", "--east", "-39.9"]
    assert main([*argv, "--resolution", "1000", str(out)]) == 0
    geo = json.loads((tmp_path / "atlantic.geo.json").read_text())
    assert geo["frame"]["lat0"] == pytest.approx(30.05)
    assert geo["data_licence"] == "ODbL 1.0, (c) OpenStreetMap contributors"  # default osm
    grid = load_map(out)
    assert np.array_equal(grid.occupancy, np.zeros_like(grid.occupancy))
    assert "100.0% water" in capsys.readouterr().out
    assert main([*argv, "--resolution", "-1", str(tmp_path / "x.yaml")]) == 2
