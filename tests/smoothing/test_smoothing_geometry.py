"""Exact segment/square geometry against brute force and hand cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _smoothing_cases import brute_clearance, random_grid
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.smoothing._geometry import (
    nearest_obstacle_point,
    polyline_clearance_cells,
    segment_clear,
    segment_clearance,
    segment_square_distance,
)

coord = st.floats(-4.0, 4.0, allow_nan=False)


@pytest.mark.parametrize(
    ("seg", "square", "expected"),
    [
        ((0, 0, 4, 0), (1, 1.5), 1.5),  # parallel below the square
        ((0, 0, 1, 1), (1, 0), 0.0),  # touches the corner (1, 1)
        ((0, 3, 3, 0), (0, 0), 0.5 * math.sqrt(2)),  # corner (1, 1) to the line x + y = 3
        ((1.5, -1, 1.5, 3), (1, 0), 0.0),  # crosses the square
        ((-2, 0.5, -1, 0.5), (0, 0), 1.0),  # end point to the left face
        ((3, 3, 3, 3), (0, 0), math.sqrt(8)),  # a point segment, corner (1, 1)
    ],
)
def test_segment_square_distance_hand_cases(seg, square, expected):
    assert segment_square_distance(*map(float, seg), *map(float, square)) == pytest.approx(
        expected, abs=1e-12
    )


@settings(max_examples=200, deadline=None)
@given(coord, coord, coord, coord, st.integers(-3, 3), st.integers(-3, 3))
def test_segment_square_distance_matches_dense_sampling(ax, ay, bx, by, cx, cy):
    d = segment_square_distance(ax, ay, bx, by, float(cx), float(cy))
    t = np.linspace(0.0, 1.0, 2001)[:, None]
    p = np.array([ax, ay]) + t * np.array([bx - ax, by - ay])
    dx = np.maximum(np.maximum(cx - p[:, 0], p[:, 0] - cx - 1.0), 0.0)
    dy = np.maximum(np.maximum(cy - p[:, 1], p[:, 1] - cy - 1.0), 0.0)
    sampled = float(np.hypot(dx, dy).min())
    step = math.hypot(bx - ax, by - ay) / 2000
    assert sampled - step / 2 - 1e-12 <= d <= sampled + 1e-12


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.lists(st.floats(0.2, 23.8), min_size=4, max_size=4))
def test_segment_clearance_and_clear_agree_with_brute_force(seed, xs):
    grid = random_grid(seed)
    occ = grid.occupancy
    ax, ay, bx, by = xs
    exact = segment_clearance(occ, ax, ay, bx, by, 50.0)
    ref = brute_clearance(grid, grid.grid_to_world([ax, ay]), grid.grid_to_world([bx, by]))
    length = math.hypot(bx - ax, by - ay)
    assert ref - length / 4000 - 1e-9 <= exact <= ref + 1e-9
    for r in (0.1, 0.4, 0.7):
        if abs(exact - r) > 1e-12:  # at the boundary itself rounding decides
            assert segment_clear(occ, ax, ay, bx, by, r) == (exact >= r)


def test_map_border_is_an_obstacle():
    occ = np.zeros((4, 10), dtype=bool)
    assert segment_clearance(occ, 0.5, 0.3, 9.5, 0.3, 10.0) == pytest.approx(0.3)
    assert not segment_clear(occ, 0.5, 0.3, 9.5, 0.3, 0.4)
    pts = np.array([[1.0, 2.0], [5.0, 2.0], [5.0, 3.5]])
    assert polyline_clearance_cells(occ, pts, 10.0) == pytest.approx(0.5)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.1, 23.9), st.floats(0.1, 23.9))
def test_nearest_obstacle_point_distance_is_the_clearance(seed, px, py):
    grid = random_grid(seed)
    found = nearest_obstacle_point(grid.occupancy, px, py, 40.0)
    expected = float(grid.clearance(grid.grid_to_world([px, py])))
    assert found[2] == pytest.approx(expected, abs=1e-12)
    assert math.hypot(found[0] - px, found[1] - py) == pytest.approx(expected, abs=1e-12)
    # the nearest point lies on an obstacle square (its clearance is zero)
    assert float(grid.clearance(grid.grid_to_world(found[:2]))) == pytest.approx(0.0, abs=1e-12)
