"""Runs shared by the viewer, MCAP and figure tests: one small harbour, written once."""

from __future__ import annotations

import pytest

import usvplan
from usvplan.geo import LocalFrame
from usvplan.viz.report import write_outputs

# a 30 m x 16 m harbour with a pier; a vessel (COLREGs) crossing and a drifting buoy
SCENARIO = {
    "name": "harbour",
    "map": {
        "rows": ["..............................."] * 6
        + ["...........######.............."] * 3
        + ["..............................."] * 7,
        "resolution": 1.0,
    },
    "start": [1.5, 2.5, 0.0],
    "goal": [28.5, 13.5],
    "planner": "astar",
    "time_limit": 90,
    "physics_dt": 0.1,
    "control_dt": 0.2,
    "colregs": True,
    "vehicle": {"robot_radius": 0.4, "v_max": 1.5, "max_yaw_rate_deg": 45},
    "dwa": {"dt": 0.2, "predict_time": 3.0, "v_samples": 6, "omega_samples": 9},
    "obstacles": [
        {"name": "Ferry One", "kind": "vessel", "length": 3.0, "beam": 1.0,
         "velocity": [-0.6, 0.0], "start": [26.0, 4.0]},
        {"name": "buoy", "radius": 0.5, "velocity": [0.05, 0.05], "start": [20.0, 11.0]},
    ],
}  # fmt: skip

FRAME = LocalFrame(37.80, -122.42)


@pytest.fixture(scope="session")
def geo_frame():
    """Where the geo run is placed."""
    return FRAME


@pytest.fixture(scope="session")
def harbour_result():
    """The closed-loop result of :data:`SCENARIO`."""
    return usvplan.simulate(SCENARIO)


@pytest.fixture(scope="session")
def harbour_run(harbour_result, tmp_path_factory):
    """A run folder of :data:`SCENARIO` in metres (no geo frame)."""
    folder = tmp_path_factory.mktemp("harbour")
    write_outputs(harbour_result, folder)
    return folder


@pytest.fixture(scope="session")
def harbour_geo_run(harbour_result, tmp_path_factory):
    """The same run with the map placed in San Francisco Bay (:data:`FRAME`)."""
    folder = tmp_path_factory.mktemp("harbour_geo")
    write_outputs(harbour_result, folder, frame=FRAME)
    return folder
