"""Theta*: exact line of sight, any-angle paths never longer than A*."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _plan_geometry import path_clear, segment_clear
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from usvplan.planning import PLANNERS, PlanStatus
from usvplan.planning.theta_star import line_of_sight

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _free_pair(rng, occ):
    free = np.argwhere(~occ)
    i, j = rng.choice(len(free), size=2, replace=False)
    return (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.05, 0.4),
    corner=st.sampled_from(["no-cut", "cut"]),
)
def test_line_of_sight_matches_exact_geometry(seed, density, corner):
    rng = np.random.default_rng(seed)
    occ = rng.random((12, 12)) < density
    assume((~occ).sum() >= 2)
    for _ in range(20):
        a, b = _free_pair(rng, occ)
        centres = (np.add(a, 0.5), np.add(b, 0.5))
        assert line_of_sight(occ, a, b, corner) == segment_clear(occ, *centres, corner), (a, b)


def test_line_of_sight_vertex_rules():
    occ = np.zeros((2, 2), dtype=bool)
    occ[0, 1] = True  # one square beside the diagonal (0,0) -> (1,1)
    assert not line_of_sight(occ, (0, 0), (1, 1), "no-cut")
    assert line_of_sight(occ, (0, 0), (1, 1), "cut")
    occ[1, 0] = True  # both flanks: squeezing between diagonal obstacles
    assert not line_of_sight(occ, (0, 0), (1, 1), "cut")
    assert not line_of_sight(occ, (0, 0), (5, 5))  # outside the map


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.0, 0.4),
    corner=st.sampled_from(["no-cut", "cut"]),
)
def test_never_longer_than_astar_and_clear(seed, density, corner):
    rng = np.random.default_rng(seed)
    occ = rng.random((20, 20)) < density
    assume((~occ).sum() >= 2)
    start, goal = _free_pair(rng, occ)
    astar = PLANNERS.make("astar", corner=corner).plan(occ, start, goal)
    theta = PLANNERS.make("theta_star", corner=corner).plan(occ, start, goal)
    assert theta.status is astar.status
    if astar.status is PlanStatus.FOUND:
        assert theta.length <= astar.length + 1e-9
        assert path_clear(occ, theta.path, corner)
        assert theta.length >= math.dist(start, goal) - 1e-9
        np.testing.assert_array_equal(theta.path, np.asarray(theta.cells) + 0.5)


def test_open_water_is_one_straight_segment():
    occ = np.zeros((30, 40), dtype=bool)
    r = PLANNERS.make("theta_star").plan(occ, (1, 2), (37, 25))
    assert r.cells.tolist() == [[1, 2], [37, 25]]
    assert math.isclose(r.length, math.hypot(36, 23))
    assert r.turning_points == 0


@pytest.mark.parametrize("corner", ["no-cut", "cut"])
def test_goes_round_a_wall_through_its_end_corner(corner):
    occ = np.zeros((9, 9), dtype=bool)
    occ[0:6, 4] = True  # wall from the bottom, top end at y = 6
    r = PLANNERS.make("theta_star", corner=corner).plan(occ, (1, 1), (7, 1))
    assert path_clear(occ, r.path, corner)
    # no path beats the taut string over the wall's top corners (4, 6) and (5, 6)
    lower_bound = math.dist((1.5, 1.5), (4, 6)) + 1 + math.dist((5, 6), (7.5, 1.5))
    astar = PLANNERS.make("astar", corner=corner).plan(occ, (1, 1), (7, 1))
    assert lower_bound - 1e-9 <= r.length < astar.length - 1e-6
    assert r.turning_points <= 3 < astar.turning_points


def test_line_of_sight_rejects_an_unknown_corner_rule():
    from usvplan.errors import ParameterError

    with pytest.raises(ParameterError, match="corner"):
        line_of_sight(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), "nocut")
