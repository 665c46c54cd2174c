"""Path metrics (SPEC section 6) on hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from usvplan.maps.grid import GridMap
from usvplan.metrics import (
    continuity_class,
    discrete_curvature,
    max_abs_curvature,
    min_clearance,
    polyline_clearance,
    polyline_length,
    timing_stats,
    total_heading_change,
    total_heading_change_deg,
    turning_points,
)
from usvplan.smoothing.curve import PiecewiseBezier


def test_length_and_turning_points_unchanged():
    p = np.array([[0, 0], [3, 4], [3, 4], [3, 5]])
    assert polyline_length(p) == 6.0
    assert turning_points(np.array([[0, 0], [1, 1], [2, 2], [3, 2], [4, 2], [4, 3]])) == 2


def test_heading_change_hand_cases():
    zigzag = np.array([[0, 0], [1, 0], [1, 1], [2, 1], [2, 2]])
    assert total_heading_change(zigzag) == pytest.approx(1.5 * math.pi)  # three 90 deg turns
    assert total_heading_change_deg(zigzag) == pytest.approx(270.0)
    # wrap-around: heading from +170 deg to -170 deg is a 20 deg turn
    a = np.array([[0, 0], [-math.cos(math.radians(10)), math.sin(math.radians(10))]])
    b = a[-1] + [-math.cos(math.radians(10)), -math.sin(math.radians(10))]
    assert total_heading_change_deg(np.vstack([a, b])) == pytest.approx(20.0)
    # a densely sampled semicircle turns by pi
    t = np.linspace(0, math.pi, 400)
    assert total_heading_change(np.c_[np.cos(t), np.sin(t)]) == pytest.approx(math.pi, rel=1e-2)
    assert total_heading_change(np.array([[0, 0], [1, 1]])) == 0.0


def test_curvature_metrics():
    t = np.linspace(0, 2 * math.pi, 100)
    circle = np.c_[3 * np.cos(t), 3 * np.sin(t)]
    np.testing.assert_allclose(discrete_curvature(circle), 1 / 3, rtol=1e-9)
    np.testing.assert_allclose(discrete_curvature(circle[::-1]), -1 / 3, rtol=1e-9)
    assert max_abs_curvature(np.array([0.1, -0.7, 0.2])) == pytest.approx(0.7)
    assert max_abs_curvature(np.array([0.1, np.nan])) == math.inf
    assert max_abs_curvature(points=np.array([[0, 0], [1, 0], [2, 0]])) == 0.0
    assert max_abs_curvature(points=np.array([[0, 0], [1, 0], [2, 1]])) == math.inf


def test_continuity_classes():
    assert continuity_class(np.array([[0, 0], [1, 0], [2, 0]])) == "G2"
    assert continuity_class(np.array([[0, 0], [1, 0], [1, 1]])) == "C0"
    t = np.linspace(0, 1, 200)
    assert continuity_class(np.c_[t, t**3], kink_deg=5) == "G2"
    # a line joined to a circle arc: tangent continuous, curvature jumps 0 -> 1
    s = np.linspace(0, math.pi / 2, 100)[1:]
    arc = np.c_[np.sin(s), 1 - np.cos(s)]
    line = np.c_[np.linspace(-1, 0, 100), np.zeros(100)]
    assert continuity_class(np.vstack([line, arc]), kink_deg=5) == "G1"
    line2 = np.array([[0.0, 0.0], [1.0, 0.0]])
    assert continuity_class(PiecewiseBezier([line2, [[1, 0], [2, 0], [3, 1]]])) == "G1"


def test_clearance_exact_per_segment_and_at_points():
    occ = np.zeros((6, 8), dtype=bool)
    occ[3, 4] = True  # square [4, 5] x [3, 4]
    grid = GridMap(occ)
    # passes below the square's lower-left corner (4, 3): the nearest point of the
    # segment (1.5, 1.5)-(6.5, 1.5) is 1.5 below it; the border is 1.5 away too
    assert polyline_clearance(np.array([[1.5, 1.5], [6.5, 1.5]]), grid) == pytest.approx(1.5)
    # diagonal towards the corner: closest approach sqrt(2)/2 * ... exact value
    seg = np.array([[1.5, 0.5], [4.5, 2.5]])
    d = polyline_clearance(seg, grid)
    assert d == pytest.approx(0.5)  # the bottom border, at the start point
    # (2.5, 2.5)-(3.5, 4.5), direction (1, 2)/sqrt(5): the square's corner (4, 4)
    # projects inside (t = 0.9) at distance |1.5*2 - 1.5*1|/sqrt(5); the end point
    # (3.5, 4.5) is sqrt(0.5) from the corner, corner (4, 3) is 2.5/sqrt(5) away
    seg = np.array([[2.5, 2.5], [3.5, 4.5]])
    assert polyline_clearance(seg, grid) == pytest.approx(1.5 / math.sqrt(5), rel=1e-12)
    # at the sample points only (no segments): the samples' exact point clearance
    pts = np.array([[1.5, 1.5], [3.5, 3.5]])
    assert min_clearance(pts, grid, polyline=False) == pytest.approx(0.5)
    # resolution scales metres
    half = GridMap(occ, resolution=0.5)
    assert polyline_clearance(np.array([[0.75, 0.75], [3.25, 0.75]]), half) == pytest.approx(0.75)


def test_timing_stats():
    calls = []
    stats = timing_stats(lambda: calls.append(1), runs=7, warmup=2)
    assert len(calls) == 9 and stats["runs"] == 7
    assert stats["min_s"] <= stats["median_s"] <= stats["max_s"]
    with pytest.raises(ValueError):
        timing_stats(lambda: None, runs=0)


@pytest.mark.parametrize(
    "fn", [polyline_length, turning_points, total_heading_change, discrete_curvature]
)
def test_points_of_the_wrong_shape_are_a_typed_error(fn):
    from usvplan.errors import ParameterError

    for bad in (np.array([0.0, 3.0, 4.0]), np.zeros((3, 3))):
        with pytest.raises(ParameterError, match=r"\(N, 2\)"):
            fn(bad)
    assert np.size(fn(np.zeros((0, 2)))) <= 1  # empty paths are fine: 0 or an empty array
