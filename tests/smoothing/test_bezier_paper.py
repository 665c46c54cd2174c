"""The paper's Bezier smoothing (Eq. 9-12, grouping, 1.5-cell rule, validation)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from _smoothing_cases import improved_path
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from usvplan.maps.grid import GridMap
from usvplan.smoothing.bezier_paper import BezierPaper, paper_control_point, paper_groups
from usvplan.smoothing.curve import bezier_curvature, bezier_points
from usvplan.smoothing.prune import prune_cells


def test_groups_follow_the_paper():
    assert paper_groups(3) == [(0, 1, 2)]
    assert paper_groups(7) == [(0, 1, 2), (2, 3, 4), (4, 5, 6)]
    assert paper_groups(4) == [(0, 1, 2), (2, 3)]
    assert paper_groups(1) == []


def test_control_point_eq_10_to_12_hand_case():
    occ = np.zeros((6, 6), dtype=bool)
    occ[1, 3] = True  # square [3, 4] x [1, 2]
    grid = GridMap(occ)
    b = np.array([2.5, 2.5])
    pc, pd = paper_control_point(b, grid)
    # nearest obstacle point: the square's corner (3, 2), at distance sqrt(0.5) < 1.5
    np.testing.assert_allclose(pd, [3.0, 2.0])
    p_mirror = 2 * b - pd  # Eq. 10-11: (2, 3)
    np.testing.assert_allclose(p_mirror, [2.0, 3.0])
    np.testing.assert_allclose(pc, 2 / 3 * b + 1 / 3 * p_mirror)  # Eq. 12
    np.testing.assert_allclose(pc, [2.5 - 0.5 / 3, 2.5 + 0.5 / 3])


def test_far_from_obstacles_the_control_point_is_the_node():
    grid = GridMap(np.zeros((12, 12), dtype=bool))
    b = np.array([6.5, 6.5])  # 6.5 from the border
    pc, pd = paper_control_point(b, grid)
    assert pd is None and np.array_equal(pc, b)
    # at exactly 1.5 the rule says "greater than 1.5": shift
    pc, pd = paper_control_point(np.array([1.5, 6.0]), grid)
    np.testing.assert_allclose(pd, [0.0, 6.0])
    np.testing.assert_allclose(pc, [2.0, 6.0])


def test_curvature_eq_9_on_a_parabola():
    # control points (0,0), (1,1), (2,0): y = x - x^2/2, curvature -1/(1+(1-x)^2)^1.5
    ctrl = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    t = np.linspace(0, 1, 11)
    x = bezier_points(ctrl, t)[:, 0]
    expected = -1.0 / (1.0 + (1.0 - x) ** 2) ** 1.5
    np.testing.assert_allclose(bezier_curvature(ctrl, t), expected, rtol=1e-12)


def test_smoothing_open_water_uses_the_nodes_as_control_points():
    grid = GridMap(np.zeros((20, 20), dtype=bool))
    nodes = np.array([[2.5, 2.5], [10.5, 10.5], [17.5, 2.5], [17.5, 17.5]])
    res = BezierPaper().smooth(nodes, grid)
    # groups {n1,n2,n3} (a quadratic with control n2) and {n3,n4} (a segment)
    assert len(res.curve.pieces) == 2
    np.testing.assert_allclose(res.curve.pieces[0], nodes[:3])
    np.testing.assert_allclose(res.curve.pieces[1], nodes[2:])
    np.testing.assert_allclose(res.points[0], nodes[0])
    np.testing.assert_allclose(res.points[-1], nodes[-1])
    assert res.curve.continuity() == "C0"  # the paper's kink at n3
    assert res.info["repaired"] == 0 and res.info["sharp"] == 0


def test_shifted_control_point_is_used_near_obstacles():
    occ = np.zeros((12, 12), dtype=bool)
    occ[6:8, 7:9] = True  # obstacle right of the corner node
    grid = GridMap(occ)
    nodes = np.array([[1.5, 1.5], [6.5, 6.5], [1.5, 10.5]])
    res = BezierPaper().smooth(nodes, grid)
    pc, pd = paper_control_point(nodes[1], grid)
    assert pd is not None
    np.testing.assert_allclose(res.curve.pieces[0][1], pc)
    assert res.info["groups"][0]["shifted"]


def test_violating_group_is_repaired_not_returned_in_collision():
    occ = np.zeros((12, 12), dtype=bool)
    occ[3:6, 3:6] = True  # block inside the corner: the shifted quadratic cuts through it
    grid = GridMap(occ)
    nodes = np.array([[1.5, 6.5], [6.5, 6.5], [6.5, 1.5]])
    res = BezierPaper().smooth(nodes, grid)
    assert float(grid.clearance(res.points).min()) >= 0.1
    assert res.info["repaired"] + res.info["sharp"] >= 1


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31), density=st.floats(0.05, 0.35))
def test_paper_curve_never_enters_obstacles(seed, density):
    rng = np.random.default_rng(seed)
    grid = GridMap(rng.random((22, 22)) < density, resolution=0.5)
    cells = improved_path(grid, seed)
    assume(cells is not None)
    nodes = grid.cell_to_world(prune_cells(cells, grid, 0.2))
    for margin in (0.0, 0.1):
        res = BezierPaper(BezierPaper.Params(robot_radius=0.05, margin=margin)).smooth(nodes, grid)
        np.testing.assert_allclose(res.points[0], nodes[0])
        np.testing.assert_allclose(res.points[-1], nodes[-1])
        assert float(grid.clearance(res.points).min()) >= 0.05 + margin - 1e-9
        assert res.info["clearance_certified"]  # pruned legs keep 0.2 >= the requirement
    # NB: not "never longer" in general: a control point pushed outwards (Eq. 12)
    # can lengthen a group beyond its legs. With the shift disabled it cannot.
    plain = BezierPaper(BezierPaper.Params(near_obstacle_cells=0.0, robot_radius=0.05))
    res = plain.smooth(nodes, grid)
    legs = sum(math.dist(a, b) for a, b in itertools.pairwise(nodes))
    assert res.length <= legs + 1e-9


def test_parameters_are_validated():
    with pytest.raises(ValueError):
        BezierPaper.Params(robot_radius=-1.0)
