"""Piecewise Bezier curves: length, sampling, continuity classes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from usvplan.errors import ParameterError
from usvplan.smoothing._curvature_bound import RTOL_WORST
from usvplan.smoothing.curve import (
    PiecewiseBezier,
    bezier_curvature,
    bezier_derivatives,
    bezier_points,
)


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
@example(seed=48335, step=0.1435164295799167)  # the sampled certificate under-reported
@settings(max_examples=150, deadline=None)
def test_chain_evaluation_equals_piece_by_piece(seed, step):
    # The curve evaluates the whole chain in one numba call; piece by piece with the
    # public single-piece functions, the joints as documented, it must be the same.
    curve = _random_chain(np.random.default_rng(seed))
    pts, kap = curve.sample(step)
    ref_pts, ref_kap, ref_err = [], [], []
    for i, c in enumerate(curve.pieces):
        n = max(2, math.ceil(curve.piece_lengths()[i] / step) + 1)
        t = np.linspace(0.0, 1.0, n)
        p, k = bezier_points(c, t), np.zeros(n) if len(c) == 2 else bezier_curvature(c, t)
        err = _sample_rounding(c, t)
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
            err[0] = max(err[0], ref_err.pop())
        ref_pts.extend(p)
        ref_kap.extend(k)
        ref_err.extend(err)
    ref_pts, ref_kap = np.array(ref_pts), np.array(ref_kap)
    if not (ref_pts != ref_pts[0]).any():
        ref_pts, ref_kap = ref_pts[:1], np.zeros(1)
    np.testing.assert_array_equal(pts, ref_pts)
    np.testing.assert_array_equal(kap, ref_kap)  # nan where nan
    g1 = [not math.isnan(v) for v in ref_kap]
    corners = len(curve.pieces) > 1 and not all(g1)
    cert = curve.max_curvature()
    # inf at a corner; finite on every piece that is not (nearly) singular. A piece
    # that stops where it turns has unbounded curvature (inf, which the sampled
    # certificate this replaced reported finite); one whose speed is 1e-14 at an end
    # has curvature ~ 1e30 there and may get inf (conservative).
    if corners:
        assert cert == math.inf
    elif not any(_near_singular(c) for c in curve.pieces):
        assert math.isfinite(cert)
    if not corners and len(ref_kap) == len(ref_err):
        # a proof: it may differ from a sample only by that sample's own rounding
        # (a straight piece samples |kappa| ~ 1e-17 where the bound is exactly 0)
        ok = np.isfinite(ref_err)  # at a vanishing speed the sampler uses a nearby t
        assert (cert >= np.abs(ref_kap)[ok] - np.asarray(ref_err)[ok]).all()


def _sample_rounding(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Rounding bound of the sampled |kappa|: a few ulps of |B''| / |B'|^2 (the cross
    product of B' and B'', each evaluated to ~1e-16 relative); inf at zero speed."""
    if len(c) == 2:
        return np.zeros(len(t))
    d1, d2 = bezier_derivatives(c, t)
    s2 = (d1**2).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(s2 > 1e-24, 1e-13 * np.hypot(*d2.T) / s2 + 1e-15, np.inf)


def _near_singular(c: np.ndarray) -> bool:
    """An end whose first control-point difference is below 1e-12 of the scale and
    towards which the curvature blows up: above 1e6 at 1e-9 inside, or growing like
    1/t (50x from 1e-7 to 1e-9: the speed vanishes where the piece turns)."""
    scale = 1.0 + float(np.abs(c).max())
    for a, b, t in (
        (c[0], c[1], np.array([1e-7, 1e-9])),
        (c[-1], c[-2], 1 - np.array([1e-7, 1e-9])),
    ):
        if len(c) > 2 and np.hypot(*(a - b)) <= 1e-12 * scale:
            k = np.abs(bezier_curvature(c, t))
            if k[1] > 1e6 or k[1] > 50 * k[0] > 0:
                return True
    return False


def _tangent(c: np.ndarray, at_end: bool) -> tuple[float, float]:
    """Unit tangent at an end: the first control point apart from that end."""
    end = c[-1] if at_end else c[0]
    for q in c[::-1] if at_end else c:
        v = (end - q) if at_end else (q - end)
        n = math.hypot(*v)
        if n > 1e-12 * (1.0 + np.abs(end).max()):
            return float(v[0] / n), float(v[1] / n)
    return 0.0, 0.0


def _true_max_abs_curvature(c: np.ndarray) -> float:
    """Largest |curvature| of one piece found independently, by sampling the public
    single-piece function: 20 001 parameters, then 2 001 more around each of the 20
    largest local maxima, twice (a resolution of 1e-10 in t)."""
    t = np.linspace(0.0, 1.0, 20_001)
    k = np.abs(bezier_curvature(c, t))
    best = float(k.max())
    peaks = np.flatnonzero((k >= np.roll(k, 1)) & (k >= np.roll(k, -1)))
    for j in peaks[np.argsort(-k[peaks])][:20]:
        lo, hi = t[max(j - 1, 0)], t[min(j + 1, len(t) - 1)]
        for _ in range(2):
            tt = np.linspace(lo, hi, 2_001)
            kk = np.abs(bezier_curvature(c, tt))
            i = int(kk.argmax())
            best = max(best, float(kk[i]))
            lo, hi = tt[max(i - 1, 0)], tt[min(i + 1, len(tt) - 1)]
    return best


def _random_smooth_piece(rng: np.random.Generator) -> np.ndarray:
    """A Bezier piece of degree 2-7 with distinct control points (bounded curvature)."""
    degree = int(rng.integers(2, 8))
    ctrl = np.cumsum(rng.normal(0.0, 1.0, (degree + 1, 2)) * rng.uniform(0.01, 100.0), axis=0)
    return ctrl


@given(seed=st.integers(0, 2**32 - 1), step=st.floats(0.001, 0.5))
@settings(max_examples=120, deadline=None)
def test_curvature_certificate_is_tight_and_never_below_a_sample(seed, step):
    # The certificate is a proof, not a sample maximum: never below what the curve
    # samples at any step, and within RTOL_WORST = 1e-6 (relative) of an independent
    # maximisation: 1e-10 where float64 resolves the curvature that finely; a nearly
    # straight or nearly stopping piece's curvature is itself known only to ~1e-9
    # (cancellation in B' x B''), and the margin grows to cover that.
    rng = np.random.default_rng(seed)
    piece = _random_smooth_piece(rng)
    curve = PiecewiseBezier([piece])
    cert = curve.max_curvature()
    scale = float(curve.length())
    _, kap = curve.sample(step * scale)
    true_max = _true_max_abs_curvature(piece)
    assert math.isfinite(cert)
    assert cert >= np.abs(kap).max()
    assert cert >= true_max
    assert cert <= true_max * (1 + RTOL_WORST)


def test_curvature_certificate_at_vanishing_speed():
    # P0 == P1, the rest turning: the curve leaves P0 like y ~ x^(3/2), curvature
    # unbounded (~ 1/t) -> inf. Collinear with a stop: a straight line -> 0.
    cusp = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    assert PiecewiseBezier([cusp]).max_curvature() == math.inf
    k = np.abs(bezier_curvature(cusp, np.array([1e-4, 1e-6, 1e-8])))
    assert k[1] > 50 * k[0] and k[2] > 50 * k[1]  # the independent evidence: ~ 1/t
    stop = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    assert PiecewiseBezier([stop]).max_curvature() == 0.0
    # a quadratic is exact: y = x - x^2/2 has curvature 1 at its apex, less elsewhere
    arc = PiecewiseBezier([np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])])
    assert 1.0 <= arc.max_curvature() <= 1.0 + 1e-9
    # a circle of radius 1 approximated by a cubic: independent maximisation agrees
    k4 = 4 / 3 * (math.sqrt(2) - 1)
    quarter = np.array([[1, 0], [1, k4], [k4, 1], [0, 1]], float)
    true_max = _true_max_abs_curvature(quarter)
    assert true_max <= PiecewiseBezier([quarter]).max_curvature() <= true_max * (1 + 1e-9)
    with pytest.raises(ParameterError):
        arc.max_curvature(rtol=0.0)


@given(seed=st.integers(0, 2**32 - 1), count=st.integers(2, 8))
@settings(max_examples=60, deadline=None)
def test_chain_certificate_bounds_the_largest_piece_tightly(seed, count):
    # chain_bound proves the pieces below the largest bound so far only against that
    # bound (not tightly): its result must still bound the chain's true maximum and
    # stay within RTOL_WORST of it, whichever piece is largest and wherever it stands.
    from usvplan.smoothing._curvature_bound import chain_bound, piece_bound

    rng = np.random.default_rng(seed)
    pieces = [_random_smooth_piece(rng) for _ in range(count)]
    offsets = np.concatenate([[0], np.cumsum([len(p) for p in pieces])]).astype(np.int64)
    ctrl = np.ascontiguousarray(np.vstack(pieces))
    cert = chain_bound(ctrl, offsets, 1e-10)
    true_max = max(_true_max_abs_curvature(p) for p in pieces)
    tight = max(piece_bound(p, 1e-10) for p in pieces)
    assert true_max <= cert <= true_max * (1 + RTOL_WORST)
    assert tight / (1 + RTOL_WORST) <= cert <= tight * (1 + RTOL_WORST)
