"""Sensing in the closed loop: the controller sees only the sensor's tracks, the
simulator judges against the truth, and `perfect` (the default) changes nothing."""

from __future__ import annotations

import numpy as np
import pytest

from usvplan.errors import ScenarioError
from usvplan.sim.api import simulate
from usvplan.sim.scenario import Scenario

# a 12 m x 5 m channel; a disc comes head-on down the middle at 0.6 m/s
CROSSING = {
    "map": {"rows": ["." * 24] * 10, "resolution": 0.5},
    "start": [0.5, 2.5, 0],
    "goal": [11.5, 2.5],
    "physics_dt": 0.1,
    "control_dt": 0.1,
    "time_limit": 40.0,
    "planner": "astar",
    "vehicle": {"robot_radius": 0.25, "v_max": 1.0, "a_v_max": 0.5, "max_yaw_rate_deg": 60.0},
    "dwa": {"dt": 0.2, "predict_time": 3.0, "safety_margin": 0.3},
    "obstacles": [{"radius": 0.5, "velocity": [-0.6, 0.0], "start": [11.0, 2.5]}],
}


def test_perfect_is_the_default_and_changes_nothing():
    plain = simulate({**CROSSING, "sensing_noise": 0.05, "seed": 4})
    perfect = simulate({**CROSSING, "sensing_noise": 0.05, "seed": 4, "sensing": "perfect"})
    assert Scenario.from_dict(CROSSING).sensing_spec == "perfect"
    for col, values in plain.trace.items():
        np.testing.assert_array_equal(values, perfect.trace[col], err_msg=col)
    assert plain.outcome == perfect.outcome == "reached"


def test_detections_are_tracked_and_deterministic_under_the_seed():
    spec = {**CROSSING, "sensing": {"type": "detections", "sigma": 0.1}}
    one, two = simulate({**spec, "seed": 1}), simulate({**spec, "seed": 1})
    other = simulate({**spec, "seed": 2})
    np.testing.assert_array_equal(one.trace["x"], two.trace["x"])
    assert not np.array_equal(one.trace["x"], other.trace["x"])
    assert one.outcome == "reached"
    assert one.trace["dist_moving"].min() > 0.0


def test_what_the_sensor_misses_the_controller_does_not_avoid():
    # a sensor that sees nothing beyond 0.3 m: the controller never hears of the disc
    # and the simulator, which judges against the truth, records the collision
    near = {"type": "detections", "max_range": 0.3, "clutter": 0}
    blind = simulate({**CROSSING, "sensing": near})
    assert blind.outcome == "collision"
    seen = simulate({**CROSSING, "sensing": {"type": "detections", "clutter": 0}})
    assert seen.outcome == "reached"


@pytest.mark.parametrize(
    ("sensing", "extra", "message"),
    [
        ({"type": "sonar"}, {}, r"sensing\.type: unknown sensor 'sonar'"),
        ({"type": "detections", "rate": 0}, {}, r"sensing\.rate: must be > 0"),
        ({"type": "ais", "tracker": {"model": "x"}}, {}, r"sensing\.tracker\.model"),
        ({"type": "ais", "tracker": {"gate": 2}}, {}, r"sensing\.tracker\.gate"),
        ({"type": "detections"}, {"sensing_noise": 0.1}, r"sensing_noise: only with"),
        ({"type": "ais", "tracker": 3}, {}, r"sensing\.tracker: expected a mapping"),
    ],
)
def test_bad_sensing_keys_are_refused_naming_the_key(sensing, extra, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict({**CROSSING, **extra, "sensing": sensing})
