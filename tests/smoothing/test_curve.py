"""Piecewise Bezier curves: length, sampling, continuity classes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.errors import ParameterError
from usvplan.smoothing.curve import PiecewiseBezier, bezier_curvature, bezier_points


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


def _random_chain(rng: np.random.Generator) -> PiecewiseBezier:
    """Pieces of degree 1-5: smooth joints (the next piece leaves along the previous
    end tangent) and corners, zero-length pieces, vanishing end speeds, a first
    control point 1e-7 along the tangent (a direction) or 1e-14 off in any direction
    (below the 1e-12 relative threshold: not a direction)."""
    pieces, cursor, tangent = [], np.zeros(2), np.array([1.0, 0.0])
    for _ in range(int(rng.integers(1, 9))):
        degree = int(rng.integers(1, 6))
        smooth = rng.random() < 0.5
        if not smooth:
            ang = rng.uniform(-math.pi, math.pi)
            tangent = np.array([math.cos(ang), math.sin(ang)])
        length = 0.0 if rng.random() < 0.1 else rng.uniform(0.1, 3.0)
        ctrl = np.array([cursor + tangent * length * (k / degree) for k in range(degree + 1)])
        if degree > 1:
            ctrl[2:] += rng.normal(0, 0.3, (degree - 1, 2))  # ctrl[1] keeps the tangent
        kind = rng.random()
        if degree > 1 and kind < 0.2:
            ctrl[1] = ctrl[0]  # a vanishing end speed
        elif degree > 1 and kind < 0.35:
            ctrl[1] = ctrl[0] + 1e-7 * tangent
        elif degree > 2 and kind < 0.5:
            ctrl[1] = ctrl[0] + 1e-14 * rng.normal(0, 1, 2)
            ctrl[2] = ctrl[0] + tangent * rng.uniform(0.1, 1.0)  # the tangent is this one
        pieces.append(ctrl)
        cursor = ctrl[-1]
        for q in ctrl[-2::-1]:
            d = ctrl[-1] - q
            if np.hypot(*d) > 1e-6:
                tangent = d / np.hypot(*d)
                break
    return PiecewiseBezier(pieces)


@given(seed=st.integers(0, 100_000), step=st.floats(0.05, 1.0))
@settings(max_examples=150, deadline=None)
def test_chain_evaluation_equals_piece_by_piece(seed, step):
    # The curve evaluates the whole chain in one numba call; piece by piece with the
    # public single-piece functions, the joints as documented, it must be the same.
    curve = _random_chain(np.random.default_rng(seed))
    pts, kap = curve.sample(step)
    ref_pts, ref_kap = [], []
    for i, c in enumerate(curve.pieces):
        n = max(2, math.ceil(curve.piece_lengths()[i] / step) + 1)
        t = np.linspace(0.0, 1.0, n)
        p, k = bezier_points(c, t), np.zeros(n) if len(c) == 2 else bezier_curvature(c, t)
        if i:
            ax, ay, bx, by = *_tangent(curve.pieces[i - 1], True), *_tangent(c, False)
            corner = (
                (ax or ay)
                and (bx or by)
                and not (abs(ax * by - ay * bx) <= 1e-6 and ax * bx + ay * by > 0)
            )
            prev = ref_kap.pop()
            ref_pts.pop()
            k[0] = math.nan if corner else prev if abs(prev) > abs(k[0]) else k[0]
        ref_pts.extend(p)
        ref_kap.extend(k)
    ref_pts, ref_kap = np.array(ref_pts), np.array(ref_kap)
    if not (ref_pts != ref_pts[0]).any():
        ref_pts, ref_kap = ref_pts[:1], np.zeros(1)
    np.testing.assert_array_equal(pts, ref_pts)
    np.testing.assert_array_equal(kap, ref_kap)  # nan where nan
    g1 = [not math.isnan(v) for v in ref_kap]
    corners = len(curve.pieces) > 1 and not all(g1)
    assert (curve.max_curvature() == math.inf) == corners
    if not corners:
        assert curve.max_curvature() >= np.abs(ref_kap).max() - 1e-9


def _tangent(c: np.ndarray, at_end: bool) -> tuple[float, float]:
    """Unit tangent at an end: the first control point apart from that end."""
    end = c[-1] if at_end else c[0]
    for q in c[::-1] if at_end else c:
        v = (end - q) if at_end else (q - end)
        n = math.hypot(*v)
        if n > 1e-12 * (1.0 + np.abs(end).max()):
            return float(v[0] / n), float(v[1] / n)
    return 0.0, 0.0
