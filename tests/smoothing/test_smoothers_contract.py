"""Every registered smoother follows the same contract."""

from __future__ import annotations

import numpy as np
import pytest

from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.smoothing import SMOOTHERS, Smoother, SmoothResult

NAMES = SMOOTHERS.names()


@pytest.mark.parametrize("name", NAMES)
def test_contract(name):
    smoother = SMOOTHERS.make(name)
    assert isinstance(smoother, Smoother) and smoother.name == name
    assert smoother.params == type(smoother).Params()
    occ = np.zeros((16, 16), dtype=bool)
    occ[4:12, 7:9] = True
    grid = GridMap(occ, resolution=0.5, origin=(10.0, 20.0))
    cells = np.array([[2, 2], [3, 3], [4, 4], [5, 3], [6, 3], [9, 3], [10, 4], [13, 13]])
    poly = grid.cell_to_world(cells)
    a = smoother.smooth(poly, grid)
    b = SMOOTHERS.make(name).smooth(poly, grid)
    assert isinstance(a, SmoothResult)
    np.testing.assert_array_equal(a.points, b.points)  # deterministic
    np.testing.assert_allclose(a.points[0], poly[0])
    np.testing.assert_allclose(a.points[-1], poly[-1])
    assert a.points.shape[1] == 2 and len(a.curvature) == len(a.points)
    assert a.length == pytest.approx(a.curve.length())
    assert float(grid.clearance(a.points).min()) > 0.0


@pytest.mark.parametrize("name", NAMES)
def test_bad_input_is_a_typed_error(name):
    smoother = SMOOTHERS.make(name)
    grid = GridMap(np.zeros((4, 4), dtype=bool))
    with pytest.raises(ParameterError):
        smoother.smooth(np.array([1.0, 2.0, 3.0]), grid)
    with pytest.raises(ParameterError):
        smoother.smooth(np.array([[0.5, 0.5], [np.nan, 1.0]]), grid)
    with pytest.raises(ParameterError):
        SMOOTHERS.make({"type": name, "no_such_parameter": 1})


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("poly", [[[1.5, 2.5]], [[1.5, 2.5], [1.5, 2.5]]])
def test_a_single_point_stays_a_single_point(name, poly):
    grid = GridMap(np.zeros((4, 4), dtype=bool))
    out = SMOOTHERS.make(name).smooth(np.array(poly), grid)
    assert out.points.tolist() == [[1.5, 2.5]]
    assert out.curvature.tolist() == [0.0] and out.length == 0.0
