"""Predictors of the moving obstacles, the time-grown discs, and evasion that holds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.control.dwa._kernels.structs import SampleSet
from usvplan.control.dwa.controller import DWA, DWAParams
from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.prediction.predictors import PREDICTORS, ConstantTurn, ConstantVelocity
from usvplan.sim.api import simulate
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams


def circle_snapshot(centre, radius, rate, phase, t):
    """A disc on a circle (counter-clockwise for ``rate > 0``) at time ``t``."""
    a = phase + rate * t
    pos = np.array([[centre[0] + radius * math.cos(a), centre[1] + radius * math.sin(a)]])
    vel = np.array([[-radius * rate * math.sin(a), radius * rate * math.cos(a)]])
    return ObstacleSnapshot(pos, vel, np.array([0.5]), t=t)


circles = st.tuples(
    st.floats(-20, 20),
    st.floats(-20, 20),
    st.floats(0.5, 10.0),  # radius [m]
    # rate [rad/s]: the speed R |w| >= 0.1 m/s stays above ConstantTurn's min_speed
    st.floats(0.2, 1.5).flatmap(lambda w: st.sampled_from([w, -w])),
    st.floats(-math.pi, math.pi),
    st.sampled_from([0.1, 0.2, 0.25]),  # control period [s]
)


@settings(max_examples=60, deadline=None)
@given(circles)
def test_constant_turn_predicts_a_disc_on_a_circle_exactly(c):
    cx, cy, radius, rate, phase, period = c
    pred = ConstantTurn()
    for i in range(4):  # a short observed track
        snap = circle_snapshot((cx, cy), radius, rate, phase, i * period)
        pred.observe(snap)
    assert pred.turn_rates(snap)[0] == pytest.approx(rate, abs=1e-9)
    dt, n = 0.2, 30
    track = pred.predict(snap, dt, n)
    t_now = snap.t
    truth = np.array(
        [
            circle_snapshot((cx, cy), radius, rate, phase, t_now + k * dt).positions[0]
            for k in range(n + 1)
        ]
    )
    np.testing.assert_allclose(track[:, 0], truth, atol=1e-8 * max(1.0, radius))


@settings(max_examples=60, deadline=None)
@given(circles)
def test_constant_velocity_leaves_the_circle_by_the_closed_form_amount(c):
    cx, cy, radius, rate, phase, _ = c
    snap = circle_snapshot((cx, cy), radius, rate, phase, 0.0)
    dt, n = 0.2, 20
    track = ConstantVelocity().predict(snap, dt, n)
    t = dt * np.arange(n + 1)
    truth = np.array([circle_snapshot((cx, cy), radius, rate, phase, tk).positions[0] for tk in t])
    err = np.hypot(*(track[:, 0] - truth).T)
    # the tangent line vs the arc: |R (1, w t) - R (cos w t, sin w t)| in the disc's frame
    wt = abs(rate) * t
    expected = radius * np.hypot(1.0 - np.cos(wt), wt - np.sin(wt))
    np.testing.assert_allclose(err, expected, atol=1e-8 * max(1.0, radius))
    assert err[-1] > 0.0


def test_constant_turn_on_a_straight_track_is_constant_velocity_and_forgets_a_new_set():
    pred = ConstantTurn()
    vel = np.array([[1.0, -0.5], [0.0, 2.0]])
    for i in range(3):
        snap = ObstacleSnapshot(
            np.array([[0.0, 0.0], [1.0, 1.0]]) + i * 0.1 * vel, vel, np.ones(2), t=0.1 * i
        )
        pred.observe(snap)
    np.testing.assert_allclose(pred.predict(snap, 0.1, 10), snap.predict(1.0, 0.1), atol=1e-12)
    # another number of discs: no turn rate from the old track
    one = ObstacleSnapshot(np.zeros((1, 2)), np.array([[1.0, 0.0]]), np.ones(1), t=0.4)
    pred.observe(one)
    assert pred.turn_rates(one).tolist() == [0.0]


def test_predictors_are_built_by_name_and_a_bad_name_is_refused():
    assert isinstance(PREDICTORS.make({"type": "constant_turn", "window": 2.0}), ConstantTurn)
    with pytest.raises(ParameterError, match="predictor"):
        DWAParams(predictor="oracle")
    with pytest.raises(ParameterError, match="window"):
        PREDICTORS.make({"type": "constant_turn", "window": -1.0})


@pytest.mark.parametrize("growth", [0.05, 0.1, 0.3])
@pytest.mark.parametrize("rim", [1.03, 1.37, 2.21])  # off the step lattice
def test_a_grown_disc_is_met_at_the_step_its_radius_reaches_the_margin(growth, rim):
    # The USV at rest (every sample v = 0, w = 0: the chord terms vanish) and a disc
    # at rest whose rim is ``rim`` from the hull centre: the predicted disc grows by
    # growth * t, so it meets the margin robot_radius + safety_margin at the first
    # step k with rim < margin + growth k dt.
    veh = VehicleParams(robot_radius=0.2, v_max=0.5)
    p = DWAParams(dt=0.2, predict_time=10.0, safety_margin=0.4, prediction_growth=growth)
    dwa = DWA(p, veh, GridMap(np.zeros((60, 60), bool)), control_period=0.2)
    snap = ObstacleSnapshot(np.array([[30.0 + rim + 0.5, 30.0]]), np.zeros((1, 2)), np.array([0.5]))
    samples = SampleSet(np.zeros(3), np.zeros(3), np.zeros(3), 0.0)
    ro = dwa.generator.roll(State(30.0, 30.0, 0.0), samples, snap, np.array([50.0, 30.0]))
    k = math.floor((rim - 0.6) / (growth * p.dt) + 1e-9) + 1
    expected = k if k <= dwa.n_steps else dwa.n_steps + 1
    assert ro.result.collide_step.tolist() == [expected] * 3
    # without growth it is never met
    p0 = DWAParams(dt=0.2, predict_time=10.0, safety_margin=0.4)
    dwa0 = DWA(p0, veh, GridMap(np.zeros((60, 60), bool)), control_period=0.2)
    ro0 = dwa0.generator.roll(State(30.0, 30.0, 0.0), samples, snap, np.array([50.0, 30.0]))
    assert ro0.result.collide_step.tolist() == [dwa0.n_steps + 1] * 3


def _circle_track(cx, cy, radius, speed, phase, knots=200):
    rate = speed / radius
    ts = np.linspace(0.0, 2.0 * math.pi / rate, knots + 1)
    return [
        [
            float(t),
            cx + radius * math.cos(phase + rate * t),
            cy + radius * math.sin(phase + rate * t),
        ]
        for t in ts
    ]


NEW_DWA = {"predictor": "constant_turn", "prediction_growth": 0.1, "last_resort": "time_to_contact"}


@pytest.mark.parametrize("phase", [0.0, 1.57, 3.14, 4.71])
def test_a_disc_four_times_faster_crossing_the_route_hits_the_old_dwa_not_the_new(phase):
    # A 0.5 m disc circling at 2 m/s (radius 3 m) across the straight route of a
    # 0.5 m/s vessel: predicted at constant velocity and braked for, it catches the
    # vessel; predicted on its turn, grown with time, with the contact put off when
    # nothing is clear, the vessel gets through.
    sc = {
        "map": {"rows": ["." * 24] * 16, "resolution": 1.0},
        "start": [1.5, 8.0, 0.0],
        "goal": [22.5, 8.0],
        "goal_tolerance": 0.5,
        "time_limit": 80.0,
        "planner": "astar",
        "vehicle": {
            "robot_radius": 0.2,
            "v_max": 0.5,
            "max_yaw_rate_deg": 90.0,
            "max_yaw_accel_deg": 360.0,
        },
        "obstacles": [
            {
                "name": "m",
                "radius": 0.5,
                "trajectory": _circle_track(12.0, 8.0, 3.0, 2.0, phase),
                "loop": True,
            }
        ],
    }
    old = simulate(sc)
    new = simulate({**sc, "dwa": NEW_DWA})
    assert old.outcome == "collision"
    assert new.outcome == "reached"
    assert new.summary()["min_dist_moving_m"] > 0.2


def test_the_last_resort_moves_out_of_a_faster_movers_way_instead_of_braking_in_it():
    # At rest, heading +x, a disc at 2 m/s coming up +y straight at the hull: no sample
    # keeps the safety margin, braking is hit at (4 - 0.7) / 2 = 1.65 s; the last resort
    # drives on (out of the disc's track) and its hull contact comes later or never.
    veh = VehicleParams(robot_radius=0.2, v_max=0.5, a_v_max=0.5)
    grid = GridMap(np.zeros((200, 200), bool), resolution=0.1)
    snap = ObstacleSnapshot(np.array([[10.0, 6.0]]), np.array([[0.0, 2.0]]), np.array([0.5]))
    state = State(10.0, 10.0, 0.0)
    cmds = {}
    for resort in ("clearance", "time_to_contact"):
        dwa = DWA(DWAParams(last_resort=resort), veh, grid, control_period=0.1)
        dwa.reset(np.array([[10.0, 10.0], [19.0, 10.0]]))
        cmds[resort] = dwa.compute(state, snap, 0.0)
        assert cmds[resort].info["n_feasible"] == 0
    new = cmds["time_to_contact"]
    assert str(new.status) == "evading"
    ro = dwa.generator.generate(state, 1.0, snap, dwa.goal)
    brake = int(np.argmin(ro.samples.surge))
    k = new.info["sample"]
    # the hull contact, recomputed by hand along the two trajectories
    t = ro.setup.dt * np.arange(ro.setup.n_steps + 1)
    disc = np.array([10.0, 6.0]) + t[:, None] * np.array([0.0, 2.0])

    def first_contact(i):
        d = np.hypot(ro.result.xs[:, i] - disc[:, 0], ro.result.ys[:, i] - disc[:, 1]) - 0.7
        hits = np.flatnonzero(d[1:] < 0.0)
        return hits[0] + 1 if hits.size else ro.setup.n_steps + 1

    assert ro.samples.surge[brake] == 0.0
    assert first_contact(brake) == 17  # 1.65 s, step 0.1 s
    assert ro.samples.surge[k] > 0.0 or ro.samples.accel[k] > 0.0  # it moves
    assert first_contact(k) > first_contact(brake)


def test_a_predictor_registered_from_outside_can_be_chosen_by_name():
    PREDICTORS.register("standing_still", ConstantVelocity)
    try:
        assert DWAParams(predictor="standing_still").predictor == "standing_still"
    finally:
        PREDICTORS.unregister("standing_still")
    with pytest.raises(ParameterError, match="standing_still"):
        DWAParams(predictor="standing_still")
