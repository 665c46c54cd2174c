"""GridMap: coordinates, immutability, the exact distance field, inflation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from usvplan.errors import MapFormatError, OutOfBounds, ParameterError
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


@settings(max_examples=200, deadline=None)
@given(arrays(bool, st.tuples(st.integers(1, 40), st.integers(1, 40))))
def test_numba_field_equals_the_scipy_half_lattice_reference(occ):
    from usvplan.maps import _distance

    assert np.allclose(
        _distance.centre_clearance_field(occ), _distance.centre_clearance_field_edt(occ), atol=1e-12
    )


def test_field_on_a_long_open_map_hand_values():
    occ = np.zeros((1, 7), bool)
    occ[0, 6] = True  # a 1-row strip: every centre is 0.5 from the top/bottom border
    assert GridMap(occ).clearance_field.tolist() == [[0.5] * 6 + [0.0]]
    occ = np.zeros((9, 9), bool)
    occ[4, 4] = True  # centre block; corner cell (0, 0) is nearest to the border
    f = GridMap(occ, resolution=2.0).clearance_field
    assert f[4, 4] == 0.0 and f[0, 0] == 1.0  # half a cell of 2 m
    assert f[2, 2] == pytest.approx(2.0 * np.sqrt(4.5))  # block corner (1.5, 1.5) cells away
    assert f[4, 2] == pytest.approx(2.0 * 1.5)  # block's facing edge 1.5 cells away


@pytest.mark.parametrize(
    ("point", "cell"),
    [
        ((-3.0, -2.0), (0, 0)),  # the lower-left corner belongs to cell (0, 0)
        ((-2.7, -1.7), (1, 1)),  # a boundary computed in floating point, -3 + 0.3 * 1
        ((-2.1, -2.0), (3, 0)),  # -3 + 0.3 * 3: 2.9999999999999996 cells without snapping
        ((-3.0000001, -2.0), (-1, 0)),  # just left of the map
        ((-1.8, -0.8), (4, 4)),  # the far corner is outside ([k, k+1) cells)
    ],
)
def test_world_to_cell_at_exact_boundaries_and_negative_origin(point, cell):
    g = GridMap(np.zeros((4, 4), bool), resolution=0.3, origin=(-3.0, -2.0))
    assert tuple(g.world_to_cell(point).tolist()) == cell


@settings(max_examples=200, deadline=None)
@given(
    st.integers(-50, 50),
    st.integers(-50, 50),
    st.floats(0.01, 10.0),
    st.floats(-1e4, 1e4),
    st.floats(-1e4, 1e4),
)
def test_cell_corners_round_trip(kx, ky, res, ox, oy):
    g = GridMap(np.zeros((2, 2), bool), resolution=res, origin=(ox, oy))
    assert g.world_to_cell(g.grid_to_world([kx, ky])).tolist() == [kx, ky]
    assert g.world_to_cell(g.cell_to_world([kx, ky])).tolist() == [kx, ky]


def test_world_to_cell_refuses_non_finite_points():
    g = GridMap(np.zeros((2, 2), bool))
    for bad in ([np.nan, 0.0], [[0.0, 0.0], [0.0, np.inf]]):
        with pytest.raises(OutOfBounds, match="NaN or infinite"):
            g.world_to_cell(bad)
    assert g.world_to_cell([1e300, -1e300]).tolist() == [2**62, -(2**62)]  # no int64 wrap


@pytest.mark.parametrize("cell", [(0.5, 0), (-0.5, 0), (np.nan, 0), (np.inf, 0), ("a", 0), (1,)])
def test_non_integral_cells_are_refused_not_truncated(cell):
    g = GridMap(np.zeros((2, 2), bool))
    with pytest.raises(OutOfBounds, match="integer cell indices"):
        g.is_free(cell)
    with pytest.raises(OutOfBounds, match="integer cell indices"):
        g.check_cell(cell)
    assert g.is_free((1.0, np.int64(1))) and g.check_cell(np.array([1, 0])) == (1, 0)


def test_clearance_outside_and_at_nan_points_is_zero():
    g = GridMap(np.zeros((3, 3), bool), origin=(-1.5, -1.5))
    got = g.clearance([[0.0, 0.0], [-1.5, 0.0], [-1.6, 0.0], [np.nan, 0.0], [0.0, np.inf]])
    assert got.tolist() == [1.5, 0.0, 0.0, 0.0, 0.0]


def test_inflate_edges():
    occ = np.zeros((1, 5), bool)
    occ[0, 2] = True
    g = GridMap(occ)
    # cell 0's centre is 0.5 from the border and 1.5 from the block: strict "<"
    assert g.inflate(1.5).occupancy.astype(int).tolist() == [[1, 1, 1, 1, 1]]
    assert g.inflate(0.5000001).occupancy.astype(int).tolist() == [[1, 1, 1, 1, 1]]
    assert g.inflate(0.0) is g and g.inflate(-1.0) is g
    for bad in (np.nan, np.inf, "wide", None):
        with pytest.raises(ParameterError):
            g.inflate(bad)


def test_extent_must_be_finite():
    with pytest.raises(MapFormatError, match="extent overflows"):
        GridMap(np.zeros((20, 20), bool), resolution=1e308)
    with pytest.raises(MapFormatError, match="extent overflows"):
        GridMap(np.zeros((2, 2), bool), resolution=1e308, origin=(1.7e308, 0.0))
