"""Node optimisation (SPEC section 4): exact clearance, never longer, deterministic."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from _smoothing_cases import convex_clearance, improved_path, random_grid
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from usvplan.maps.grid import GridMap
from usvplan.metrics import polyline_clearance, polyline_length
from usvplan.smoothing.prune import Prune, prune_cells, prune_polyline, remove_collinear
from usvplan.smoothing.registry import SMOOTHERS


def test_remove_collinear_exact_integer_test():
    cells = np.array([[0, 0], [1, 1], [2, 2], [3, 2], [4, 2], [4, 3], [4, 4]])
    assert remove_collinear(cells).tolist() == [[0, 0], [2, 2], [4, 2], [4, 4]]
    # a reversal is not a collinear pass-through
    back = np.array([[0, 0], [2, 0], [1, 0]])
    assert remove_collinear(back).tolist() == back.tolist()


def test_prune_hand_case_uses_the_safe_radius():
    occ = np.zeros((5, 7), dtype=bool)
    occ[2, 3] = True  # square [3, 4] x [2, 3]
    cells = np.array([[0, 2], [1, 3], [2, 4], [3, 4], [4, 4], [5, 3], [6, 2]])
    # collinear removal leaves (0,2) (2,4) (4,4) (6,2). Shortcut (0,2)-(4,4), i.e.
    # (0.5,2.5)-(4.5,4.5): 3/sqrt(20) = 0.67 from corner (3,3), 0.5 from the top border.
    # Then (0,2)-(6,2) runs through the square: (4,4) stays.
    assert prune_cells(cells, occ, safe_radius=0.4).tolist() == [[0, 2], [4, 4], [6, 2]]
    # radius 0.6 > 0.5 (the border): no shortcut qualifies
    assert prune_cells(cells, occ, safe_radius=0.6).tolist() == [[0, 2], [2, 4], [4, 4], [6, 2]]


def test_prune_works_in_metres():
    occ = np.zeros((3, 9), dtype=bool)
    occ[2, 4] = True
    cells = np.array([[0, 0], [1, 1], [7, 1], [8, 0]])
    fine = GridMap(occ, resolution=0.5)
    # segment (0,0)-(8,0) lies 0.25 m from the bottom border: radius 0.2 m passes, 0.3 m fails
    assert prune_cells(cells, fine, 0.2).tolist() == [[0, 0], [8, 0]]
    assert len(prune_cells(cells, fine, 0.3)) > 2


def test_prune_polyline_matches_prune_cells_and_smoother():
    # the first seed whose query improved A* can answer (its rules may cut a map)
    grid, cells = next(
        (g, c)
        for g, c in ((random_grid(k, resolution=2.0), None) for k in range(50))
        for c in [improved_path(g, 1)]
        if c is not None and len(c) > 8
    )
    kept = prune_cells(cells, grid, 0.8)
    world = prune_polyline(grid.cell_to_world(cells), grid, 0.8)
    np.testing.assert_allclose(world, grid.cell_to_world(kept))
    res = SMOOTHERS.make({"type": "prune", "safe_radius": 0.8}).smooth(
        grid.cell_to_world(cells), grid
    )
    np.testing.assert_allclose(res.points, world)
    assert isinstance(SMOOTHERS.make("prune"), Prune)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    density=st.floats(0.05, 0.35),
    radius=st.sampled_from([0.0, 0.2, 0.4, 0.6, 1.0]),
)
def test_pruned_polyline_properties(seed, density, radius):
    rng = np.random.default_rng(seed)
    grid = GridMap(rng.random((22, 22)) < density)
    cells = improved_path(grid, seed)
    assume(cells is not None)
    raw = grid.cell_to_world(cells)
    kept = prune_cells(cells, grid, radius)
    pruned = grid.cell_to_world(kept)
    # endpoints kept, nodes are a subsequence of the input
    assert tuple(kept[0]) == tuple(cells[0]) and tuple(kept[-1]) == tuple(cells[-1])
    index = {tuple(c): i for i, c in enumerate(cells.tolist())}
    order = [index[tuple(c)] for c in kept.tolist()]
    assert order == sorted(order)
    # never longer; clearance at least min(radius, input clearance)
    assert polyline_length(pruned) <= polyline_length(raw) + 1e-9
    raw_clear = polyline_clearance(raw, grid)
    assert raw_clear >= 0.5 - 1e-12  # improved A* never touches a square
    assert polyline_clearance(pruned, grid) >= min(radius, raw_clear) - 1e-9
    # every NEW segment keeps the radius (checked independently by dense sampling)
    for a, b in itertools.pairwise(pruned):
        t = np.linspace(0, 1, 800)[:, None]
        assert grid.clearance(a + t * (b - a)).min() >= min(radius, raw_clear) - 1e-9
    # exact both ways (independent convex search): a new segment keeps the radius, and
    # every kept interior node is needed (skipping it would come closer than the radius)
    limit = min(radius, raw_clear)
    for j in range(1, len(pruned) - 1):
        assert convex_clearance(grid, pruned[j - 1], pruned[j]) >= limit - 1e-9
        assert convex_clearance(grid, pruned[j - 1], pruned[j + 1]) < max(radius, 1e-9) + 1e-9
    # a fixed point: pruning again deletes nothing, and the result is deterministic
    assert prune_cells(kept, grid, radius).tolist() == kept.tolist()
    assert prune_cells(cells, grid, radius).tolist() == kept.tolist()


def test_short_inputs_pass_through():
    occ = np.zeros((3, 3), dtype=bool)
    assert prune_cells(np.array([[1, 1]]), occ).tolist() == [[1, 1]]
    assert prune_cells(np.array([[0, 0], [2, 2]]), occ).tolist() == [[0, 0], [2, 2]]
    with pytest.raises(ValueError):
        prune_cells(np.array([1, 2, 3]), occ)
