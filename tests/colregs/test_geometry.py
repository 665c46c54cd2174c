"""CPA/TCPA, bearings and the rules 13-15 classification, against brute force and by symmetry."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from usvplan.colregs import ColregsParams, Encounter, Role, classify, cpa_tcpa, relative_bearing
from usvplan.colregs.geometry import aspect, velocity

coord = st.floats(-1000, 1000)
vel = st.floats(-10, 10)


@given(coord, coord, vel, vel, coord, coord, vel, vel)
def test_cpa_matches_dense_sampling(x0, y0, vx0, vy0, x1, y1, vx1, vy1):
    if 0 < math.hypot(vx1 - vx0, vy1 - vy0) < 1e-5:
        return  # below 1e-6 m/s the ships count as relatively at rest (documented)
    d, t = cpa_tcpa([x0, y0], [vx0, vy0], [[x1, y1]], [[vx1, vy1]])
    times = np.linspace(-2000, 2000, 400001)
    rel = np.array([x1 - x0, y1 - y0])[None] + times[:, None] * np.array([vx1 - vx0, vy1 - vy0])
    ranges = np.hypot(*rel.T)
    assert d[0] <= ranges.min() + 1e-6  # closed form is the true minimum
    if abs(t[0]) < 1900:  # inside the sampled window: the sample minimum is within one step
        w = math.hypot(vx1 - vx0, vy1 - vy0)
        assert ranges.min() <= d[0] + 0.01 * w + 1e-9


def test_cpa_is_vectorised_and_static_targets():
    d, t = cpa_tcpa([0, 0], [1, 0], [[10, 5], [-10, 0], [3, 4]], [[0, 0], [0, 0], [1, 0]])
    np.testing.assert_allclose(d, [5.0, 0.0, 5.0], atol=1e-12)  # the past CPA at t = -10
    np.testing.assert_allclose(t, [10.0, -10.0, 0.0])


def test_relative_bearing_and_aspect_quadrants():
    # own at origin heading north (pi/2): east is 90 (starboard), west 270 (port).
    pts = [[0, 10], [10, 0], [0, -10], [-10, 0], [10, 10]]
    np.testing.assert_allclose(
        np.degrees(relative_bearing([0, 0], math.pi / 2, pts)), [0, 90, 180, 270, 45], atol=1e-9
    )
    # a target east of us heading west sees us dead ahead
    assert np.degrees(aspect([0, 0], [[50, 0]], [math.pi])[0]) == pytest.approx(0.0, abs=1e-9)


OPPOSITE = {
    Encounter.HEAD_ON: Encounter.HEAD_ON,
    Encounter.CROSSING: Encounter.CROSSING,
    Encounter.OVERTAKING: Encounter.OVERTAKEN,
    Encounter.OVERTAKEN: Encounter.OVERTAKING,
}


@given(
    st.floats(-math.pi, math.pi),
    st.floats(0.5, 5),
    st.floats(-math.pi, math.pi),
    st.floats(0.5, 5),
    st.floats(20, 150),
)
def test_collision_courses_agree_from_both_ships(psi, u, tc, tu, t_hit):
    """On a collision course both ships agree on the type; in a crossing one gives way."""
    own_xy = -t_hit * velocity(psi, u)  # both reach the origin at t_hit
    tgt_xy = -t_hit * velocity(tc, tu)
    if np.hypot(*(own_xy - tgt_xy)) < 1.0:
        return
    own = (own_xy[0], own_xy[1], psi, u)
    k1, r1 = classify(own, [tgt_xy], [tc], [tu], require_risk=False)
    k2, r2 = classify((tgt_xy[0], tgt_xy[1], tc, tu), [own_xy], [psi], [u], require_risk=False)
    rel1 = math.degrees(relative_bearing(own_xy, psi, tgt_xy))
    rel2 = math.degrees(relative_bearing(tgt_xy, tc, own_xy))
    dc = math.degrees(abs((tc - psi) % (2 * math.pi) - math.pi))
    edges = (0, 10, 112.5, 247.5, 350, 360)
    if min(abs(r - e) for r in (rel1, rel2) for e in edges) < 1 or abs(dc - 10) < 1:
        return  # the rules' sectors are not symmetric at their edges
    k1, k2 = Encounter(int(k1[0])), Encounter(int(k2[0]))
    assert k2 == OPPOSITE[k1]
    if k1 == Encounter.CROSSING:
        assert {int(r1[0]), int(r2[0])} == {Role.GIVE_WAY, Role.STAND_ON}
    if k1 == Encounter.HEAD_ON:
        assert r1[0] == r2[0] == Role.GIVE_WAY


def test_overtaking_sector_is_22_5_deg_abaft_the_beam():
    north = math.pi / 2
    ps = ColregsParams()
    # target heading north at 1 m/s; own ship 100 m from it, faster, also heading north
    cases = ((110.0, Encounter.CROSSING), (115.0, Encounter.OVERTAKING),
             (180.0, Encounter.OVERTAKING), (245.0, Encounter.OVERTAKING),
             (250.0, Encounter.CROSSING))  # fmt: skip
    for bearing_from_target_deg, expect in cases:
        b = math.radians(bearing_from_target_deg)
        ox, oy = 100 * math.sin(b), 100 * math.cos(b)  # clockwise from the target's bow (north)
        k, r = classify((ox, oy, north, 3.0), [[0, 0]], [north], [1.0], ps, require_risk=False)
        assert Encounter(int(k[0])) == expect, bearing_from_target_deg
        if expect == Encounter.OVERTAKING:
            assert r[0] == Role.GIVE_WAY


def test_head_on_sector_and_risk_gate():
    north, south = math.pi / 2, -math.pi / 2
    own = (0.0, 0.0, north, 2.0)
    for course_off_deg, expect in ((0, Encounter.HEAD_ON), (9, Encounter.HEAD_ON),
                                   (11, Encounter.CROSSING)):  # fmt: skip
        k, _ = classify(own, [[0, 300]], [south + math.radians(course_off_deg)], [2.0],
                        require_risk=False)  # fmt: skip
        assert Encounter(int(k[0])) == expect
    # same geometry with a large DCPA: no risk, no encounter
    k, r = classify(own, [[200, 300]], [south], [2.0])
    assert (k[0], r[0]) == (Encounter.NONE, Role.NONE)
    # receding target: no encounter
    k, _ = classify(own, [[0, -300]], [south], [2.0])
    assert k[0] == Encounter.NONE


def test_velocity_convention():
    np.testing.assert_allclose(velocity(math.pi / 2, 2.0), [0.0, 2.0], atol=1e-12)
