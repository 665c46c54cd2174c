"""Conformance suite run over every registered planner (``PLANNERS.names()``)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from _plan_geometry import legal_step, path_clear
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy import ndimage

from usvplan.errors import GoalOccupied, GoalOutOfBounds, StartOccupied, StartOutOfBounds
from usvplan.maps.grid import GridMap
from usvplan.planning import PLANNERS, Budget, PlanStatus

NAMES = PLANNERS.names()


def make(name: str):
    return PLANNERS.make(name)


def corner_rule(planner) -> str:
    return getattr(planner.params, "corner", "no-cut")


def random_map(seed: int, size: int = 24, density: float = 0.3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.random((size, size)) < density


def connected_pair(occ: np.ndarray, seed: int) -> tuple[tuple[int, int], tuple[int, int]] | None:
    """Two cells of the largest 4-connected free region (connected under every rule)."""
    labels, count = ndimage.label(~occ)
    if count == 0:
        return None
    sizes = np.bincount(labels.ravel())[1:]
    ys, xs = np.nonzero(labels == np.argmax(sizes) + 1)
    if len(xs) < 2:
        return None
    rng = np.random.default_rng(seed)
    i, j = rng.choice(len(xs), size=2, replace=False)
    return (int(xs[i]), int(ys[i])), (int(xs[j]), int(ys[j]))


def check_valid(planner, occ: np.ndarray, result, start, goal, resolution: float = 1.0) -> None:
    grid = GridMap(occ, resolution=resolution, origin=(3.0, -2.0))
    assert result.status is PlanStatus.FOUND
    path = np.asarray(result.path)
    assert path.ndim == 2 and path.shape[1] == 2 and len(path) >= 1
    np.testing.assert_allclose(path[0], grid.cell_to_world([start])[0], atol=1e-9)
    np.testing.assert_allclose(path[-1], grid.cell_to_world([goal])[0], atol=1e-9)
    rule = corner_rule(planner)
    assert path_clear(occ, grid.world_to_grid(path), rule)
    assert math.isclose(result.length, float(np.hypot(*np.diff(path, axis=0).T).sum()))
    if result.cells is not None and not planner.any_angle:
        cells = np.asarray(result.cells)
        assert tuple(cells[0]) == tuple(start) and tuple(cells[-1]) == tuple(goal)
        for a, b in itertools.pairwise(cells):
            assert legal_step(occ, a, b, rule), (a, b)
        np.testing.assert_allclose(path, grid.cell_to_world(cells))


@pytest.mark.parametrize("name", NAMES)
def test_class_contract(name):
    cls = PLANNERS.get(name)
    assert cls.name == name
    assert isinstance(cls.optimal, bool) and isinstance(cls.any_angle, bool)
    planner = make(name)
    assert planner.params == cls.Params()


@pytest.mark.parametrize("name", NAMES)
def test_open_map_found_and_valid(name):
    occ = np.zeros((20, 20), dtype=bool)
    planner = make(name)
    grid = GridMap(occ, resolution=0.5, origin=(3.0, -2.0))
    result = planner.plan(grid, (2, 2), (17, 15))
    check_valid(planner, occ, result, (2, 2), (17, 15), 0.5)
    straight = math.hypot(15, 13) * 0.5
    assert result.length >= straight - 1e-9
    assert result.planning_time_s > 0 and result.expansions >= 1


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("seed", range(6))
def test_random_maps_valid_and_deterministic(name, seed):
    occ = random_map(seed)
    pair = connected_pair(occ, seed)
    assert pair is not None
    start, goal = pair
    planner = make(name)
    grid = GridMap(occ, resolution=1.0, origin=(3.0, -2.0))
    first = planner.plan(grid, start, goal)
    again = make(name).plan(grid, start, goal)
    assert first.status is again.status
    np.testing.assert_array_equal(first.path, again.path)
    if first.status is PlanStatus.FOUND:
        check_valid(planner, occ, first, start, goal)
    elif planner.optimal:
        pytest.fail(f"{name} found no path between connected cells")


@pytest.mark.parametrize("name", NAMES)
def test_start_equals_goal(name):
    occ = np.zeros((5, 5), dtype=bool)
    occ[1, 1] = True
    for grid in (GridMap(occ), GridMap(occ, resolution=0.5, origin=(3.0, -2.0))):
        result = make(name).plan(grid, (2, 2), (2, 2))
        assert result.status is PlanStatus.FOUND
        assert result.length == 0.0 and result.turning_points == 0
        np.testing.assert_array_equal(result.path, grid.cell_to_world([(2, 2)]))  # one point
        if result.cells is not None:
            assert result.cells.tolist() == [[2, 2]]
    tiny = make(name).plan(np.zeros((1, 1), dtype=bool), (0, 0), (0, 0))
    assert tiny.found and tiny.path.tolist() == [[0.5, 0.5]]


@pytest.mark.parametrize("name", NAMES)
def test_typed_errors(name):
    occ = np.zeros((6, 7), dtype=bool)
    occ[1, 1] = True
    planner = make(name)
    with pytest.raises(StartOccupied):
        planner.plan(occ, (1, 1), (5, 5))
    with pytest.raises(GoalOccupied):
        planner.plan(occ, (0, 0), (1, 1))
    with pytest.raises(StartOutOfBounds):
        planner.plan(occ, (7, 0), (5, 5))
    with pytest.raises(GoalOutOfBounds):
        planner.plan(occ, (0, 0), (0, -1))


@pytest.mark.parametrize("name", NAMES)
def test_no_path_on_disconnected_map(name):
    occ = np.zeros((12, 12), dtype=bool)
    occ[:, 6] = True  # a wall across the map
    result = make(name).plan(occ, (2, 5), (10, 5))
    assert result.status is PlanStatus.NO_PATH
    assert len(result.path) == 0 and math.isinf(result.length)


@pytest.mark.parametrize("name", NAMES)
def test_tiny_budget_is_spent(name):
    occ = np.zeros((40, 40), dtype=bool)
    occ[5:35, 20] = True
    result = make(name).plan(occ, (2, 20), (37, 20), budget=Budget(max_expansions=1))
    assert result.status is PlanStatus.BUDGET_SPENT
    assert result.expansions <= 1


OPTIMAL = [n for n in NAMES if PLANNERS.get(n).optimal]
MIN_SUCCESS = 0.9  # of connected queries in open water with scattered rocks


@pytest.mark.parametrize("name", [n for n in NAMES if not PLANNERS.get(n).optimal])
def test_non_optimal_planners_find_most_connected_queries(name):
    """A planner that may miss a path (safety rules, sampling) still finds at least 90 %
    of 40 connected queries on 24 x 24 maps with 10 % rocks (improved A*'s rules
    miss 1 of them, the others none)."""
    found = total = 0
    for seed in range(40):
        occ = random_map(seed, density=0.1)
        pair = connected_pair(occ, seed)
        assert pair is not None
        total += 1
        found += make(name).plan(occ, *pair).found
    assert found >= MIN_SUCCESS * total, f"{name}: {found}/{total}"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.0, 0.45),
    diagonal_gaps=st.booleans(),
)
def test_optimal_planners_match_dijkstra(seed, density, diagonal_gaps):
    occ = random_map(seed, size=18, density=density)
    if diagonal_gaps:  # a checkerboard of rocks: one-cell diagonal gaps everywhere
        yy, xx = np.mgrid[:18, :18]
        occ = occ & ((xx + yy) % 2 == 0)
    pair = connected_pair(occ, seed)
    assume(pair is not None)
    start, goal = pair
    for corner in ("no-cut", "cut"):
        reference = PLANNERS.make("dijkstra", corner=corner).plan(occ, start, goal)
        assert reference.found
        for name in OPTIMAL:
            cls = PLANNERS.get(name)
            params = {"corner": corner} if "corner" in cls.Params.__dataclass_fields__ else {}
            if corner == "cut" and not params:
                continue  # a planner with one fixed rule (jps: no-cut)
            planner = PLANNERS.make(name, **params)
            forward = planner.plan(occ, start, goal)
            backward = planner.plan(occ, goal, start)
            assert math.isclose(forward.length, reference.length, rel_tol=1e-12), name
            assert math.isclose(backward.length, reference.length, rel_tol=1e-12), name


@pytest.mark.parametrize("name", ["astar", "dijkstra", "weighted_astar", "improved_astar"])
def test_expansion_budget_is_exact(name):
    occ = np.zeros((60, 60), dtype=bool)
    occ[5:55, 30] = True
    planner = make(name)
    full = planner.plan(occ, (2, 30), (57, 30))
    assert full.found and full.expansions > 50
    cut = planner.plan(occ, (2, 30), (57, 30), budget=Budget(max_expansions=50))
    assert cut.status is PlanStatus.BUDGET_SPENT and cut.expansions == 50
    enough = planner.plan(occ, (2, 30), (57, 30), budget=Budget(max_expansions=full.expansions))
    assert enough.found and enough.expansions == full.expansions


def test_time_budget_stops_after_the_first_chunk():
    from usvplan.planning._paths import FIRST_CHUNK

    occ = np.zeros((400, 400), dtype=bool)
    result = make("dijkstra").plan(occ, (0, 0), (399, 399), budget=Budget(max_seconds=1e-9))
    assert result.status is PlanStatus.BUDGET_SPENT
    assert result.expansions == FIRST_CHUNK


def _maze_like(size: int = 160) -> np.ndarray:
    """Sparse rocks plus a serpentine of walls: every planner needs many expansions."""
    occ = np.random.default_rng(1).random((size, size)) < 0.04
    for x in range(8, size - 8, 16):
        occ[: size - 4, x] = True
        occ[4:, x + 8] = True
        occ[size - 4 :, x - 1 : x + 2] = False  # keep the gaps open
        occ[:4, x + 7 : x + 10] = False
    occ[0:2, 0:2] = occ[-2:, -2:] = False
    return occ


@pytest.mark.parametrize("name", NAMES)
def test_time_budget_is_honoured_by_every_planner(name):
    from usvplan.planning._paths import FIRST_CHUNK

    occ = _maze_like()
    planner = make(name)
    full = planner.plan(occ, (0, 0), (159, 159))
    assert full.expansions > FIRST_CHUNK  # so a tiny time budget must cut it
    result = planner.plan(occ, (0, 0), (159, 159), budget=Budget(max_seconds=1e-9))
    assert result.status is PlanStatus.BUDGET_SPENT, name
    assert len(result.path) == 0 and math.isinf(result.length)
    assert result.expansions < full.expansions
