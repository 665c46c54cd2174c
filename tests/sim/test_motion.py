"""Motion models: the registry builds the scenario's obstacles; a model added from outside."""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numpy as np
import pytest

from usvplan.errors import ScenarioError
from usvplan.params import Params, param
from usvplan.sim._checks import numbers
from usvplan.sim.motion import MOTION_MODELS, Waypoints
from usvplan.sim.obstacles import MovingObstacle
from usvplan.sim.scenario import Scenario

BASE = {"map": {"rows": ["." * 10] * 10}, "start": [0.5, 0.5, 0], "goal": [9.5, 9.5]}


@dataclasses.dataclass(frozen=True)
class ParkedParams(Params):
    at: tuple[float, float] = param((0.0, 0.0), unit="m", doc="where it lies")


class Parked:
    """A plug-in model: an obstacle that never moves (``parked: [x, y]``)."""

    name: ClassVar[str] = "parked"
    Params: ClassVar[type] = ParkedParams
    keys: ClassVar[frozenset[str]] = frozenset({"parked"})

    def __init__(self, params: ParkedParams) -> None:
        self.params = params

    @classmethod
    def parse(cls, item, where):
        return ParkedParams(at=numbers(item["parked"], f"{where}.parked", 2))

    def obstacle(self, radius: float) -> MovingObstacle:
        return MovingObstacle.along_waypoints([self.params.at], speed=1.0, radius=radius)


def test_a_motion_model_from_outside_the_package():
    MOTION_MODELS.register("parked", Parked)
    try:
        sc = Scenario.from_dict({**BASE, "obstacles": [{"radius": 0.5, "parked": [4, 5]}]})
        ob = sc.obstacles[0]
        assert ob.position([0.0, 50.0]).tolist() == [[4.0, 5.0], [4.0, 5.0]]
        with pytest.raises(ScenarioError, match=r"^obstacles\[0\]\.parked\[1\]: expected a finite"):
            Scenario.from_dict({**BASE, "obstacles": [{"radius": 0.5, "parked": [4, "x"]}]})
    finally:
        MOTION_MODELS.unregister("parked")
    with pytest.raises(ScenarioError, match="give exactly one of"):
        Scenario.from_dict({**BASE, "obstacles": [{"radius": 0.5, "parked": [4, 5]}]})


def test_registered_models_build_what_the_scenario_builds():
    item = {"radius": 0.3, "waypoints": [[0, 0], [3, 0], [3, 4]], "speed": 0.5, "loop": True}
    sc = Scenario.from_dict({**BASE, "obstacles": [item]})
    direct = Waypoints(Waypoints.parse(item, "x")).obstacle(0.3)
    t = np.linspace(0.0, 40.0, 81)
    np.testing.assert_array_equal(sc.obstacles[0].position(t), direct.position(t))
    assert Waypoints.Params().speed == 1.0
