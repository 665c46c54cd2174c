"""The encounter tracker's hysteresis, and ship domains."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from usvplan.colregs import (
    ColregsParams,
    DomainParams,
    Encounter,
    EncounterTracker,
    Role,
    domain_axes,
    domain_distance,
    hull_points,
)

NORTH, SOUTH, WEST = math.pi / 2, -math.pi / 2, math.pi


def test_tracker_keeps_type_and_role_while_the_geometry_changes():
    """A crossing give-way encounter stays so while own turns (the target would then be ahead)."""
    tr = EncounterTracker(ColregsParams(hold_time=2.0))
    # target on the starboard bow heading west, collision course at t = 100 s
    kinds, roles = [], []
    own = np.array([0.0, -200.0])
    tgt = np.array([200.0, 0.0])
    psi = NORTH
    for step in range(200):
        t = float(step)
        if step > 20:  # own ship turns to starboard to pass astern, up to 60 deg
            psi = max(NORTH - math.radians(60), psi - math.radians(3))
        k, r = tr.update(t, (*own, psi, 2.0), [7], [tgt], [WEST], [2.0])
        kinds.append(int(k[0]))
        roles.append(int(r[0]))
        own = own + 2.0 * np.array([math.cos(psi), math.sin(psi)])
        tgt = tgt + np.array([-2.0, 0.0])
    first = kinds.index(Encounter.CROSSING)
    end = tr.records[0].t_end
    assert end is not None and first < end
    active = np.array(kinds[first : int(end)])
    assert np.all(active == Encounter.CROSSING)  # never re-classified, never flips
    assert np.all(np.array(roles[first : int(end)]) == Role.GIVE_WAY)
    assert np.all(np.array(kinds[int(end) :]) == Encounter.NONE)
    rec = tr.records[0].to_dict()
    assert rec["type"] == "crossing" and rec["role"] == "give_way" and len(tr.records) == 1
    assert rec["tcpa_at_detection"] > 0


def test_tracker_end_needs_the_hold_time_and_missing_targets_end():
    ps = ColregsParams(hold_time=10.0, clear_range=50.0)
    tr = EncounterTracker(ps)
    tr.update(0.0, (0, 0, NORTH, 2.0), ["a"], [[0, 300]], [SOUTH], [2.0])
    # past and clear at t = 100 .. 105: not yet ended (5 s < 10 s)
    for t in (100.0, 105.0):
        k, _ = tr.update(t, (0, 400, NORTH, 2.0), ["a"], [[0, -100]], [SOUTH], [2.0])
        assert k[0] == Encounter.HEAD_ON
    k, _ = tr.update(110.0, (0, 400, NORTH, 2.0), ["a"], [[0, -100]], [SOUTH], [2.0])
    assert k[0] == Encounter.NONE and tr.records[0].t_end == 110.0
    tr.update(120.0, (0, 0, NORTH, 2.0), ["b"], [[0, 300]], [SOUTH], [2.0])
    tr.update(121.0, (0, 0, NORTH, 2.0), [], np.zeros((0, 2)), [], [])
    assert tr.records[1].t_end == 121.0 and tr.active("b") is None


def test_kijima_domain_grows_with_speed_and_fujii_does_not():
    slow, fast = domain_axes([50.0, 50.0], [2.0, 8.0])
    assert np.all(fast > slow)
    assert fast[2] > fast[3]  # starboard side wider than port
    np.testing.assert_allclose(domain_axes(50.0, [1.0, 9.0], DomainParams(model="fujii")),
                               [[200, 200, 80, 80]] * 2)  # fmt: skip


@given(
    st.floats(-100, 100), st.floats(-100, 100), st.floats(-math.pi, math.pi),
    st.floats(0.01, 1.0),
)  # fmt: skip
def test_domain_distance_sign_and_boundary(px, py, heading, scale):
    ax = np.array([40.0, 20.0, 15.0, 10.0])
    d = domain_distance(np.array([px, py]), np.zeros(2), heading, ax)
    # the same point scaled onto the boundary along its ray: distance 0 there
    c, s = math.cos(heading), math.sin(heading)
    along, left = px * c + py * s, -px * s + py * c
    a = ax[0] if along >= 0 else ax[1]
    b = ax[3] if left >= 0 else ax[2]
    rho = math.hypot(along / a, left / b)
    if rho < 1e-9:
        return
    assert (d < 0) == (rho < 1)
    on = np.array([px, py]) / rho
    assert abs(float(domain_distance(on, np.zeros(2), heading, ax))) < 1e-9
    # radial distance: moving along the ray changes it one for one
    r = math.hypot(px, py)
    step = np.array([px, py]) * (1 + scale / r)
    moved = float(domain_distance(step, np.zeros(2), heading, ax))
    assert abs(moved - float(d) - scale) < 1e-9


def test_domain_distance_broadcasts_trajectories_against_targets():
    pts = np.random.default_rng(0).uniform(-50, 50, (5, 4, 2))  # (S, T, 2)
    centres = np.random.default_rng(1).uniform(-50, 50, (4, 3, 2))  # (T, K, 2)
    heading = np.array([0.0, 1.0, 2.0])
    ax = np.array([[30, 20, 10, 8], [20, 20, 10, 10], [40, 10, 15, 12.0]])
    d = domain_distance(pts[:, :, None, :], centres[None], heading, ax)
    assert d.shape == (5, 4, 3)
    i, j, k = 3, 2, 1
    assert d[i, j, k] == domain_distance(pts[i, j], centres[j, k], heading[k], ax[k])


def test_hull_points_rotate_with_heading():
    pts = hull_points(np.array([10.0, 5.0]), math.pi / 2, 4.0, 2.0)
    np.testing.assert_allclose(pts[0], [10.0, 7.0], atol=1e-12)  # bow points north
    np.testing.assert_allclose(pts[3], [11.0, 7.0], atol=1e-12)  # starboard bow corner (east)
