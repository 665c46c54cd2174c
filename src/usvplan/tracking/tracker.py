"""A multi-target tracker: reports in, tracks with state and covariance out.

Every control step :meth:`Tracker.step` predicts all tracks to the present time with
the filter of :mod:`usvplan.tracking.filters` (``cv``, ``ct`` or their IMM), and, when
the sensor reported, assigns the measurements to the tracks and updates them:

* labelled reports (AIS: an identity per report) go to the track of that identity;
* unlabelled detections are assigned by global nearest neighbour: the assignment
  of least total cost ``d^2 + ln det S`` (``d`` the Mahalanobis distance of the
  measurement from the track's predicted one, ``S`` its covariance) by
  :func:`scipy.optimize.linear_sum_assignment`, among the pairs inside the
  chi-square gate of probability ``gate``.

A measurement that no track takes starts a tentative track at its position (its
velocity from the report, or zero with ``birth_speed_sigma`` [m/s]). A tentative
track is confirmed once it was updated in ``confirm_hits`` of its last
``confirm_window`` scans (a labelled one at its first report: an identity is no
false alarm) and deleted when it can no longer get there; a confirmed track is
deleted when it has not been updated for ``max_coast`` seconds (default
``coast_scans`` of the sensor's revisit time). Only confirmed tracks reach the
controller (:meth:`Tracker.snapshot`): their positions, velocities and a radius,
the scenario's declared mover radius (a sensor measures no radius), grown by
``sigma_margin`` standard deviations of the track's position.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.stats import chi2

from usvplan.params import Params, param
from usvplan.sensing.base import Report
from usvplan.snapshot import ObstacleSnapshot
from usvplan.tracking import filters

__all__ = ["Tracker", "TrackerParams"]

_MODELS = {"cv": ("cv",), "ct": ("ct",), "imm": filters.MODELS}
_FAR = 1e12  # the cost of a pair outside the gate (never chosen over a gated pair)


@dataclasses.dataclass(frozen=True)
class TrackerParams(Params):
    """Parameters of :class:`Tracker` (``sensing.tracker`` of a scenario)."""

    model: str = param("imm", choices=tuple(_MODELS), doc="motion model of the filter")
    accel_noise: float = param(
        0.5, unit="m^2/s^3", low=0.0, low_open=True, high=1e6, doc="white-acceleration intensity"
    )
    turn_noise: float = param(
        0.05, unit="rad^2/s^3", low=0.0, low_open=True, high=1e3, doc="turn-rate walk intensity"
    )
    switch_rate: float = param(0.2, unit="1/s", low=0.0, high=1e3, doc="IMM model switches")
    gate: float = param(
        0.999, low=0.5, high=1.0, high_open=True, doc="probability of the chi-square gate"
    )
    confirm_hits: int = param(3, low=1, high=64, doc="M of M-of-N confirmation")
    confirm_window: int = param(5, low=1, high=64, doc="N of M-of-N confirmation (scans)")
    coast_scans: float = param(
        5.0, low=0.0, low_open=True, high=1e4, doc="confirmed tracks coast this many revisits"
    )
    max_coast: float | None = param(
        None, unit="s", low=0.0, low_open=True, doc="coasting time before deletion (None: scans)"
    )
    birth_speed_sigma: float = param(
        2.0, unit="m/s", low=0.0, low_open=True, high=1e3, doc="velocity std of a new track"
    )
    birth_turn_sigma: float = param(
        0.5, unit="rad/s", low=0.0, low_open=True, high=100.0, doc="turn-rate std of a new track"
    )
    mover_radius: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="disc radius of a track (None: scenario's)"
    )
    sigma_margin: float = param(
        0.0, low=0.0, high=10.0, doc="radius grown by this many position standard deviations"
    )
    max_tracks: int = param(1000, low=1, high=100_000, doc="tracks kept at most")

    def _check(self) -> None:
        if self.confirm_hits > self.confirm_window:
            from usvplan.errors import ParameterError

            raise ParameterError("confirm_hits: must be <= confirm_window")


class Tracker:
    """Tracks of the movers from sensor reports (see the module docs).

    Parameters
    ----------
    params : TrackerParams
    radius : float
        The movers' declared radius [m] (used unless ``params.mover_radius``).
    revisit : float
        The sensor's revisit time [s] (``max_coast`` is ``coast_scans`` of it).

    Examples
    --------
    >>> from usvplan.sensing.base import Report
    >>> tr = Tracker(TrackerParams(confirm_hits=2, confirm_window=3), radius=0.5, revisit=0.1)
    >>> for k in range(4):  # a mover at 1 m/s along x, seen every 0.1 s
    ...     z = np.array([[0.1 * k, 0.0]])
    ...     tr.step(0.1 * k, Report(0.1 * k, z, np.full((1, 2, 2), 1e-4 * np.eye(2))))
    >>> snap = tr.snapshot()
    >>> len(snap), np.round(snap.positions[0], 2).tolist(), snap.radii.tolist()
    (1, [0.3, 0.0], [0.5])
    """

    def __init__(self, params: TrackerParams, radius: float, revisit: float) -> None:
        self.params = params
        self.models = _MODELS[params.model]
        self.radius = float(params.mover_radius or radius)
        coast = params.coast_scans * revisit if math.isfinite(revisit) else 30.0
        self.max_coast = params.max_coast if params.max_coast is not None else max(coast, 1e-9)
        self.gate2 = {d: float(chi2.ppf(params.gate, d)) for d in (2, 4)}
        self.reset()

    def reset(self) -> None:
        """No tracks, clock at -inf."""
        m = len(self.models)
        self.t = -math.inf
        self.x = np.zeros((0, m, filters.DIM))
        self.p = np.zeros((0, m, filters.DIM, filters.DIM))
        self.mu = np.zeros((0, m))
        self.ident = np.zeros(0, dtype=np.int64)  # the report's identity, -1 for none
        self.track_id = np.zeros(0, dtype=np.int64)
        self.hits = np.zeros(0, dtype=np.int64)  # bit k: updated k scans ago
        self.scans = np.zeros(0, dtype=np.int64)  # scans since birth
        self.confirmed = np.zeros(0, dtype=bool)
        self.last_update = np.zeros(0)
        self._next_id = 0

    def __len__(self) -> int:
        return int(self.x.shape[0])

    # -- the cycle ------------------------------------------------------------------
    def step(self, t: float, report: Report | None) -> None:
        """Predict every track to ``t`` [s]; with a report, associate, update, start new
        tracks, confirm and delete."""
        q = self.params
        if len(self) and t > self.t:
            noise = (q.accel_noise, q.turn_noise, q.switch_rate)
            self.x, self.p, self.mu = filters.imm_predict(
                self.x, self.p, self.mu, t - self.t, self.models, noise
            )
        self.t = max(self.t, float(t))
        if report is None:
            self._prune()
            return
        pairs = self._associate(report)
        rows = np.array([i for i, _ in pairs], dtype=np.int64)
        cols = np.array([j for _, j in pairs], dtype=np.int64)
        if rows.size:
            d = report.dim
            self.x[rows], self.p[rows], self.mu[rows] = filters.imm_update(
                self.x[rows], self.p[rows], self.mu[rows],
                report.values[cols, :d], report.covariances[cols],
            )  # fmt: skip
            self.last_update[rows] = t
        self.hits = self.hits << 1
        self.hits[rows] |= 1
        self.scans += 1
        taken = np.zeros(len(report), dtype=bool)
        taken[cols] = True
        self._birth(report, np.flatnonzero(~taken))
        window = (1 << q.confirm_window) - 1
        made = np.array([bin(h & window).count("1") for h in self.hits.tolist()], dtype=np.int64)
        self.confirmed |= made >= q.confirm_hits
        self._prune(made)

    def _associate(self, report: Report) -> list[tuple[int, int]]:
        """(track, measurement) pairs: by identity, else global nearest neighbour."""
        n, d = len(self), report.dim
        if n == 0 or len(report) == 0:
            return []
        if report.ids is not None:
            where = {int(k): i for i, k in enumerate(self.ident.tolist()) if k >= 0}
            return [(where[int(k)], j) for j, k in enumerate(report.ids) if int(k) in where]
        mean, cov = filters.combine(self.x, self.p, self.mu)
        y = report.values[None, :, :d] - mean[:, None, :d]  # (tracks, meas, d)
        s = cov[:, None, :d, :d] + report.covariances[None, :, :, :]
        maha = (y[..., None, :] @ np.linalg.inv(s) @ y[..., :, None])[..., 0, 0]
        cost = maha + np.linalg.slogdet(s)[1]
        inside = maha <= self.gate2[d]
        cost = np.where(inside, cost, _FAR)
        rows, cols = linear_sum_assignment(cost)
        ok = inside[rows, cols]
        return list(zip(rows[ok].tolist(), cols[ok].tolist(), strict=True))

    def _birth(self, report: Report, which: np.ndarray) -> None:
        """A tentative track at each measurement of ``which``."""
        q = self.params
        which = which[: max(0, q.max_tracks - len(self))]
        k, d, m = len(which), report.dim, len(self.models)
        if k == 0:
            return
        x = np.zeros((k, filters.DIM))
        p = np.zeros((k, filters.DIM, filters.DIM))
        x[:, :d] = report.values[which]
        p[:, :d, :d] = report.covariances[which]
        if d == 2:
            p[:, 2, 2] = p[:, 3, 3] = q.birth_speed_sigma**2
        p[:, 4, 4] = q.birth_turn_sigma**2
        ids = report.ids[which] if report.ids is not None else np.full(k, -1)
        self.x = np.concatenate([self.x, np.repeat(x[:, None], m, axis=1)])
        self.p = np.concatenate([self.p, np.repeat(p[:, None], m, axis=1)])
        self.mu = np.concatenate([self.mu, np.full((k, m), 1.0 / m)])
        self.ident = np.concatenate([self.ident, ids.astype(np.int64)])
        self.track_id = np.concatenate([self.track_id, self._next_id + np.arange(k)])
        self._next_id += k
        self.hits = np.concatenate([self.hits, np.ones(k, dtype=np.int64)])
        self.scans = np.concatenate([self.scans, np.ones(k, dtype=np.int64)])
        self.confirmed = np.concatenate([self.confirmed, ids >= 0])
        self.last_update = np.concatenate([self.last_update, np.full(k, self.t)])

    def _prune(self, made: np.ndarray | None = None) -> None:
        """Delete coasting confirmed tracks and tentative ones that cannot be confirmed."""
        q = self.params
        keep = ~self.confirmed | (self.t - self.last_update <= self.max_coast)
        if made is not None:
            left = np.maximum(q.confirm_window - self.scans, 0)  # scans still to come
            keep &= self.confirmed | (made + left >= q.confirm_hits)
        if keep.all():
            return
        for name in ("x", "p", "mu", "ident", "track_id", "hits", "scans", "confirmed"):
            setattr(self, name, getattr(self, name)[keep])
        self.last_update = self.last_update[keep]

    # -- output ---------------------------------------------------------------------
    def estimates(self, confirmed_only: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Mixture means ``(n, 5)`` and covariances ``(n, 5, 5)`` of the tracks."""
        sel = self.confirmed if confirmed_only else np.ones(len(self), dtype=bool)
        return filters.combine(self.x[sel], self.p[sel], self.mu[sel])

    def snapshot(self) -> ObstacleSnapshot:
        """The confirmed tracks as the controller sees them, at the tracker's time."""
        mean, cov = self.estimates()
        radii = np.full(len(mean), self.radius)
        if self.params.sigma_margin > 0.0 and len(mean):
            largest = np.linalg.eigvalsh(cov[:, :2, :2])[:, -1]
            radii = radii + self.params.sigma_margin * np.sqrt(np.maximum(largest, 0.0))
        t = self.t if math.isfinite(self.t) else 0.0
        ids = self.track_id[self.confirmed].copy()  # the predictors' histories follow them
        return ObstacleSnapshot(mean[:, :2].copy(), mean[:, 2:4].copy(), radii, t=t, ids=ids)
