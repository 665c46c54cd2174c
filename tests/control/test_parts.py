"""The DWA's parts from outside the package: a plug-in critic, the critic list from a
scenario, the controller registry."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from usvplan.control.base import Command, CommandStatus, Controller, make_controller
from usvplan.control.dwa.controller import DWA, DWAParams, paper_critics
from usvplan.control.dwa.critics import CRITICS, Critic, CriticContext
from usvplan.control.dwa.generator import Trajectories
from usvplan.errors import ParameterError, ScenarioError
from usvplan.maps.grid import GridMap
from usvplan.params import Params, param
from usvplan.sim.scenario import Scenario
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams


class KeepLeftCritic(Critic):
    """Prefers trajectories whose mean y lies far above ``y_min`` (a test plug-in that
    computes its own per-sample quantity from the trajectory arrays) and vetoes those
    that end below ``y_veto``."""

    name = "keep_left"
    may_veto = True

    @dataclasses.dataclass(frozen=True)
    class Params(Params):
        weight: float = param(1.0, low=0.0, doc="weight in Eq. 22")
        y_min: float = param(5.0, unit="m", doc="preferred lowest y")
        y_veto: float = param(-1e9, unit="m", doc="trajectories ending below are inadmissible")

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        out = np.maximum(traj.ys.mean(axis=0) - self.params.y_min, 0.0)
        return np.where(traj.end_pose[:, 1] < self.params.y_veto, -np.inf, out)


@pytest.fixture
def keep_left():
    CRITICS.register("keep_left", KeepLeftCritic)
    yield
    CRITICS.unregister("keep_left")


def straight_run(critics=None, y0=5.0):
    grid = GridMap(np.zeros((10, 20), bool))
    dwa = DWA(DWAParams(), VehicleParams(v_max=1.0), grid, control_period=0.5, critics=critics)
    dwa.reset(np.array([[1.0, y0], [19.0, y0]]))
    return dwa, dwa.compute(State(1.0, y0, 0.0), ObstacleSnapshot.empty(), 0.0)


def test_default_critics_are_the_papers_and_an_explicit_paper_list_changes_nothing():
    _, default = straight_run()
    _, explicit = straight_run(paper_critics(DWAParams()))
    assert default.status == explicit.status == CommandStatus.OK == "ok"
    assert (default.surge, default.omega, default.info["sample"]) == (
        explicit.surge,
        explicit.omega,
        explicit.info["sample"],
    )


def test_the_default_critics_listed_by_name_alone_carry_the_papers_weights():
    # the weights are declared once, in each critic's Params: the bare names give the
    # default list's DWA, weights and the clearance cap included
    names = [c["type"] for c in paper_critics(DWAParams())]
    dwa, _ = straight_run(names)
    assert [c.weight for c in dwa.critics] == [1.0, 0.3, 0.4, 0.3, 0.5, 0.2]
    assert dwa.critics[1].params.cap == DWAParams().clearance_cap == 1.0
    for y0 in (4.0, 5.0):
        _, default = straight_run(y0=y0)
        _, by_name = straight_run(names, y0=y0)
        assert (default.surge, default.omega) == (by_name.surge, by_name.omega)


def test_a_critic_from_outside_the_package_steers_the_choice(keep_left):
    # alone, a plug-in that wants the trajectory high up makes the USV turn left the most
    dwa, cmd = straight_run([{"type": "keep_left", "y_min": 5.0}])
    assert cmd.status == "ok" and cmd.omega > 0.0
    ro = dwa.generator.generate(State(1.0, 5.0, 0.0), 10.0, ObstacleSnapshot.empty(), dwa.goal)
    mean_y = ro.result.ys.mean(axis=0)
    k = cmd.info["sample"]
    assert mean_y[k] == mean_y[ro.screening.admissible].max() > 5.0


def test_a_veto_on_every_sample_falls_back_to_braking(keep_left):
    _, cmd = straight_run([{"type": "heading"}, {"type": "keep_left", "y_veto": 100.0}])
    assert cmd.status == CommandStatus.BRAKING and cmd.surge == 0.0


def test_scenario_critics_and_controller_keys(keep_left):
    base = {"map": {"rows": ["." * 12] * 6}, "start": [0.5, 2.5, 0], "goal": [11.5, 2.5]}
    sc = Scenario.from_dict({**base, "dwa": {"critics": [{"type": "keep_left", "weight": 2.0}]}})
    ctl = sc.make_controller(control_period=0.1)
    assert isinstance(ctl, Controller)
    assert [(c.name, c.weight) for c in ctl.critics] == [("keep_left", 2.0)]
    assert Scenario.from_dict(base).critic_specs is None
    sc2 = Scenario.from_dict({**base, "controller": {"type": "dwa"}, "dwa": {"stuck_time": 9.0}})
    assert sc2.settings.stuck_time == 9.0 and len(sc2.make_controller().critics) == 6
    with pytest.raises(ScenarioError, match=r"^dwa\.critics\[0\]\.weight"):
        Scenario.from_dict({**base, "dwa": {"critics": [{"type": "heading", "weight": -1}]}})
    with pytest.raises(ScenarioError, match=r"^dwa\.critics: unknown critic 'nope'"):
        Scenario.from_dict({**base, "dwa": {"critics": ["nope"]}})
    with pytest.raises(ScenarioError, match=r"^controller\.type: unknown controller 'mpc'"):
        Scenario.from_dict({**base, "controller": "mpc"})


def test_controller_registry_builds_by_name():
    grid = GridMap(np.zeros((4, 4), bool))
    ctl = make_controller({"type": "dwa", "dt": 0.2, "predict_time": 1.0}, VehicleParams(), grid)
    assert isinstance(ctl, DWA) and ctl.params.dt == 0.2 and ctl.control_period == 0.2
    with pytest.raises(ParameterError, match=r"^controller\.nope: unknown parameter"):
        make_controller({"type": "dwa", "nope": 1}, VehicleParams(), grid)
    assert Command(0.5, 0.0, CommandStatus.GOAL).status == "goal"
