"""``start_speed``: a run that starts under way (the Imazu set-up)."""

import re

import pytest

import usvplan
from usvplan.errors import ScenarioError

BASE = {
    "map": {"rows": ["." * 40] * 5, "resolution": 1.0},
    "start": [2.5, 2.5, 0.0],
    "goal": [37.5, 2.5],
    "planner": "astar",
    "goal_tolerance": 1.0,
    "time_limit": 60.0,
    "physics_dt": 0.1,
    "control_dt": 0.5,
    "vehicle": {"robot_radius": 0.5, "v_max": 2.0},
}


def test_the_run_starts_at_the_given_speed():
    at_rest = usvplan.simulate(BASE)
    under_way = usvplan.simulate({**BASE, "start_speed": 2.0})
    assert at_rest.trace["u"][0] == 0.0 and under_way.trace["u"][0] == 2.0
    # 35 m at 2 m/s: under way from t = 0 it arrives earlier than from rest
    assert under_way.outcome == at_rest.outcome == "reached"
    assert under_way.summary()["time_s"] < at_rest.summary()["time_s"]


@pytest.mark.parametrize("bad, message", [
    (2.5, "start_speed: must be <= vehicle.v_max (2) [m/s], got 2.5"),
    (-1.0, "start_speed"),
])  # fmt: skip
def test_a_start_speed_out_of_range_is_refused(bad, message):
    with pytest.raises(ScenarioError, match=re.escape(message)):
        usvplan.simulate({**BASE, "start_speed": bad})
