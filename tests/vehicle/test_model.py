"""3-DOF kinematics against closed forms, and the limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.errors import ParameterError
from usvplan.vehicle.model import State, VehicleParams, step, track_command, wrap_angle


def drive(state: State, u: float, r: float, dt: float, n: int, **kw: object) -> State:
    for _ in range(n):
        state = step(state, u, r, dt, **kw)
    return state


def test_straight_line_closed_form():
    s = drive(State(1.0, 2.0, math.radians(30.0), 0.8), 0.8, 0.0, 0.05, 200)
    # 10 s at 0.8 m/s along 30 degrees
    assert s.x == pytest.approx(1.0 + 8.0 * math.cos(math.radians(30)), abs=1e-12)
    assert s.y == pytest.approx(2.0 + 8.0 * math.sin(math.radians(30)), abs=1e-12)
    assert s.psi == pytest.approx(math.radians(30.0), abs=1e-15)


@given(
    u=st.floats(0.05, 3.0),
    r=st.floats(0.02, 1.0).map(lambda v: v) | st.floats(-1.0, -0.02),
    dt=st.sampled_from([0.01, 0.1, 0.5, 2.0]),
    psi0=st.floats(-math.pi, math.pi),
)
@settings(max_examples=60, deadline=None)
def test_circle_of_radius_u_over_r(u, r, dt, psi0):
    """Every point lies on the circle of radius u/r around the turn centre, at any dt."""
    radius = u / r  # signed: > 0 turns left (counter-clockwise)
    cx, cy = -radius * math.sin(psi0), radius * math.cos(psi0)
    s = State(0.0, 0.0, psi0)
    for k in range(1, 25):
        s = step(s, u, r, dt)
        assert math.hypot(s.x - cx, s.y - cy) == pytest.approx(abs(radius), rel=1e-9, abs=1e-9)
        expected = psi0 + r * dt * k
        assert wrap_angle(s.psi - expected) == pytest.approx(0.0, abs=1e-9)


def test_quarter_circle_endpoint():
    s = step(State(0.0, 0.0, 0.0), 2.0, 0.5, math.pi)  # radius 4, a quarter turn
    assert (s.x, s.y) == pytest.approx((4.0, 4.0), abs=1e-12)
    assert s.psi == pytest.approx(math.pi / 2, abs=1e-12)


def test_heading_integration_and_wrap():
    s = drive(State(0.0, 0.0, 0.0), 0.0, 0.3, 0.1, 100)  # 3 rad in place
    assert (s.x, s.y) == (0.0, 0.0)
    assert s.psi == pytest.approx(3.0, abs=1e-12)
    s = drive(s, 0.0, 0.3, 0.1, 10)  # 3.3 rad wraps to 3.3 - 2 pi
    assert s.psi == pytest.approx(3.3 - 2 * math.pi, abs=1e-12)


def test_acceleration_limits_ramp():
    lim = VehicleParams(v_max=1.0, a_v_max=0.2, omega_max=0.5, a_omega_max=0.1)
    s = State(0.0, 0.0, 0.0)
    speeds, rates = [], []
    for _ in range(60):
        s = step(s, 5.0, 5.0, 0.1, lim)
        speeds.append(s.u)
        rates.append(s.r)
    assert speeds[0] == pytest.approx(0.02)
    assert speeds[9] == pytest.approx(0.2)
    assert max(speeds) == 1.0  # clipped at v_max after 5 s
    assert rates[9] == pytest.approx(0.1)
    assert max(rates) == pytest.approx(0.5)
    assert np.all(np.diff(speeds) <= 0.02 + 1e-12)


def test_track_command_clips_to_range():
    lim = VehicleParams(v_min=0.1, v_max=1.0, a_v_max=10.0, omega_max=0.3, a_omega_max=10.0)
    assert track_command(0.5, 0.0, -1.0, -2.0, 1.0, lim) == (0.1, -0.3)


def test_current_drifts_and_gives_sway():
    s = drive(State(0.0, 0.0, 0.0), 0.0, 0.0, 0.5, 20, current=(0.0, 0.2))
    assert (s.x, s.y) == pytest.approx((0.0, 2.0))
    assert s.v == pytest.approx(0.2)  # current from starboard to port: +sway


def test_params_validation():
    with pytest.raises(ParameterError, match="v_min"):
        VehicleParams(v_min=2.0, v_max=1.0)
    with pytest.raises(ParameterError, match="robot_radius"):
        VehicleParams(robot_radius=0.0)
