"""Nomoto ship models: the trial figures come back out of the model, and the vehicle turns
and stops like the ship (the simulator's and the DWA's rate-limited kinematics)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.errors import ParameterError, ScenarioError
from usvplan.sim.scenario import Scenario
from usvplan.vehicle.model import State, VehicleParams, step
from usvplan.vehicle.nomoto import (
    SHIP_PRESETS,
    NomotoShip,
    from_manoeuvres,
    rudder_step_heading,
    ship_named,
    turn_heading,
    vehicle_limits,
)


@settings(max_examples=60, deadline=None)
@given(
    length=st.floats(20.0, 400.0),
    knots=st.floats(4.0, 25.0),
    diameter=st.floats(1.5, 5.0),
    reach=st.floats(0.0, 1.0),
)
def test_the_trial_figures_come_back_out_of_the_model(length, knots, diameter, reach):
    speed = knots * 1852 / 3600
    k = speed / (0.45 * diameter * length * math.radians(35.0))
    earliest = speed / k  # no lag at all
    ship = NomotoShip(length=length, beam=length / 7, speed=speed,
                      tactical_diameter=diameter * length,
                      initial_turning=earliest * 1.01 + reach * 2.5 * length,
                      stopping=10 * length)  # fmt: skip
    gain, t_const, t_u = from_manoeuvres(ship)
    # steady turn at hard-over: a diameter of 0.9 D_T
    assert 2 * speed / (gain * ship.rudder_max) == pytest.approx(0.9 * ship.tactical_diameter)
    # 10 deg of heading after 10 deg of rudder at the initial-turning reach
    t10 = ship.initial_turning / speed
    ten = math.radians(10.0)
    assert rudder_step_heading(gain, t_const, ten, t10) == pytest.approx(ten, rel=1e-9)
    assert t_u * speed == pytest.approx(ship.stopping)


@pytest.mark.parametrize("name", sorted(SHIP_PRESETS))
def test_the_rate_limited_vehicle_turns_onto_the_first_order_circle(name):
    ship = SHIP_PRESETS[name]
    gain, t_const, _ = from_manoeuvres(ship)
    r_max = gain * ship.rudder_max
    times = np.linspace(0.0, 12 * t_const, 601)
    gap = [turn_heading(ship, t) - turn_heading(ship, t, rate_limited=True) for t in times]
    assert max(np.abs(gap)) <= 0.17 * r_max * t_const
    assert abs(gap[-1]) <= 1e-4 * r_max * t_const  # the same lag once turning steadily


def _vehicle(ship):
    lim = vehicle_limits(ship)
    return VehicleParams(
        robot_radius=lim["robot_radius"], v_max=lim["v_max"],
        omega_max=math.radians(lim["max_yaw_rate_deg"]), a_v_max=lim["a_v_max"],
        a_omega_max=math.radians(lim["max_yaw_accel_deg"]),
    )  # fmt: skip


@pytest.mark.parametrize("name", ["ferry", "container", "workboat"])
def test_the_simulated_vehicle_turns_and_stops_like_its_trials(name):
    # hard-over from straight ahead: the transfer at 180 deg (the tactical diameter)
    # within 10 % of the trial figure; engine stopped: it comes to rest in the
    # crash-stop reach (a constant deceleration covers U T_u as the first order does)
    ship = SHIP_PRESETS[name]
    vp = _vehicle(ship)
    s = State(0.0, 0.0, math.pi / 2, ship.speed)
    while math.pi / 2 - s.psi < math.pi - 1e-9 and s.psi < math.pi / 2 + 1e-9:
        s = step(s, ship.speed, -vp.omega_max, 0.25, vp)
    assert s.x == pytest.approx(ship.tactical_diameter, rel=0.10)
    s = State(0.0, 0.0, 0.0, ship.speed)
    while s.u > 0.0:
        s = step(s, 0.0, 0.0, 0.25, vp)
    assert s.x == pytest.approx(ship.stopping, rel=0.01)


def test_a_scenario_vehicle_can_be_a_ship():
    base = {"map": {"rows": ["." * 40] * 40, "resolution": 100.0}, "start": [500, 500, 90],
            "goal": [500, 3500], "planner": "astar", "colregs": True}  # fmt: skip
    sc = Scenario.from_dict({**base, "vehicle": {"ship": "ferry"}})
    lim = vehicle_limits(SHIP_PRESETS["ferry"])
    assert sc.vehicle.robot_radius == 61.0 and sc.vehicle.v_max == pytest.approx(5.144)
    assert sc.vehicle.omega_max == pytest.approx(math.radians(lim["max_yaw_rate_deg"]))
    assert sc.vehicle.a_v_max == pytest.approx(lim["a_v_max"])
    (spec,) = [c for c in sc.critic_specs if isinstance(c, dict) and c["type"] == "colregs"]
    assert (spec["own_length"], spec["own_beam"], spec["tactical_diameter"]) == (122, 20, 366)
    trials = {"length": 50, "speed_kn": 8, "tactical_diameter": 150, "initial_turning": 80,
              "stopping": 300}  # fmt: skip
    given = Scenario.from_dict({**base, "vehicle": {"ship": trials, "v_max": 3.0}})
    assert given.vehicle.v_max == 3.0 and given.vehicle.robot_radius == 25.0
    with pytest.raises(ScenarioError, match=r"^vehicle\.ship: expected one of workboat"):
        Scenario.from_dict({**base, "vehicle": {"ship": "yacht"}})
    with pytest.raises(ScenarioError, match=r"^vehicle\.ship\.tactical_diameter"):
        Scenario.from_dict({**base, "vehicle": {"ship": {"tactical_diameter": -1}}})
    with pytest.raises(ParameterError, match="initial_turning: must exceed"):
        ship_named({"initial_turning": 1.0})
