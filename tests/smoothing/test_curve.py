"""Piecewise Bezier curves: length, sampling, continuity classes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from usvplan.errors import ParameterError
from usvplan.smoothing.curve import PiecewiseBezier


def test_quarter_circle_approximation_length():
    # cubic approximation of a unit quarter circle (k = 0.5523): length within 1e-3 of pi/2
    k = 4 / 3 * (math.sqrt(2) - 1)
    c = PiecewiseBezier([np.array([[1, 0], [1, k], [k, 1], [0, 1]], float)])
    assert c.length() == pytest.approx(math.pi / 2, abs=5e-4)
    pts, kap = c.sample(0.01)
    assert np.hypot(*pts.T) == pytest.approx(1.0, abs=3e-4)
    assert kap == pytest.approx(1.0, abs=3e-2)  # the cubic's curvature varies by 2.2 %


def test_polyline_sampling_marks_corners():
    c = PiecewiseBezier.from_polyline(np.array([[0, 0], [2, 0], [2, 2.0]]))
    pts, kap = c.sample(0.5)
    assert len(pts) == 9 and np.isnan(kap[4]) and np.nansum(np.abs(kap)) == 0
    assert c.max_curvature() == math.inf
    assert c.joint_classes() == ["C0"]


def test_continuity_classes():
    line = np.array([[0.0, 0.0], [1.0, 0.0]])
    arc = np.array([[1.0, 0.0], [2.0, 0.0], [3.0, 1.0]])  # tangent along x, curvature != 0
    assert PiecewiseBezier([line, arc]).continuity() == "G1"
    flat_start = np.array([[1.0, 0.0], [1.5, 0.0], [2.0, 0.0], [3.0, 1.0]])  # kappa(0) = 0
    assert PiecewiseBezier([line, flat_start]).continuity() == "G2"
    with pytest.raises(ParameterError):
        PiecewiseBezier([line, np.array([[5.0, 0.0], [6.0, 0.0]])])
