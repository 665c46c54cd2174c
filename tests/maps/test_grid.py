"""GridMap: coordinates, immutability, the exact distance field, inflation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from usvplan.errors import MapFormatError, OutOfBounds
from usvplan.maps import GridMap


def brute_clearance(occ, points):
    """Distance from each point to the nearest obstacle square, the border included."""
    ys, xs = np.nonzero(np.pad(occ, 1, constant_values=True))
    xs, ys = xs - 1.0, ys - 1.0
    out = []
    for px, py in points:
        dx = np.maximum(np.maximum(xs - px, px - (xs + 1)), 0)
        dy = np.maximum(np.maximum(ys - py, py - (ys + 1)), 0)
        out.append(np.sqrt(dx * dx + dy * dy).min())
    return np.array(out)


grids = arrays(bool, st.tuples(st.integers(1, 9), st.integers(1, 9)))


@settings(max_examples=150, deadline=None)
@given(grids, st.floats(0.1, 3.0), st.data())
def test_clearance_is_exact_against_brute_force(occ, res, data):
    h, w = occ.shape
    g = GridMap(occ, resolution=res, origin=(-2.0, 5.0))
    frac = data.draw(arrays(float, (20, 2), elements=st.floats(0, 1, exclude_max=True)))
    pts_cells = frac * [w, h]
    got = g.clearance(g.grid_to_world(pts_cells))
    assert np.allclose(got, brute_clearance(occ, pts_cells) * res)
    yy, xx = np.mgrid[0:h, 0:w]
    centres = np.c_[xx.ravel() + 0.5, yy.ravel() + 0.5]
    assert np.allclose(g.clearance_field.ravel(), brute_clearance(occ, centres) * res)


@settings(max_examples=100, deadline=None)
@given(grids, st.floats(0.0, 3.0))
def test_inflate_blocks_exactly_the_cells_closer_than_radius(occ, radius):
    g = GridMap(occ)
    inflated = g.inflate(radius).occupancy
    assert (inflated | ~occ).all()  # never frees a cell
    assert np.array_equal(inflated, occ | (g.clearance_field < radius))


def test_coordinates_follow_spec_section_1():
    occ = np.zeros((4, 6), bool)
    occ[3, 0] = True  # top-left cell is (x=0, y=3)
    g = GridMap(occ, resolution=2.0, origin=(100.0, -50.0))
    assert not g.is_free((0, 3)) and g.is_free((0, 0)) and not g.is_free((6, 0))
    assert g.cell_to_world([5, 3]).tolist() == [111.0, -43.0]
    assert g.world_to_cell([[100.0, -50.0], [111.99, -42.01]]).tolist() == [[0, 0], [5, 3]]
    # grid point (1.5, 2.5): half a cell right of and below the corner of cell (0, 3)
    assert g.clearance([103.0, -45.0]) == pytest.approx(np.sqrt(2.0))
    with pytest.raises(OutOfBounds):
        g.check_cell((6, 0))


def test_map_is_immutable_and_compares_by_value():
    occ = np.zeros((2, 2), bool)
    g = GridMap(occ)
    occ[0, 0] = True  # the map took a copy
    assert g.is_free((0, 0))
    with pytest.raises(ValueError):
        g.occupancy[0, 0] = True
    assert g == GridMap(np.zeros((2, 2), bool)) and hash(g) == hash(GridMap(np.zeros((2, 2))))
    assert g != GridMap(np.zeros((2, 2), bool), resolution=0.5)


@pytest.mark.parametrize(
    ("occ", "kwargs"),
    [
        (np.zeros((0, 3), bool), {}),
        (np.zeros(3, bool), {}),
        (np.full((2, 2), 0.5), {}),
        (np.zeros((2, 2), bool), {"resolution": float("nan")}),
        (np.zeros((2, 2), bool), {"resolution": -1.0}),
        (np.zeros((2, 2), bool), {"origin": (0.0, float("inf"))}),
    ],
)
def test_bad_maps_raise_map_format_error(occ, kwargs):
    with pytest.raises(MapFormatError):
        GridMap(occ, **kwargs)


def test_free_regions_are_four_connected():
    occ = np.array([[0, 1], [1, 0]], bool)  # two cells touching only diagonally
    assert GridMap(occ).free_regions()[1] == 2
