"""Conformance suite over every registered controller (``CONTROLLERS``).

A controller registered later runs here without editing this file: it must build
from its scenario spec with its defaults, drive the same simulator to the goal on
open water and round an island without touching the map, stop at the goal, and
honour every capability it declares (and a scenario that needs a capability it
does not declare is refused with a typed error naming the key).
"""

from __future__ import annotations

import numpy as np
import pytest

from usvplan.control.base import (
    CONTROLLERS,
    Capability,
    CommandStatus,
    Controller,
    capabilities_of,
    make_controller,
)
from usvplan.errors import ScenarioError
from usvplan.maps.grid import GridMap
from usvplan.prediction.predictors import Predictor
from usvplan.sim.scenario import Scenario
from usvplan.sim.simulator import run
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

NAMES = CONTROLLERS.names()

OPEN = {"map": {"rows": ["." * 20] * 10}, "start": [1.5, 5.0, 0], "goal": [18.5, 5.0]}
ISLAND = {
    "map": {"rows": ["." * 20] * 3 + ["......#######......."] * 4 + ["." * 20] * 3},
    "start": [1.5, 5.0, 0],
    "goal": [18.5, 5.0],
}
FAST = {"planner": "theta_star", "time_limit": 120.0, "physics_dt": 0.1, "control_dt": 0.2}


def scenario(name: str, base: dict, **extra) -> Scenario:
    return Scenario.from_dict({**base, **FAST, "controller": name, **extra})


@pytest.mark.parametrize("name", NAMES)
def test_builds_from_its_spec_with_defaults(name):
    cls = CONTROLLERS.get(name)
    grid = GridMap(np.zeros((6, 6), bool))
    ctl = make_controller(name, VehicleParams(), grid, control_period=0.2)
    assert isinstance(ctl, Controller) and ctl.name == name
    assert isinstance(ctl.params, cls.Params)
    assert all(isinstance(c, Capability) for c in capabilities_of(ctl))


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("world", [OPEN, ISLAND], ids=["open", "island"])
def test_reaches_the_goal_without_touching_the_map(name, world):
    res = run(scenario(name, world))
    assert res.outcome == "reached", res.events
    assert res.trace["dist_static"].min() >= 0.0
    goal = np.array(world["goal"])
    end = np.array([res.trace["x"][-1], res.trace["y"][-1]])
    assert np.hypot(*(end - goal)) <= res.scenario.goal_tolerance


@pytest.mark.parametrize("name", NAMES)
def test_stops_at_the_goal_and_progress_only_shrinks(name):
    sc = scenario(name, OPEN)
    ctl = sc.make_controller(control_period=0.2)
    ctl.reset(np.array([[1.5, 5.0], [18.5, 5.0]]))
    before = ctl.remaining
    ctl.compute(State(6.0, 5.0, 0.0, u=0.5), ObstacleSnapshot.empty(), 1.0)
    assert ctl.remaining < before
    cmd = ctl.compute(State(18.45, 5.0, 0.0), ObstacleSnapshot.empty(), 2.0)
    assert cmd.status == CommandStatus.GOAL and cmd.surge <= 0.0


@pytest.mark.parametrize("name", NAMES)
def test_declared_capabilities_work(name):
    sc = scenario(name, OPEN)
    ctl = sc.make_controller(control_period=0.2)
    can = capabilities_of(ctl)
    if Capability.MARGINS in can:
        ctl.relax_static_margin(0.5 * ctl.static_margin)
        assert ctl.static_margin == 0.5 * sc.controller_params.static_margin
    if Capability.PREDICTOR in can:
        fresh = ctl.make_predictor()
        assert isinstance(fresh, Predictor)
        ctl.set_predictor(fresh)
    if Capability.TIMED_PATH in can:
        ctl.enable_timed_paths(2.0, 1.0)
        # a timed path that waits at x = 8.5 until t = 30 s: the controller may not pass it
        path = np.array([[1.5, 5.0], [8.5, 5.0], [8.5, 5.0], [18.5, 5.0]])
        ctl.follow_timed_path(path, np.array([0.0, 7.0, 30.0, 40.0]))
        cmd = ctl.compute(State(8.5, 5.0, 0.0), ObstacleSnapshot.empty(), 10.0)
        assert cmd.surge <= 1e-9
    if Capability.PROGRESS in can:
        ctl = sc.make_controller(control_period=0.2)
        ctl.reset(np.array([[1.5, 5.0], [18.5, 5.0]]))
        before = ctl.remaining
        ctl.observe(State(9.5, 5.0, 0.0), 1.0)  # told where the vessel is, not asked
        assert ctl.remaining == pytest.approx(before - 8.0, abs=0.3)


@pytest.mark.parametrize("name", NAMES)
def test_a_scenario_needing_a_missing_capability_is_refused(name):
    can = capabilities_of(CONTROLLERS.get(name))
    if Capability.COLREGS not in can:
        with pytest.raises(ScenarioError, match=r"^colregs: "):
            scenario(name, OPEN, colregs=True)
    if Capability.TIMED_PATH not in can:
        sc = Scenario.from_dict({**OPEN, **FAST, "controller": name, "planner": "sipp"})
        with pytest.raises(ScenarioError, match=r"^planner: sipp needs"):
            run(sc)
    if Capability.COLREGS in can and Capability.TIMED_PATH in can:
        assert scenario(name, OPEN, colregs=True).controller_spec["type"] == name


@pytest.mark.parametrize("name", NAMES)
def test_timed_route_through_the_same_simulator(name):
    if Capability.TIMED_PATH not in capabilities_of(CONTROLLERS.get(name)):
        pytest.skip(f"{name} declares no timed_path capability (refusal tested above)")
    # two discs sweeping across the way at the vessel's speed, their tracks known ahead
    vessel = {"robot_radius": 0.2, "v_max": 0.5, "max_yaw_rate_deg": 90, "max_yaw_accel_deg": 360}
    sweepers = [
        {"radius": 0.4, "waypoints": [[x, 0.5], [x, 7.5]], "speed": 0.5, "loop": True,
         "start_time": phase}
        for x, phase in ((4.0, 0.0), (8.0, 2.0))
    ]  # fmt: skip
    sc = Scenario.from_dict({
        "map": {"rows": ["." * 120] * 80, "resolution": 0.1}, "start": [1.05, 4.05, 0.0],
        "goal": [11.05, 4.05], "goal_tolerance": 0.5, "time_limit": 90.0, "vehicle": vessel,
        "planner": {"type": "sipp", "futures": "known"}, "obstacles": sweepers,
        "controller": name,
    })  # fmt: skip
    res = run(sc)
    assert res.outcome == "reached", res.events
    assert any(e.kind == "replanned" and "timed" in e.detail for e in res.events)
    assert res.summary()["min_dist_moving_m"] >= 0.0
