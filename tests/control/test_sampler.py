"""The dynamic window V_m ∩ V_d and its samples."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.control.dwa.sampler import sample_window, window
from usvplan.vehicle.model import VehicleParams

LIM = VehicleParams(v_min=0.0, v_max=2.0, omega_max=1.0, a_v_max=0.5, a_omega_max=2.0)


def test_window_edges():
    assert window(1.0, 0.2, LIM, 0.4) == pytest.approx((0.8, 1.2, -0.6, 1.0))
    assert window(1.9, 0.0, LIM, 1.0) == pytest.approx((1.4, 2.0, -1.0, 1.0))
    assert window(0.1, 0.0, LIM, 1.0) == pytest.approx((0.0, 0.6, -1.0, 1.0))


def test_speed_cap_lowers_upper_edge_only_to_lower_edge():
    assert window(1.0, 0.0, LIM, 0.4, v_cap=0.9)[:2] == pytest.approx((0.8, 0.9))
    assert window(1.0, 0.0, LIM, 0.4, v_cap=0.1)[:2] == pytest.approx((0.8, 0.8))


@given(
    v0=st.floats(0.0, 2.0),
    w0=st.floats(-1.0, 1.0),
    dt=st.floats(0.05, 2.0),
    nv=st.integers(1, 12),
    nw=st.integers(1, 12),
)
@settings(max_examples=80, deadline=None)
def test_samples_inside_window_and_contain_present_and_brake(v0, w0, dt, nv, nw):
    vs, ws, accs = sample_window(v0, w0, LIM, dt, nv, nw)
    assert not accs.any()
    v_lo, v_hi, w_lo, w_hi = window(v0, w0, LIM, dt)
    assert vs.shape == ws.shape == (3 + nv * (nw + 2),)
    assert np.all((vs >= v_lo - 1e-12) & (vs <= v_hi + 1e-12))
    assert np.all((ws >= w_lo - 1e-12) & (ws <= w_hi + 1e-12))
    assert (vs[0], ws[0]) == pytest.approx((v0, w0))  # present motion first
    assert vs[1] == pytest.approx(max(0.0, v0 - 0.5 * dt))  # hardest brake
    assert ws[1] == 0.0 or not (w_lo <= 0.0 <= w_hi)
    assert v_hi in vs and v_lo in vs
    if w_lo <= 0.0 <= w_hi:
        assert np.count_nonzero(ws[3:] == 0.0) >= nv  # straight ahead at every speed


def test_yaw_grid_is_denser_near_present_rate():
    _vs, ws, _ = sample_window(1.0, 0.0, LIM, 1.0, 1, 9)
    grid = np.sort(ws[5:])
    steps = np.diff(grid)
    assert grid[0] == -1.0 and grid[-1] == 1.0
    assert steps[len(steps) // 2] < steps[0]
    assert math.isclose(np.abs(grid).min(), 0.0, abs_tol=1e-12)


def test_accelerating_family():
    vs, ws, accs = sample_window(0.5, 0.1, LIM, 0.4, 3, 4, accelerating=True)
    base = 3 + 3 * 6
    assert vs.size == base + 6
    assert np.all(accs[:base] == 0.0) and np.all(accs[base:] == 0.5)
    assert np.all(vs[base:] == pytest.approx(0.7))  # the window's top speed
    assert sorted(ws[base:]) == sorted(ws[base - 6 : base])
    # no room to speed up: no accelerating samples
    assert sample_window(2.0, 0.0, LIM, 0.4, 3, 4, accelerating=True)[0].size == base
