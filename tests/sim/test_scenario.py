"""Scenario validation: errors name the key path; units converted at the edge."""

from __future__ import annotations

import math

import numpy as np
import pytest

from usvplan.errors import ScenarioError
from usvplan.sim.scenario import Scenario

BASE = {
    "map": {"rows": ["......", "......", "......"], "resolution": 1.0},
    "start": [0.5, 0.5, 90.0],
    "goal": [5.5, 2.5],
    "planner": "astar",
}


def make(**changes):
    d = {**BASE, **changes}
    return Scenario.from_dict(d)


def test_defaults_and_conversions():
    sc = make(vehicle={"max_yaw_rate_deg": 30.0, "max_yaw_accel_deg": 90.0})
    assert sc.start == (0.5, 0.5, pytest.approx(math.pi / 2))
    assert sc.vehicle.omega_max == pytest.approx(math.radians(30))
    assert sc.vehicle.a_omega_max == pytest.approx(math.pi / 2)
    assert sc.dwa.goal_tolerance == sc.goal_tolerance == 0.3


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"colour": "red"}, r"^colour: unknown key"),
        ({"start": [0.5, 0.5]}, r"^start: expected a list of 3"),
        ({"goal": [1, "x"]}, r"^goal\[1\]: expected a finite number"),
        ({"time_limit": -1}, r"^time_limit: must be > 0"),
        ({"control_dt": 0.07, "physics_dt": 0.05}, r"^control_dt: must be a whole multiple"),
        ({"vehicle": {"v_max": 0}}, r"^vehicle\.v_max: must be > 0"),
        ({"vehicle": {"max_yaw_rate": 20}}, r"^vehicle\.max_yaw_rate: unknown parameter"),
        ({"dwa": {"alpha": -1}}, r"^dwa\.alpha: must be >= 0"),
        ({"dwa": {"goal_tolerance": 1}}, r"^dwa\.goal_tolerance: set goal_tolerance"),
        ({"dwa": {"predict_time": 1.05}}, r"^predict_time: must be a whole multiple"),
        ({"planner": "warp_drive"}, r"^planner\.type: unknown planner"),
        ({"planner": {"type": "astar", "bogus": 1}}, r"^planner\.bogus: unknown parameter"),
        ({"obstacles": {"a": 1}}, r"^obstacles: expected a list"),
        ({"obstacles": [{"radius": 1, "velocity": [0, 0]}]}, r"^obstacles\[0\]\.start: missing"),
        (
            {"obstacles": [{"radius": 1, "velocity": [0, 0], "start": [0, 0]}, {"radius": 1}]},
            r"^obstacles\[1\]: give exactly one of",
        ),
        (
            {
                "obstacles": [
                    {"radius": 1, "velocity": [0, 0], "start": [0, 0]},
                    {"radius": 1, "velocity": [0, 0], "start": [0, 0]},
                    {"radius": 1, "waypoints": [[0, 0], [1, 1]], "speed": 0},
                ]
            },
            r"^obstacles\[2\]\.speed: must be > 0",
        ),
        (
            {"obstacles": [{"radius": -1, "waypoints": [[0, 0]], "speed": 1}]},
            r"^obstacles\[0\]\.radius: must be > 0",
        ),
        (
            {"obstacles": [{"radius": 1, "waypoints": [[0, 0]], "speed": 1, "sped": 2}]},
            r"^obstacles\[0\]\.sped: unknown key",
        ),
        (
            {"obstacles": [{"radius": 1, "trajectory": [[0, 0, 0], [0, 1, 1]]}]},
            r"^obstacles\[0\]\.trajectory: times must be strictly increasing",
        ),
        (
            {"obstacles": [{"radius": 1, "trajectory": [[0, 0]]}]},
            r"^obstacles\[0\]\.trajectory\[0\]: expected a list of 3",
        ),
        (
            {"obstacles": [{"radius": 1, "waypoints": [[0, 0]], "speed": 1, "loop": "yes"}]},
            r"^obstacles\[0\]\.loop: expected true or false",
        ),
        ({"map": {"rows": ["..x"]}}, r"^map"),
    ],
)
def test_errors_name_the_key(changes, message):
    with pytest.raises(ValueError, match=message):
        make(**changes)


def test_missing_required_key():
    d = dict(BASE)
    del d["goal"]
    with pytest.raises(ScenarioError, match=r"^goal: missing"):
        Scenario.from_dict(d)


def test_yaml_file_with_relative_map(tmp_path):
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "m.txt").write_text("....\n....\n")
    (tmp_path / "s.yaml").write_text(
        "map: maps/m.txt\nstart: [0.5, 0.5, 0]\ngoal: [3.5, 1.5]\nplanner: astar\n"
        "obstacles:\n  - {radius: 0.3, trajectory: [[0, 1, 1], [5, 2, 1]], loop: true}\n"
    )
    sc = Scenario.from_yaml(tmp_path / "s.yaml")
    assert sc.grid.shape == (2, 4)
    assert sc.obstacles[0].loop
    (tmp_path / "bad.yaml").write_text("map: [unclosed\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        Scenario.from_yaml(tmp_path / "bad.yaml")


def test_controller_parameters_under_controller_or_the_dwa_alias():
    base = {"map": {"rows": ["...."] * 3}, "start": [0.5, 0.5, 0], "goal": [3.5, 1.5]}
    new = Scenario.from_dict({**base, "controller": {"type": "dwa", "v_samples": 5}})
    old = Scenario.from_dict({**base, "dwa": {"v_samples": 5}})
    assert new.controller_params == old.controller_params
    assert new.controller_params.v_samples == 5 and new.dwa is new.controller_params
    both = {**base, "controller": {"type": "dwa", "dt": 0.2, "predict_time": 1.0}}
    mixed = Scenario.from_dict({**both, "dwa": {"v_samples": 7}})
    assert (mixed.controller_params.dt, mixed.controller_params.v_samples) == (0.2, 7)
    with pytest.raises(ScenarioError, match=r"^controller\.dt: also given under dwa:"):
        Scenario.from_dict({**both, "dwa": {"dt": 0.1}})
    with pytest.raises(ScenarioError, match=r"^dwa: only for controller dwa"):
        Scenario.from_dict({**base, "controller": "pure_pursuit", "dwa": {"v_samples": 5}})
    pp = Scenario.from_dict({**base, "controller": {"type": "pure_pursuit", "lookahead": 1.5}})
    assert pp.controller_params.lookahead == 1.5
    assert pp.controller_params.goal_tolerance == pp.goal_tolerance
    with pytest.raises(ScenarioError, match=r"^controller\.critics: unknown parameter"):
        Scenario.from_dict({**base, "controller": {"type": "pure_pursuit", "critics": []}})
    with pytest.raises(ScenarioError, match=r"^controller\.goal_tolerance: set goal_tolerance"):
        Scenario.from_dict({**base, "controller": {"type": "dwa", "goal_tolerance": 1}})


def test_a_hybrid_pipeline_as_a_list_of_stages_or_its_older_plus_name():
    base = {"map": {"rows": ["." * 12] * 6}, "start": [0.5, 0.5, 0], "goal": [11.5, 5.5]}
    listed = Scenario.from_dict({**base, "planner": ["improved_astar", "prune", "bezier_paper"]})
    assert listed.planner_spec == {
        "type": "hybrid", "search": "improved_astar", "pruner": "prune", "smoothing": "bezier_paper"
    }  # fmt: skip
    plus = Scenario.from_dict({**base, "planner": "improved_astar+prune+bezier_paper"})
    a, b = listed.make_planner(), plus.make_planner()
    pa = a.plan(listed.grid.inflate(0.2), (0, 0), (11, 5))
    pb = b.plan(plus.grid.inflate(0.2), (0, 0), (11, 5))
    np.testing.assert_array_equal(pa.path, pb.path)
    with pytest.raises(ScenarioError, match=r"^planner\[1\]: unknown stage 'smooth'"):
        Scenario.from_dict({**base, "planner": ["astar", "smooth"]})


def test_a_pipeline_stage_given_with_its_parameters():
    base = {"map": {"rows": ["." * 12] * 6}, "start": [0.5, 0.5, 0], "goal": [11.5, 5.5]}
    stages = [
        {"type": "improved_astar", "heuristic": "manhattan"},
        "prune",
        {"type": "g2", "r_min": 1.5},
    ]
    sc = Scenario.from_dict({**base, "planner": stages})
    assert sc.planner_spec["heuristic"] == "manhattan" and sc.planner_spec["r_min"] == 1.5
    planner = sc.make_planner()
    assert (planner.params.heuristic, planner.params.r_min) == ("manhattan", 1.5)
    assert planner._smoother.params.r_min == 1.5  # the stage was built with it
    # a key the stage does not take, or two stages that disagree, are refused by position
    with pytest.raises(ScenarioError, match=r"^planner\[1\]\.r_min: not a parameter of this stage"):
        Scenario.from_dict({**base, "planner": ["astar", {"type": "prune", "r_min": 1.0}]})
    # two stages sharing a parameter (here a smoother registered from outside that takes
    # the pruner's safe_radius) may not set it differently: the pipeline carries one value
    from usvplan.smoothing.prune import Prune
    from usvplan.smoothing.registry import SMOOTHERS

    SMOOTHERS.register("prune_again", Prune)
    try:
        with pytest.raises(ScenarioError, match=r"^planner\[2\]\.safe_radius: set to 0.5 by"):
            Scenario.from_dict(
                {
                    **base,
                    "planner": [
                        "astar",
                        {"type": "prune", "safe_radius": 0.5},
                        {"type": "prune_again", "safe_radius": 0.7},
                    ],
                }
            )
    finally:
        SMOOTHERS.unregister("prune_again")


def test_a_predictor_with_its_parameters_from_the_scenario():
    base = {"map": {"rows": ["...."] * 3}, "start": [0.5, 0.5, 0], "goal": [3.5, 1.5]}
    turn = {"type": "constant_turn", "window": 2.5}
    for sc in (
        Scenario.from_dict({**base, "controller": {"type": "dwa", "predictor": turn}}),
        Scenario.from_dict({**base, "dwa": {"predictor": turn}}),
    ):
        assert sc.controller_params.predictor == "constant_turn"  # the name stays recorded
        ctl = sc.make_controller()
        assert ctl.predictor.params.window == 2.5
        assert ctl.make_predictor().params.window == 2.5  # the timed route's, alike
    with pytest.raises(ScenarioError, match=r"^controller\.predictor\.window"):
        Scenario.from_dict(
            {**base, "controller": {"type": "dwa", "predictor": {**turn, "window": -1}}}
        )
    with pytest.raises(ScenarioError, match=r"predictor: unknown 'oracle'"):
        Scenario.from_dict({**base, "dwa": {"predictor": {"type": "oracle"}}})


def test_lengths_and_speeds_in_marine_units_in_a_scenario():
    base = {"map": {"rows": ["." * 12] * 6}, "start": [0.5, 0.5, 0], "goal": [11.5, 5.5]}
    sc = Scenario.from_dict({
        **base,
        "vehicle": {"v_max": "2 kn", "robot_radius": "0.25 m"},
        "dwa": {"lookahead": "0.001 nm", "sensing_range": "0.01 km"},
        "obstacles": [{"radius": 0.3, "waypoints": [[6, 0.5], [6, 5.5]], "speed": "1 kn"}],
    })  # fmt: skip
    assert sc.vehicle.v_max == pytest.approx(2 * 1852 / 3600)
    assert sc.vehicle.robot_radius == 0.25
    assert (sc.controller_params.lookahead, sc.controller_params.sensing_range) == (1.852, 10.0)
    # 1 kn along the 5 m leg: at 1852/3600 m/s it is 5 / 0.5144 s to the far end
    ob = sc.obstacles[0]
    assert ob.position(5.0 / (1852 / 3600))[1] == pytest.approx(5.5)
    with pytest.raises(ScenarioError, match=r"^vehicle\.v_max: expected a number with a unit"):
        Scenario.from_dict({**base, "vehicle": {"v_max": "2 knts"}})
    with pytest.raises(ScenarioError, match=r"^obstacles\[0\]\.speed: expected a number with a"):
        Scenario.from_dict(
            {**base, "obstacles": [{"radius": 0.3, "waypoints": [[6, 0.5]], "speed": "1 mph"}]}
        )
