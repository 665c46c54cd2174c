"""The hybrid global pipeline and its registered stages."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import usvplan
from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.metrics import polyline_clearance, polyline_length, turning_points
from usvplan.planning import PLANNERS, Budget, PlanStatus
from usvplan.smoothing.prune import prune_cells

MAPS = Path(__file__).resolve().parents[2] / "scenarios" / "maps"
STAGES = ("improved_astar+prune", "improved_astar+prune+bezier_paper", "hybrid")


def test_stages_are_registered_with_their_smoothing():
    assert PLANNERS.make("hybrid").params.smoothing == "g2"
    assert PLANNERS.make("improved_astar+prune").params.smoothing == "none"
    assert PLANNERS.make("improved_astar+prune+bezier_paper").params.smoothing == "paper"
    with pytest.raises(ParameterError):
        PLANNERS.make({"type": "improved_astar+prune", "smoothing": "g2"})
    with pytest.raises(ParameterError):
        PLANNERS.make({"type": "hybrid", "smoothing": "spline"})


def test_stage_results_on_the_paper_map():
    grid = usvplan.load_map(MAPS / "paper_20x20.txt")
    raw = PLANNERS.make("improved_astar").plan(grid, (1, 1), (18, 18))
    pruned = PLANNERS.make("improved_astar+prune").plan(grid, (1, 1), (18, 18))
    paper = PLANNERS.make("improved_astar+prune+bezier_paper").plan(grid, (1, 1), (18, 18))
    ours = PLANNERS.make("hybrid").plan(grid, (1, 1), (18, 18))
    expected_nodes = grid.cell_to_world(prune_cells(raw.cells, grid, 0.4))
    for r in (pruned, paper, ours):
        assert r.status is PlanStatus.FOUND
        np.testing.assert_array_equal(r.cells, raw.cells)
        np.testing.assert_allclose(r.info["pruned"], expected_nodes)
        np.testing.assert_allclose(r.info["raw_path"], raw.path)
        assert r.turning_points == turning_points(expected_nodes)
        assert r.length == pytest.approx(polyline_length(r.path), rel=1e-12)
        assert r.info["arc_length"] == pytest.approx(r.length, rel=1e-4)
    np.testing.assert_allclose(pruned.path, expected_nodes)
    assert pruned.info["continuity"] == "C0" and paper.info["continuity"] == "C0"
    assert ours.info["continuity"] == "G2" and math.isfinite(ours.info["max_curvature"])
    assert ours.length <= pruned.length <= raw.length
    assert ours.info["clearance"] >= 0.3 - 1e-9
    assert ours.info["clearance_certified"] and paper.info["clearance_certified"]
    assert pruned.info["clearance"] == pytest.approx(polyline_clearance(pruned.path, grid))


def test_r_min_and_units():
    occ = np.zeros((30, 30), dtype=bool)
    occ[5:25, 12:18] = True
    grid = GridMap(occ, resolution=2.0, origin=(100.0, -50.0))
    r = PLANNERS.make({"type": "hybrid", "r_min": 3.0, "safe_radius": 0.8}).plan(
        grid, (2, 2), (27, 27)
    )
    assert r.found and r.info["smoother"]["r_min_violations"] == 0
    assert r.info["max_curvature"] <= 1 / 3.0 + 1e-9
    assert r.info["clearance"] >= 0.3 - 1e-9
    np.testing.assert_allclose(r.path[0], grid.cell_to_world([(2, 2)])[0])


def test_failures_keep_the_planner_name():
    occ = np.zeros((10, 10), dtype=bool)
    occ[:, 5] = True
    r = PLANNERS.make("hybrid").plan(occ, (1, 1), (8, 8))
    assert r.status is PlanStatus.NO_PATH and r.planner == "hybrid"
    r = PLANNERS.make("hybrid").plan(np.zeros((30, 30), bool), (0, 0), (29, 29),
                                     budget=Budget(max_expansions=2))  # fmt: skip
    assert r.status is PlanStatus.BUDGET_SPENT


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), density=st.floats(0.0, 0.35), name=st.sampled_from(STAGES))
def test_random_maps_collision_free_and_deterministic(seed, density, name):
    rng = np.random.default_rng(seed)
    occ = rng.random((20, 20)) < density
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    (sy, sx), (gy, gx) = free[rng.choice(len(free), 2, replace=False)]
    planner = PLANNERS.make(name)
    grid = GridMap(occ)
    r = planner.plan(grid, (sx, sy), (gx, gy))
    again = planner.plan(grid, (sx, sy), (gx, gy))
    assert r.status is again.status
    np.testing.assert_array_equal(r.path, again.path)
    if not r.found:
        return
    np.testing.assert_allclose(r.path[0], grid.cell_to_world([(sx, sy)])[0])
    np.testing.assert_allclose(r.path[-1], grid.cell_to_world([(gx, gy)])[0])
    assert polyline_clearance(r.path, grid) > 0.0  # never touches an obstacle square
    if name != "improved_astar+prune":
        assert float(grid.clearance(r.path).min()) >= 0.3 - 1e-9
        assert r.info["clearance_certified"]
