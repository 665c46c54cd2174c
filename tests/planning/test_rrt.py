"""RRT: seeded reproducibility, exact collision checks, budgets."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from _plan_geometry import segment_clear
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.planning import PLANNERS, Budget, PlanStatus
from usvplan.planning._paths import padded_state
from usvplan.planning.rrt import segment_free

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _maze():
    occ = np.zeros((30, 30), dtype=bool)
    occ[0:22, 10] = True
    occ[8:30, 20] = True
    return occ


def test_same_seed_same_path_other_seed_other_path():
    occ = _maze()
    a = PLANNERS.make("rrt", seed=5).plan(occ, (2, 2), (27, 27))
    b = PLANNERS.make("rrt", seed=5).plan(occ, (2, 2), (27, 27))
    c = PLANNERS.make("rrt", seed=6).plan(occ, (2, 2), (27, 27))
    assert a.found and b.found and c.found
    np.testing.assert_array_equal(a.path, b.path)
    assert a.expansions == b.expansions
    assert not np.array_equal(a.path, c.path)


@pytest.mark.parametrize("seed", range(5))
def test_paths_collision_free_and_steps_bounded(seed):
    occ = _maze()
    p = PLANNERS.make("rrt", seed=seed, step_cells=1.5, goal_tolerance_cells=3.0)
    r = p.plan(GridMap(occ, resolution=0.25, origin=(1.0, 2.0)), (2, 2), (27, 27))
    assert r.found and r.cells is None
    pts = (r.path - np.array([1.0, 2.0])) / 0.25
    np.testing.assert_allclose(pts[0], [2.5, 2.5])
    np.testing.assert_allclose(pts[-1], [27.5, 27.5])
    steps = np.hypot(*np.diff(pts, axis=0).T)
    assert np.all(steps[:-1] <= 1.5 + 1e-9) and steps[-1] <= 3.0 + 1e-9
    for a, b in itertools.pairwise(pts):
        assert segment_clear(occ, a, b, "no-cut")  # touching counts as collision


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), density=st.floats(0.05, 0.5))
def test_segment_check_matches_exact_geometry(seed, density):
    rng = np.random.default_rng(seed)
    occ = rng.random((10, 10)) < density
    state, wp = padded_state(GridMap(occ))
    for _ in range(40):
        a = rng.uniform(0.0, 10.0, 2)
        b = a + rng.normal(0.0, 2.5, 2)
        ours = segment_free(state, wp, a[0], a[1], b[0], b[1])
        assert ours == segment_clear(occ, a, b, "no-cut"), (a, b)


def test_iteration_limit_is_no_path_and_budget_is_budget_spent():
    occ = _maze()
    few = PLANNERS.make("rrt", max_iterations=5).plan(occ, (2, 2), (27, 27))
    assert few.status is PlanStatus.NO_PATH and "max_iterations" in few.info["reason"]
    spent = PLANNERS.make("rrt").plan(occ, (2, 2), (27, 27), budget=Budget(max_expansions=5))
    assert spent.status is PlanStatus.BUDGET_SPENT and spent.expansions == 5
    timed = PLANNERS.make("rrt").plan(occ, (2, 2), (27, 27), budget=Budget(max_seconds=1e-9))
    assert timed.status is PlanStatus.BUDGET_SPENT


def test_direct_connection_within_tolerance():
    occ = np.zeros((5, 5), dtype=bool)
    r = PLANNERS.make("rrt", goal_tolerance_cells=3.0).plan(occ, (1, 1), (3, 3))
    assert r.path.tolist() == [[1.5, 1.5], [3.5, 3.5]] and r.expansions == 0
    assert math.isclose(r.length, 2 * math.sqrt(2))


@pytest.mark.parametrize(
    "bad", [{"step_cells": 0.0}, {"goal_bias": 1.5}, {"max_iterations": 0}, {"seed": -1}]
)
def test_parameter_ranges(bad):
    with pytest.raises(ParameterError):
        PLANNERS.make("rrt", **bad)


@pytest.mark.parametrize("seed", [0, 5])
def test_a_generous_time_budget_does_not_change_the_tree(seed):
    # under max_seconds the iterations are run in smaller chunks; the draws are one
    # stream in iteration order, so the path must be the same bit for bit
    occ = _maze()
    free = PLANNERS.make("rrt", seed=seed).plan(occ, (2, 2), (27, 27))
    timed = PLANNERS.make("rrt", seed=seed).plan(
        occ, (2, 2), (27, 27), budget=Budget(max_seconds=600.0)
    )
    assert free.found and timed.found
    np.testing.assert_array_equal(free.path, timed.path)
    assert free.expansions == timed.expansions
