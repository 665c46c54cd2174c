"""The vectorised filters against filterpy and Stone Soup (external ground truth), and
the IMM's own properties."""

from __future__ import annotations

import datetime
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.tracking import filters

# filterpy's and Stone Soup's state order is [x, vx, y, vy(, w)]; ours [x, y, vx, vy, w]
THEIRS = [0, 2, 1, 3, 4]


def random_cov(rng, n):
    a = rng.normal(size=(n, n))
    return a @ a.T + n * np.eye(n)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.01, 2.0), st.floats(0.01, 5.0))
def test_cv_predict_and_update_equal_filterpy(seed, dt, q):
    from filterpy.kalman import KalmanFilter

    rng = np.random.default_rng(seed)
    p4 = random_cov(rng, 4)
    x = np.concatenate([rng.normal(size=4), [0.0]])
    p = np.zeros((5, 5))
    p[:4, :4] = p4
    p[4, 4] = 0.1
    z, r = rng.normal(size=2), random_cov(rng, 2)
    kf = KalmanFilter(dim_x=4, dim_z=2)
    perm = THEIRS[:4]
    kf.x, kf.P = x[perm].copy(), p4[np.ix_(perm, perm)].copy()
    kf.F = np.array([[1, dt, 0, 0], [0, 1, 0, 0], [0, 0, 1, dt], [0, 0, 0, 1]], float)
    block = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    kf.Q = np.kron(np.eye(2), block)  # continuous white acceleration, per axis
    kf.H = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
    kf.R = r
    kf.predict()
    kf.update(z)
    xp, pp = filters.predict_cv(x, p, dt, q, 0.0)
    xu, pu, mu = filters.imm_update(
        xp[None, None], pp[None, None], np.ones((1, 1)), z[None], r[None]
    )
    back = np.argsort(perm)
    np.testing.assert_allclose(xu[0, 0, :4], kf.x[back], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(pu[0, 0, :4, :4], kf.P[np.ix_(back, back)], rtol=1e-8, atol=1e-9)
    assert mu.tolist() == [[1.0]]


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.01, 3.0), st.floats(0.05, 2.0), st.booleans())
def test_ct_prediction_equals_stone_soup(seed, dt, w, left):
    # Stone Soup differentiates the model numerically (forward differences of 1e-8),
    # which near w = 0 loses (1 - cos(w dt)) / w to round-off (ours takes the series
    # there: test_ct_without_turn_is_cv)
    w = w if left else -w
    dt = round(dt, 6)  # a timedelta (Stone Soup's clock) holds whole microseconds
    from stonesoup.models.transition.nonlinear import ConstantTurn
    from stonesoup.predictor.kalman import ExtendedKalmanPredictor
    from stonesoup.types.state import GaussianState

    rng = np.random.default_rng(seed)
    x = np.concatenate([rng.normal(size=4) * 3, [w]])
    p = random_cov(rng, 5) * 0.01
    model = ConstantTurn(linear_noise_coeffs=np.array([0.4, 0.4]), turn_noise_coeff=0.03)
    t0 = datetime.datetime(2026, 1, 1)
    prior = GaussianState(x[THEIRS], p[np.ix_(THEIRS, THEIRS)], timestamp=t0)
    pred = ExtendedKalmanPredictor(model).predict(
        prior, timestamp=t0 + datetime.timedelta(seconds=dt)
    )
    xn, pn = filters.predict_ct(x, p, dt, 0.4, 0.03)
    back = np.argsort(THEIRS)
    mean = np.asarray(pred.state_vector, dtype=float)[:, 0][back]
    np.testing.assert_allclose(xn, mean, rtol=1e-9, atol=1e-9)
    cov = np.asarray(pred.covar, dtype=float)[np.ix_(back, back)]
    np.testing.assert_allclose(pn, cov, rtol=1e-4, atol=1e-6)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.01, 3.0))
def test_ct_without_turn_is_cv(seed, dt):
    rng = np.random.default_rng(seed)
    x = np.concatenate([rng.normal(size=4) * 3, [0.0]])
    p = random_cov(rng, 5)
    ct, _ = filters.predict_ct(x, p, dt, 0.4, 0.03)
    cv, _ = filters.predict_cv(x, p, dt, 0.4, 0.03)
    np.testing.assert_allclose(ct[:4], cv[:4], atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.floats(-3.0, 3.0), st.floats(0.01, 2.0))
def test_ct_jacobian_is_the_derivative_of_the_mean(w, dt):
    x = np.array([1.0, -2.0, 0.7, 1.3, w])
    _, pn = filters.predict_ct(x, np.eye(5) * 0.0, dt, 1e-12, 1e-12)
    f = np.zeros((5, 5))
    for j in range(5):
        e = np.zeros(5)
        e[j] = 1e-6
        hi, _ = filters.predict_ct(x + e, np.eye(5), dt, 1e-12, 1e-12)
        lo, _ = filters.predict_ct(x - e, np.eye(5), dt, 1e-12, 1e-12)
        f[:, j] = (hi - lo) / 2e-6
    # with P = I the predicted covariance is F F^T (plus negligible noise)
    _, fft = filters.predict_ct(x, np.eye(5), dt, 1e-300, 1e-300)
    np.testing.assert_allclose(fft, f @ f.T, rtol=1e-5, atol=1e-6)
    assert pn.shape == (5, 5)


def test_switch_matrix_rows_are_distributions_and_mixing_keeps_a_single_model():
    for dt in (0.0, 0.1, 5.0):
        m = filters.switch_matrix(2, dt, 0.3)
        np.testing.assert_allclose(m.sum(axis=1), 1.0)
    assert filters.switch_matrix(2, 1e6, 0.3) == pytest.approx(np.full((2, 2), 0.5))
    x = np.random.default_rng(0).normal(size=(3, 2, 5))
    p = np.broadcast_to(np.eye(5), (3, 2, 5, 5)).copy()
    mu = np.array([[1.0, 0.0]] * 3)
    x0, p0, c = filters.mix(x, p, mu, np.eye(2))
    np.testing.assert_allclose(x0, x)  # no switching: each model keeps its own state
    np.testing.assert_allclose(p0, p)
    np.testing.assert_allclose(c, mu)


def test_imm_prefers_the_turn_model_on_a_circle_and_cv_on_a_line():
    rng = np.random.default_rng(5)
    for turning in (True, False):
        x = np.zeros((1, 2, 5))
        x[..., 2] = 1.0
        p = np.broadcast_to(np.diag([0.01, 0.01, 0.01, 0.01, 0.25]), (1, 2, 5, 5)).copy()
        mu = np.full((1, 2), 0.5)
        for k in range(1, 100):
            t = 0.1 * k
            true = [math.sin(t), 1 - math.cos(t)] if turning else [t, 0.0]
            x, p, mu = filters.imm_predict(x, p, mu, 0.1, filters.MODELS, (0.05, 0.01, 0.1))
            z = np.array([true]) + rng.normal(0.0, 0.02, (1, 2))
            x, p, mu = filters.imm_update(x, p, mu, z, np.array([0.02**2 * np.eye(2)]))
        ct = mu[0, filters.MODELS.index("ct")]
        assert (ct > 0.9) if turning else (ct < 0.5), mu
        mean, _ = filters.combine(x, p, mu)
        if turning:
            assert mean[0, 4] == pytest.approx(1.0, abs=0.1)  # the turn rate, estimated
