"""The hybrid global pipeline and its registered stages."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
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
    assume(len(free) >= 2)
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


def _adversarial_map(rng: np.random.Generator, kind: int, size: int) -> np.ndarray:
    if kind == 0:  # pairs of diagonal rocks: one-cell diagonal gaps everywhere
        occ = np.zeros((size, size), dtype=bool)
        for _ in range(int(rng.integers(1, size * 2))):
            x, y = rng.integers(0, size - 1, 2)
            occ[y, x] = occ[y + 1, x + 1] = True
        return occ
    if kind == 1:  # a random walk carved in rock: one-cell corridors
        occ = np.ones((size, size), dtype=bool)
        x = y = 0
        for _ in range(size * 4):
            occ[y, x] = False
            if rng.random() < 0.5:
                x = int(np.clip(x + rng.choice([-1, 1]), 0, size - 1))
            else:
                y = int(np.clip(y + rng.choice([-1, 1]), 0, size - 1))
        occ[y, x] = False
        return occ
    return rng.random((size, size)) < rng.uniform(0.0, 0.4)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    kind=st.integers(0, 2),
    smoothing=st.sampled_from(["g2", "paper"]),
    endpoints=st.sampled_from(["strict", "relaxed"]),
    robot_radius=st.floats(0.0, 0.3),
    margin=st.floats(0.0, 0.3),
    r_min=st.one_of(st.none(), st.floats(0.2, 5.0)),
    resolution=st.sampled_from([0.5, 1.0, 2.0]),
)
def test_curve_clearance_is_certified_on_adversarial_maps(
    seed, kind, smoothing, endpoints, robot_radius, margin, r_min, resolution
):
    rng = np.random.default_rng(seed)
    occ = _adversarial_map(rng, kind, int(rng.integers(6, 24)))
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    (sy, sx), (gy, gx) = free[rng.choice(len(free), 2, replace=False)]
    grid = GridMap(occ, resolution=resolution, origin=(-7.0, 3.0))
    params = {
        "type": "hybrid",
        "smoothing": smoothing,
        "endpoints": endpoints,
        "robot_radius": robot_radius * resolution,
        "margin": margin * resolution,
        "r_min": None if smoothing == "paper" or r_min is None else r_min * resolution,
    }
    r = PLANNERS.make(params).plan(grid, (int(sx), int(sy)), (int(gx), int(gy)))
    if not r.found:
        return
    need = (robot_radius + margin) * resolution
    dense, _ = r.info["curve"].sample(0.002 * resolution)  # far finer than the checks
    assert polyline_clearance(dense, grid) > 0.0  # never touches or crosses a square
    pruned_clear = polyline_clearance(r.info["pruned"], grid)
    # certified exactly when the polyline it came from allows it, and then true
    assert r.info["clearance_certified"] == (pruned_clear >= need - 1e-12) or (
        pruned_clear - need < 1e-3 * resolution  # within the certificate's tolerance
    )
    if r.info["clearance_certified"]:
        assert float(grid.clearance(dense).min()) >= need - 1e-9
    np.testing.assert_allclose(r.path[0], grid.cell_to_world([(sx, sy)])[0], atol=1e-12)
    np.testing.assert_allclose(r.path[-1], grid.cell_to_world([(gx, gy)])[0], atol=1e-12)
    if params["r_min"] is not None and r.info["smoother"]["r_min_violations"] == 0:
        assert r.info["max_curvature"] <= (1.0 + 1e-6) / params["r_min"]


def test_time_budget_spent_before_smoothing_returns_the_stages_done(monkeypatch):
    import usvplan.planning.hybrid as hybrid_module

    occ = np.zeros((30, 30), dtype=bool)
    occ[5:25, 14] = True
    ticks = iter([0.0, *[5.0] * 20])  # the search and the pruning "take" 5 s
    monkeypatch.setattr(hybrid_module, "_now", lambda: next(ticks))
    planner = PLANNERS.make("hybrid")
    late = planner.plan(occ, (0, 0), (29, 29), budget=Budget(max_seconds=1.0))
    assert late.status is PlanStatus.BUDGET_SPENT and late.path.shape == (0, 2)
    assert late.info["stage"] == "smoothing" and late.planning_time_s == 5.0
    assert len(late.info["pruned"]) >= 2 and late.info["pruned_length"] < late.info["raw_length"]
    ticks = iter([0.0, *[5.0] * 20])
    ample = planner.plan(occ, (0, 0), (29, 29), budget=Budget(max_seconds=6.0))
    assert ample.status is PlanStatus.FOUND and ample.info["continuity"] == "G2"
    np.testing.assert_array_equal(ample.info["pruned"], late.info["pruned"])


def test_the_pipeline_composes_registered_parts_by_name():
    grid = usvplan.load_map(MAPS / "paper_20x20.txt")
    paper = PLANNERS.make({"type": "hybrid", "smoothing": "paper"}).plan(grid, (1, 1), (18, 18))
    same = PLANNERS.make({"type": "hybrid", "smoothing": "bezier_paper"}).plan(
        grid, (1, 1), (18, 18)
    )
    np.testing.assert_array_equal(paper.path, same.path)
    # another registered grid planner as the search stage; no pruner: its raw path
    theta = PLANNERS.make("theta_star").plan(grid, (1, 1), (18, 18))
    r = PLANNERS.make(
        {"type": "hybrid", "search": "theta_star", "pruner": "none", "smoothing": "none"}
    ).plan(grid, (1, 1), (18, 18))
    np.testing.assert_array_equal(r.path, theta.path)
    np.testing.assert_array_equal(r.info["pruned"], theta.path)
    with pytest.raises(ParameterError, match="search"):
        PLANNERS.make({"type": "hybrid", "search": "hybrid"})
    with pytest.raises(usvplan.errors.UnknownComponent):
        PLANNERS.make({"type": "hybrid", "search": "nope"})
