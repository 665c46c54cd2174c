"""Every map in ../shared/data loads, and agrees with an independent reading of the file."""

import json

import numpy as np
import yaml

from usvplan import load_map
from usvplan.maps.formats.movingai import read_movingai_map, read_scen


def test_shared_map_matches_independent_count(shared_data, independent_blocked, shared_map_name):
    path = shared_data / shared_map_name
    grid = load_map(path)
    truth = independent_blocked(path)  # file row order: row 0 = top
    assert grid.shape == truth.shape
    assert int(grid.occupancy.sum()) == int(truth.sum())
    assert int((~grid.occupancy).sum()) == int((~truth).sum())
    np.testing.assert_array_equal(grid.occupancy, truth[::-1])  # y up: file's top row = y H-1


def test_ros_geometry_is_the_yaml_one(shared_data, shared_ros_name):
    name = shared_ros_name
    meta = yaml.safe_load((shared_data / name).read_text())
    grid = load_map(shared_data / name)
    assert grid.resolution == float(meta["resolution"])
    assert grid.origin == (float(meta["origin"][0]), float(meta["origin"][1]))


def test_coast_formats_agree_with_each_other_and_the_georeference(shared_data, shared_coast_stem):
    stem = shared_coast_stem
    ros = load_map(shared_data / f"{stem}.yaml")
    movingai = load_map(shared_data / f"{stem}.map")
    np.testing.assert_array_equal(ros.occupancy, movingai.occupancy)
    meta = json.loads((shared_data / f"{stem}.json").read_text())
    assert ros.shape == (meta["rows"], meta["cols"])
    assert ros.resolution == meta["resolution_m"]
    # the land fraction recorded when the grid was made (an external figure)
    assert ros.occupancy.sum() == round(meta["land_fraction"] * meta["rows"] * meta["cols"])


def test_y_flip_on_a_known_cell(shared_data):
    grid = read_movingai_map(shared_data / "movingai/dao/arena.map")
    # line 2 of the map body (file row 1) reads "TTT............TTTT.TTT...": top is y = 47
    assert grid.height == 49
    assert not grid.is_free((2, 47)) and grid.is_free((3, 47)) and grid.is_free((19, 47))
    assert not grid.is_free((18, 47))
    assert grid.occupancy[48].all()  # the file's first row is all wall


def test_ros_known_pixel(shared_data):
    # tb3_sandbox: pixels of value 254 are the only free ones (7903 of them, map_server rule)
    grid = load_map(shared_data / "rosmaps/nav2/tb3_sandbox.yaml")
    assert int((~grid.occupancy).sum()) == 7903
    assert (
        load_map(shared_data / "rosmaps/nav2/tb3_sandbox.yaml", unknown="free").free_fraction > 0.99
    )


SCENS = {
    "movingai/dao/arena.map": "movingai/dao/arena.map.scen",
    "movingai/dao/lak304d.map": "movingai/dao/lak304d.map.scen",
    "movingai/small/random-32-32-20.map": "movingai/small/random-32-32-20-random-1.scen",
    "movingai/street/Boston_0_256.map": "movingai/street/Boston_0_256.map.scen",
    "movingai/random/random512-20-0.map": "movingai/random/random512-20-0.map.scen",
    "movingai/maze/maze512-1-0.map": "movingai/maze/maze512-1-0.map.scen",
}


def test_scenario_endpoints_are_free_cells(shared_data, shared_movingai_name):
    """Moving AI puts every start and goal on a passable cell: true only with the y flip."""
    name = shared_movingai_name
    grid = load_map(shared_data / name)
    scenarios = read_scen(shared_data / SCENS[name], height=grid.height, width=grid.width)
    assert scenarios and [s.index for s in scenarios] == list(range(len(scenarios)))
    starts = np.array([s.start for s in scenarios])
    goals = np.array([s.goal for s in scenarios])
    for cells in (starts, goals):
        assert not grid.occupancy[cells[:, 1], cells[:, 0]].any()
    # and the first line, read by hand: x, y_file as written, converted y = H-1-y_file
    line = (shared_data / SCENS[name]).read_text().splitlines()[1].split("\t")
    first = scenarios[0]
    assert first.start == (int(line[4]), grid.height - 1 - int(line[5]))
    assert first.goal == (int(line[6]), grid.height - 1 - int(line[7]))
    assert first.optimal == float(line[8])
