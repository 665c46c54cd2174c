"""G2 corner blending: curvature continuity, R_min, clearance, endpoints."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from _smoothing_cases import improved_path
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from usvplan.maps.grid import GridMap
from usvplan.smoothing.curve import bezier_curvature
from usvplan.smoothing.g2 import G2Smoother, blend_controls, unit_blend_curvature
from usvplan.smoothing.prune import prune_cells
from usvplan.smoothing.registry import SMOOTHERS


def open_grid(n=40):
    return GridMap(np.zeros((n, n), dtype=bool))


@pytest.mark.parametrize("turn_deg", [5, 30, 60, 90, 120, 150, 170])
def test_closed_form_bounds_the_sampled_curvature(turn_deg):
    turn = math.radians(turn_deg)
    first, second = blend_controls(
        np.zeros(2), np.array([-1.0, 0.0]), np.array([math.cos(turn), math.sin(turn)]), 1.0
    )
    t = np.linspace(0, 1, 4001)
    sampled = max(np.abs(bezier_curvature(c, t)).max() for c in (first, second))
    bound = unit_blend_curvature(turn)
    assert sampled <= bound * (1 + 1e-12)
    assert sampled >= bound * 0.995  # the bound is tight
    # curvature is 0 where the blend meets the legs
    assert bezier_curvature(first, np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-12)
    assert bezier_curvature(second, np.array([1.0]))[0] == pytest.approx(0.0, abs=1e-12)


def test_right_angle_corner_is_g2_and_keeps_endpoints():
    grid = open_grid()
    nodes = np.array([[5.5, 5.5], [30.5, 5.5], [30.5, 30.5]])
    res = G2Smoother().smooth(nodes, grid)
    curve = res.curve
    assert curve.continuity() == "G2"
    assert all(j == "G2" for j in curve.joint_classes())
    np.testing.assert_allclose(res.points[0], nodes[0])
    np.testing.assert_allclose(res.points[-1], nodes[-1])
    assert res.length < 50.0  # cuts the corner
    assert np.isfinite(res.curvature).all()
    # curvature continuous along the dense samples: no jumps between neighbours
    assert np.abs(np.diff(res.curvature)).max() < 0.02


@pytest.mark.parametrize("r_min", [1.0, 3.0, 6.0])
def test_r_min_is_respected(r_min):
    grid = open_grid(60)
    nodes = np.array([[5.5, 5.5], [30.5, 5.5], [50.5, 25.5], [50.5, 55.5]])  # two 45 deg turns
    res = G2Smoother(G2Smoother.Params(r_min=r_min, margin=0.0)).smooth(nodes, grid)
    assert res.info["r_min_violations"] == 0
    assert res.curve.max_curvature() <= 1.0 / r_min * (1 + 1e-9)
    assert res.curve.continuity() == "G2"


def test_impossible_r_min_is_reported():
    grid = open_grid()
    nodes = np.array([[5.5, 5.5], [7.5, 5.5], [7.5, 7.5]])
    res = G2Smoother(G2Smoother.Params(r_min=50.0)).smooth(nodes, grid)
    assert res.info["r_min_violations"] == 1


def test_blend_shrinks_to_keep_clearance():
    occ = np.zeros((30, 30), dtype=bool)
    occ[8:10, 20:22] = True  # obstacle just inside the corner at (25.5, 5.5)
    grid = GridMap(occ)
    nodes = np.array([[2.5, 5.5], [25.5, 5.5], [25.5, 27.5]])
    loose = G2Smoother(G2Smoother.Params(margin=0.0, robot_radius=0.0)).smooth(nodes, open_grid(30))
    res = G2Smoother(G2Smoother.Params(margin=0.2)).smooth(nodes, grid)
    assert float(grid.clearance(res.points).min()) >= 0.3
    assert res.info["corners"][0]["d"] < loose.info["corners"][0]["d"]
    assert res.curve.continuity() == "G2"


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    density=st.floats(0.05, 0.35),
    r_min=st.sampled_from([None, 0.5, 2.0]),
)
def test_g2_on_random_maps(seed, density, r_min):
    rng = np.random.default_rng(seed)
    grid = GridMap(rng.random((22, 22)) < density, resolution=1.0, origin=(2.0, -1.0))
    cells = improved_path(grid, seed)
    assume(cells is not None)
    nodes = grid.cell_to_world(prune_cells(cells, grid, 0.4))
    res = SMOOTHERS.make({"type": "g2", "r_min": r_min}).smooth(nodes, grid)
    np.testing.assert_allclose(res.points[0], nodes[0])
    np.testing.assert_allclose(res.points[-1], nodes[-1])
    assert float(grid.clearance(res.points).min()) >= 0.3 - 1e-9  # radius 0.1 + margin 0.2
    assert res.info["clearance_certified"]  # the pruned legs keep 0.4 >= 0.3
    if res.info["sharp"] == 0:
        assert res.curve.continuity() == "G2"
    if r_min is not None and res.info["r_min_violations"] == 0:
        assert res.curve.max_curvature() <= 1.0 / r_min * (1 + 1e-9)
    straight = sum(math.dist(a, b) for a, b in itertools.pairwise(nodes))
    assert res.length <= straight + 1e-9


def test_corner_too_close_to_land_stays_sharp():
    occ = np.zeros((12, 12), dtype=bool)
    occ[4, 4] = True  # square [4, 5]^2 inside the corner (5.2, 5.2), 0.28 from it:
    grid = GridMap(occ)  # every blend moves towards it, below the 0.3 required
    nodes = np.array([[1.5, 5.2], [5.2, 5.2], [5.2, 1.5]])
    res = G2Smoother(G2Smoother.Params(robot_radius=0.1, margin=0.2)).smooth(nodes, grid)
    assert res.info["sharp"] == 1 and res.curve.continuity() == "C0"
    assert not res.info["clearance_certified"]  # the input itself is too close
    np.testing.assert_allclose(res.curve.pieces[0], nodes[:2])  # the polyline, unchanged
    # with a smaller requirement the corner is blended, and keeps it
    res = G2Smoother(G2Smoother.Params(robot_radius=0.1, margin=0.0)).smooth(nodes, grid)
    assert res.info["sharp"] == 0 and res.curve.continuity() == "G2"
    assert float(grid.clearance(res.points).min()) >= 0.1


def test_two_node_input_is_a_segment():
    res = G2Smoother().smooth(np.array([[0.5, 0.5], [3.5, 0.5]]), open_grid(5))
    assert res.length == pytest.approx(3.0)


def test_a_corner_grows_into_what_its_neighbour_leaves():
    occ = np.zeros((16, 40), dtype=bool)
    occ[3, 19] = True  # inside the first corner: it must stay small
    grid = GridMap(occ)
    nodes = np.array([[2.5, 2.5], [20.5, 2.5], [20.5, 12.5], [38.5, 12.5]])
    res = G2Smoother(G2Smoother.Params(margin=0.0)).smooth(nodes, grid)
    d1, d2 = (c["d"] for c in res.info["corners"])
    assert d1 < 2.0  # shrunk by the obstacle
    assert 5.0 < d2 <= 10.0 - d1 + 1e-9  # beyond half of the shared 10 m leg, no overlap
    assert res.curve.continuity() == "G2"
    assert float(grid.clearance(res.points).min()) >= 0.1
