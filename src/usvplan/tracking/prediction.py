"""Predictions with uncertainty: each track's future position as a mean and a covariance.

The tracker's own filter is run forward without measurements (for the IMM: mixing
and both models at every step, the model probabilities following their Markov
chain), and the mixture is moment-matched at every step. A 95 % region of a
prediction is the ellipse ``(p - mean)^T cov^-1 (p - mean) <= chi2_2(0.95) = 5.991``.
"""

from __future__ import annotations

import numpy as np

from usvplan.tracking import filters
from usvplan.tracking.tracker import Tracker

__all__ = ["CHI2_95", "inside", "predict_tracks"]

CHI2_95 = 5.991464547107979
"""The 95 % quantile of the chi-square distribution with 2 degrees of freedom."""


def predict_tracks(
    tracker: Tracker, dt: float, n_steps: int, confirmed_only: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Predicted positions of the tracks at ``k dt`` [s] from the tracker's time, ``k =
    0..n_steps``: means ``(n_steps + 1, m, 2)`` [m] and covariances ``(n_steps + 1, m, 2,
    2)`` [m^2], in the order of :meth:`Tracker.snapshot`.

    Examples
    --------
    >>> from usvplan.sensing.base import Report
    >>> from usvplan.tracking.tracker import TrackerParams
    >>> tr = Tracker(TrackerParams(model="cv", confirm_hits=1), radius=0.5, revisit=1.0)
    >>> tr.step(0.0, Report(0.0, np.array([[0.0, 0.0, 1.0, 0.0]]), 1e-2 * np.eye(4)[None]))
    >>> mean, cov = predict_tracks(tr, 1.0, 2)
    >>> mean[:, 0, 0].round(6).tolist()  # straight on at 1 m/s
    [0.0, 1.0, 2.0]
    >>> bool(cov[2, 0, 0, 0] > cov[1, 0, 0, 0] > cov[0, 0, 0, 0])  # and growing
    True
    """
    q = tracker.params
    sel = tracker.confirmed if confirmed_only else np.ones(len(tracker), dtype=bool)
    x, p, mu = tracker.x[sel], tracker.p[sel], tracker.mu[sel]
    m = int(sel.sum())
    means = np.zeros((n_steps + 1, m, 2))
    covs = np.zeros((n_steps + 1, m, 2, 2))
    noise = (q.accel_noise, q.turn_noise, q.switch_rate)
    for k in range(n_steps + 1):
        if k:
            x, p, mu = filters.imm_predict(x, p, mu, dt, tracker.models, noise)
        mean, cov = filters.combine(x, p, mu)
        means[k], covs[k] = mean[:, :2], cov[:, :2, :2]
    return means, covs


def inside(
    points: np.ndarray, means: np.ndarray, covs: np.ndarray, level: float = CHI2_95
) -> np.ndarray:
    """Whether each point ``(..., 2)`` lies in the ellipse of its mean ``(..., 2)`` and
    covariance ``(..., 2, 2)`` at the chi-square ``level`` (default: the 95 % region).

    >>> inside(np.array([[1.0, 0.0], [3.0, 0.0]]), np.zeros((2, 2)), np.eye(2)[None].repeat(2, 0))
    array([ True, False])
    """
    y = points - means
    maha = (y[..., None, :] @ np.linalg.inv(covs) @ y[..., :, None])[..., 0, 0]
    return maha <= level
