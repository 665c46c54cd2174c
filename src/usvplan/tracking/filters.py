"""Kalman filters over many tracks at once: constant velocity, constant turn, and an IMM.

The state of a track is ``[x, y, vx, vy, w]``: position [m], velocity [m/s] and turn
rate [rad/s] (counter-clockwise positive). Two motion models share it:

* ``cv`` — nearly constant velocity (white-noise acceleration of intensity
  ``accel_noise`` [m^2/s^3]); the turn rate is forgotten (set to 0);
* ``ct`` — nearly coordinated turn: the velocity turns at ``w``, which follows a
  random walk of intensity ``turn_noise`` [rad^2/s^3]; an extended Kalman filter
  (exact Jacobian, series near ``w = 0``).

The interacting multiple model (IMM, Blom and Bar-Shalom 1988) runs both and mixes
them by their probabilities, which switch at ``switch_rate`` [1/s] each way. Every
function takes stacked arrays: means ``(N, M, 5)``, covariances ``(N, M, 5, 5)``,
model probabilities ``(N, M)`` for ``N`` tracks and ``M`` models, and works on all
tracks in one numpy call (no loop over tracks: 25 tracks cost about what one does).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "MODELS",
    "combine",
    "imm_predict",
    "imm_update",
    "mix",
    "predict_ct",
    "predict_cv",
    "switch_matrix",
]

MODELS = ("cv", "ct")
"""The motion models, in the order of the IMM's model axis."""

DIM = 5


def _noise(dt: float, accel_noise: float, turn_noise: float) -> np.ndarray:
    """Process noise (5, 5) over ``dt`` [s]: white acceleration and turn-rate walk."""
    q = np.zeros((DIM, DIM))
    for i in (0, 1):
        q[i, i] = accel_noise * dt**3 / 3.0
        q[i, i + 2] = q[i + 2, i] = accel_noise * dt**2 / 2.0
        q[i + 2, i + 2] = accel_noise * dt
    q[4, 4] = turn_noise * dt
    return q


def predict_cv(
    x: np.ndarray, p: np.ndarray, dt: float, accel_noise: float, turn_noise: float
) -> tuple[np.ndarray, np.ndarray]:
    """Constant-velocity prediction of means ``(..., 5)`` and covariances ``(..., 5, 5)``.

    >>> x, p = predict_cv(np.array([0.0, 0.0, 1.0, 2.0, 0.3]), np.eye(5), 0.5, 0.0, 0.0)
    >>> x.tolist()
    [0.5, 1.0, 1.0, 2.0, 0.0]
    """
    f = np.eye(DIM)
    f[0, 2] = f[1, 3] = dt
    f[4, 4] = 0.0  # a straight mover does not turn: the turn rate is forgotten
    xn = x @ f.T
    pn = f @ p @ f.T + _noise(dt, accel_noise, turn_noise)
    return xn, pn


def _ct_terms(w: np.ndarray, dt: float) -> tuple[np.ndarray, ...]:
    """``sin(w dt)/w``, ``(1 - cos(w dt))/w`` and their derivatives in ``w`` (series near 0)."""
    wt = w * dt
    small = np.abs(wt) < 1e-4
    ws = np.where(small, 1.0, w)
    s, c = np.sin(wt), np.cos(wt)
    a = np.where(small, dt - w * w * dt**3 / 6.0, s / ws)
    b = np.where(small, w * dt**2 / 2.0 - w**3 * dt**4 / 24.0, (1.0 - c) / ws)
    da = np.where(small, -w * dt**3 / 3.0, (dt * c * ws - s) / (ws * ws))
    db = np.where(small, dt**2 / 2.0 - w * w * dt**4 / 8.0, (dt * s * ws - (1.0 - c)) / (ws * ws))
    return s, c, a, b, da, db


def predict_ct(
    x: np.ndarray, p: np.ndarray, dt: float, accel_noise: float, turn_noise: float
) -> tuple[np.ndarray, np.ndarray]:
    """Coordinated-turn EKF prediction of means ``(..., 5)`` and covariances ``(..., 5, 5)``.

    >>> x, _ = predict_ct(np.array([1.0, 0.0, 0.0, 1.0, 1.0]), np.eye(5), math.pi / 2, 0.0, 0.0)
    >>> np.round(x, 12).tolist()  # a quarter of the unit circle
    [0.0, 1.0, -1.0, 0.0, 1.0]
    """
    vx, vy, w = x[..., 2], x[..., 3], x[..., 4]
    s, c, a, b, da, db = _ct_terms(w, dt)
    xn = np.stack(
        [
            x[..., 0] + a * vx - b * vy,
            x[..., 1] + b * vx + a * vy,
            c * vx - s * vy,
            s * vx + c * vy,
            w,
        ],
        axis=-1,
    )
    f = np.zeros((*x.shape[:-1], DIM, DIM))
    f[..., 0, 0] = f[..., 1, 1] = f[..., 4, 4] = 1.0
    f[..., 0, 2], f[..., 0, 3], f[..., 0, 4] = a, -b, da * vx - db * vy
    f[..., 1, 2], f[..., 1, 3], f[..., 1, 4] = b, a, db * vx + da * vy
    f[..., 2, 2], f[..., 2, 3], f[..., 2, 4] = c, -s, -dt * (s * vx + c * vy)
    f[..., 3, 2], f[..., 3, 3], f[..., 3, 4] = s, c, dt * (c * vx - s * vy)
    pn = f @ p @ np.swapaxes(f, -1, -2) + _noise(dt, accel_noise, turn_noise)
    return xn, pn


_PREDICT = {"cv": predict_cv, "ct": predict_ct}


def switch_matrix(n_models: int, dt: float, switch_rate: float) -> np.ndarray:
    """Probabilities ``[i, j]`` of going from model ``i`` to ``j`` within ``dt`` [s]
    (a continuous-time chain leaving each model at ``switch_rate`` [1/s]).

    >>> switch_matrix(2, 1.0, 0.0).tolist()
    [[1.0, 0.0], [0.0, 1.0]]
    """
    if n_models == 1:
        return np.ones((1, 1))
    stay = (1.0 + (n_models - 1) * math.exp(-n_models * switch_rate * dt)) / n_models
    move = (1.0 - stay) / (n_models - 1)
    return np.full((n_models, n_models), move) + (stay - move) * np.eye(n_models)


def mix(
    x: np.ndarray, p: np.ndarray, mu: np.ndarray, trans: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IMM mixing step: each model's starting mean and covariance, and the predicted
    model probabilities ``c_j = sum_i trans[i, j] mu_i``."""
    c = mu @ trans  # (N, M)
    w = mu[:, :, None] * trans[None, :, :] / np.maximum(c[:, None, :], 1e-300)  # (N, i, j)
    # a model no mover can be in keeps its own state (not the zero mixture of nothing)
    gone = c[:, None, :] <= 1e-300
    w = np.where(gone, np.eye(len(trans))[None], w)
    x0 = np.einsum("nij,nid->njd", w, x)
    dx = x[:, :, None, :] - x0[:, None, :, :]  # (N, i, j, 5)
    p0 = np.einsum("nij,nijde->njde", w, p[:, :, None] + dx[..., :, None] * dx[..., None, :])
    return x0, p0, c


def imm_predict(
    x: np.ndarray,
    p: np.ndarray,
    mu: np.ndarray,
    dt: float,
    models: tuple[str, ...],
    noise: tuple[float, float, float],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mix, then predict every model over ``dt`` [s]; ``noise`` is ``(accel_noise,
    turn_noise, switch_rate)``. Returns the predicted means, covariances and model
    probabilities."""
    accel, turn, rate = noise
    if dt <= 0.0:
        return x, p, mu
    x0, p0, c = mix(x, p, mu, switch_matrix(len(models), dt, rate))
    xs, ps = [], []
    for j, name in enumerate(models):
        xj, pj = _PREDICT[name](x0[:, j], p0[:, j], dt, accel, turn)
        xs.append(xj)
        ps.append(pj)
    return np.stack(xs, axis=1), np.stack(ps, axis=1), c


def imm_update(
    x: np.ndarray, p: np.ndarray, mu: np.ndarray, z: np.ndarray, r: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Update every model of ``N`` tracks with one measurement each: ``z`` (N, d) of the
    first ``d`` state components (2: position, 4: position and velocity), noise ``r``
    (N, d, d). Joseph form; the model probabilities are reweighted by each model's
    measurement likelihood."""
    d = z.shape[1]
    hp = p[..., :d, :]  # H P, (N, M, d, 5)
    s = hp[..., :d] + r[:, None]  # (N, M, d, d)
    s_inv = np.linalg.inv(s)
    k = np.swapaxes(hp, -1, -2) @ s_inv  # (N, M, 5, d)
    y = z[:, None, :] - x[..., :d]
    xn = x + (k @ y[..., None])[..., 0]
    ikh = np.broadcast_to(np.eye(DIM), (*k.shape[:-2], DIM, DIM)).copy()
    ikh[..., :d] -= k
    pn = ikh @ p @ np.swapaxes(ikh, -1, -2) + k @ r[:, None] @ np.swapaxes(k, -1, -2)
    maha = (y[..., None, :] @ s_inv @ y[..., :, None])[..., 0, 0]
    _, logdet = np.linalg.slogdet(s)
    loglik = -0.5 * (maha + logdet)
    loglik -= loglik.max(axis=1, keepdims=True)  # only the ratio between models counts
    w = mu * np.exp(loglik)
    return xn, pn, w / np.maximum(w.sum(axis=1, keepdims=True), 1e-300)


def combine(x: np.ndarray, p: np.ndarray, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mixture's mean ``(N, 5)`` and covariance ``(N, 5, 5)`` (moment matched)."""
    mean = np.einsum("nm,nmd->nd", mu, x)
    dx = x - mean[:, None, :]
    cov = np.einsum("nm,nmde->nde", mu, p + dx[..., :, None] * dx[..., None, :])
    return mean, cov
