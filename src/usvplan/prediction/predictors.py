"""Predictors of the moving obstacles over the DWA's horizon (parts, chosen by name).

A predictor turns what the controller is told at one instant (an
:class:`~usvplan.snapshot.ObstacleSnapshot`: positions and velocities) plus what
it has seen before (the short history it keeps through :meth:`Predictor.observe`)
into predicted centre positions ``(K + 1, m, 2)`` [m] at ``k dt``, ``k = 0..K``.
The rollout kernel checks every sample against these positions step by step, so
any predictor fits the same kernel.

* ``constant_velocity`` — each disc keeps its present velocity (the paper's DWA);
* ``constant_turn`` — each disc keeps its present speed and the turn rate of its
  velocity over the recent track (the heading change of the observed velocity over
  at most ``window`` seconds): exact for a disc on a circle, which a constant
  velocity leaves within a second;
* ``track_memory`` — each disc's own recorded track, replayed from where the disc
  comes round to it again (a ferry or a patrol boat repeating its route), constant
  turn until it has done a lap or when it leaves its route.

The uncertainty of a prediction grows with time; the DWA inflates the predicted
disc by ``prediction_growth * t`` (:class:`~usvplan.control.dwa.DWAParams`), for
every predictor alike.
"""

from __future__ import annotations

import dataclasses
from collections import deque

import numpy as np

from usvplan.params import Params, param
from usvplan.registry import Component, Registry
from usvplan.snapshot import ObstacleSnapshot

__all__ = [
    "PREDICTORS",
    "ConstantTurn",
    "ConstantVelocity",
    "Predictor",
    "constant_turn_track",
]


class Predictor(Component):
    """Base class: :meth:`observe` every snapshot, :meth:`predict` the horizon."""

    def reset(self) -> None:
        """Forget the history (a new run)."""

    def observe(self, snapshot: ObstacleSnapshot) -> None:
        """Record one snapshot (default: nothing is kept)."""

    def predict(self, snapshot: ObstacleSnapshot, dt: float, n_steps: int) -> np.ndarray:
        """Centre positions ``(n_steps + 1, m, 2)`` [m] at ``k dt`` [s] from the snapshot."""
        raise NotImplementedError

    def error_bound(self, ages: np.ndarray) -> np.ndarray | None:
        """How far [m] each disc of the last :meth:`predict` may be from its predicted
        centre at prediction ages ``ages`` (K,) [s]: ``(m, K)``, NaN for a disc whose
        prediction the predictor vouches nothing for; None: it vouches for none (the
        consumer's own growth applies: ``SIPPParams.growth``, ``prediction_growth``)."""
        return None


class ConstantVelocity(Predictor):
    """Every disc keeps its present velocity.

    >>> snap = ObstacleSnapshot(np.zeros((1, 2)), np.array([[1.0, 0.0]]), np.ones(1))
    >>> ConstantVelocity().predict(snap, 0.5, 2)[:, 0, 0].tolist()
    [0.0, 0.5, 1.0]
    """

    name = "constant_velocity"

    def predict(self, snapshot: ObstacleSnapshot, dt: float, n_steps: int) -> np.ndarray:
        return snapshot.predict(n_steps * dt, dt)


def constant_turn_track(
    positions: np.ndarray, velocities: np.ndarray, turn_rates: np.ndarray, times: np.ndarray
) -> np.ndarray:
    """Positions ``(T, m, 2)`` [m] at ``times`` (T,) [s] of discs that keep their speed and
    turn at ``turn_rates`` (m,) [rad/s] (counter-clockwise positive) from ``positions``
    (m, 2) [m] with ``velocities`` (m, 2) [m/s]: arcs of circles (straight where 0).

    >>> import math
    >>> p = constant_turn_track(np.zeros((1, 2)), np.array([[1.0, 0.0]]),
    ...                         np.array([math.pi / 2]), np.array([1.0]))
    >>> np.round(p[0, 0] * math.pi / 2, 6).tolist()  # a quarter circle of radius 2 / pi
    [1.0, 1.0]
    """
    t = np.asarray(times, dtype=np.float64)[:, None]
    w = np.asarray(turn_rates, dtype=np.float64)[None, :]
    return _arc(positions[None, :, :], velocities[None, :, :], w, t)


def _ids_of(snapshot: ObstacleSnapshot) -> np.ndarray | None:
    return None if snapshot.ids is None else np.asarray(snapshot.ids, dtype=np.int64)


def _same_movers(ids: np.ndarray | None, vel: np.ndarray, snapshot: ObstacleSnapshot) -> bool:
    """Whether a history entry (its ``ids`` and rows) can be matched to ``snapshot``'s
    rows: both carry identities, or neither does and the number of rows is the same."""
    if (ids is None) != (snapshot.ids is None):
        return False
    return ids is not None or len(vel) == len(snapshot)


def _rows_in(old: np.ndarray | None, new: np.ndarray | None, m: int) -> np.ndarray:
    """For each of the ``m`` present rows, its row among ``old`` (-1: not there); without
    identities the rows are the same."""
    if old is None or new is None:
        return np.arange(m)
    if len(old) == 0:
        return np.full(m, -1)
    order = np.argsort(old, kind="stable")
    at = np.minimum(np.searchsorted(old[order], new), len(old) - 1)
    return np.where(old[order][at] == new, order[at], -1)


def _arc(p: np.ndarray, v: np.ndarray, w: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Position [m] after ``t`` [s] (negative: before) of a disc at ``p`` (..., 2) [m] with
    velocity ``v`` (..., 2) [m/s] turning at ``w`` [rad/s]; ``w`` and ``t`` broadcast
    against ``p[..., 0]``."""
    wt = w * t
    small = np.abs(wt) < 1e-6
    w_safe = np.where(small, 1.0, w)
    # integral of the rotated velocity: sin(wt)/w and (1 - cos(wt))/w, series near 0
    s = np.where(small, t * (1.0 - wt * wt / 6.0), np.sin(wt) / w_safe)
    c = np.where(small, t * (0.5 * wt - wt**3 / 24.0), (1.0 - np.cos(wt)) / w_safe)
    vx, vy = v[..., 0], v[..., 1]
    return p + np.stack([s * vx - c * vy, c * vx + s * vy], axis=-1)


class ConstantTurn(Predictor):
    """Every disc keeps its speed and the turn rate of its recent track.

    The turn rate is the heading change of the disc's observed velocity between the
    oldest snapshot within ``window`` seconds and the present one, divided by the
    time between them (0 with no such snapshot, a changed number of discs, or a disc
    slower than ``min_speed``).

    >>> import math
    >>> pred = ConstantTurn()
    >>> for t in (0.0, 0.5):  # a disc on the unit circle at 1 rad/s
    ...     pos = np.array([[math.cos(t), math.sin(t)]])
    ...     vel = np.array([[-math.sin(t), math.cos(t)]])
    ...     snap = ObstacleSnapshot(pos, vel, np.ones(1), t=t)
    ...     pred.observe(snap)
    >>> p = pred.predict(snap, 0.5, 2)[-1, 0]  # at t = 1.5
    >>> np.allclose(p, [math.cos(1.5), math.sin(1.5)])
    True
    """

    name = "constant_turn"

    @dataclasses.dataclass(frozen=True)
    class Params(Params):
        window: float = param(
            1.0, unit="s", low=0.0, low_open=True, high=60.0, doc="track used for the turn rate"
        )
        min_speed: float = param(
            0.05, unit="m/s", low=0.0, doc="slower discs are predicted without a turn"
        )
        max_turn_rate: float = param(
            2.0, unit="rad/s", low=0.0, doc="estimated turn rates are clipped to this"
        )

    def __init__(self, params: Params | None = None) -> None:
        super().__init__(params)
        # (t [s], ids (m,) or None, velocities (m, 2)); bounded: one entry per control
        # step over the window
        self._history: deque[tuple[float, np.ndarray | None, np.ndarray]] = deque()

    def reset(self) -> None:
        self._history.clear()

    def observe(self, snapshot: ObstacleSnapshot) -> None:
        vel = np.array(snapshot.velocities, dtype=np.float64).reshape(-1, 2)
        h = self._history
        if h and (snapshot.t <= h[-1][0] or not _same_movers(h[-1][1], h[-1][2], snapshot)):
            h.clear()  # time went back, or other discs without identities: a new track
        h.append((float(snapshot.t), _ids_of(snapshot), vel))
        while len(h) > 2 and h[-1][0] - h[1][0] >= self.params.window:
            h.popleft()

    def turn_rates(self, snapshot: ObstacleSnapshot) -> np.ndarray:
        """Estimated turn rate [rad/s] of every disc of ``snapshot`` (m,): 0 for a disc
        the window's oldest snapshot does not hold (a new track)."""
        m = len(snapshot)
        vel = np.asarray(snapshot.velocities, dtype=np.float64).reshape(m, 2)
        h = self._history
        if not h or snapshot.t - h[0][0] <= 1e-9 or not _same_movers(h[0][1], h[0][2], snapshot):
            return np.zeros(m)
        t0, ids0, v0 = h[0]
        rows = _rows_in(ids0, _ids_of(snapshot), m)
        v0 = v0[np.maximum(rows, 0)] if len(v0) else np.zeros((m, 2))
        v0 = np.where((rows >= 0)[:, None], v0, 0.0)  # a new track: slow, so no turn
        turn = np.arctan2(
            v0[:, 0] * vel[:, 1] - v0[:, 1] * vel[:, 0], (v0 * vel).sum(axis=1)
        )  # signed angle from v0 to vel, in (-pi, pi]
        rate = turn / (snapshot.t - t0)
        p = self.params
        slow = (np.hypot(vel[:, 0], vel[:, 1]) < p.min_speed) | (
            np.hypot(v0[:, 0], v0[:, 1]) < p.min_speed
        )
        return np.clip(np.where(slow, 0.0, rate), -p.max_turn_rate, p.max_turn_rate)

    def predict(self, snapshot: ObstacleSnapshot, dt: float, n_steps: int) -> np.ndarray:
        m = len(snapshot)
        pos = np.asarray(snapshot.positions, dtype=np.float64).reshape(m, 2)
        vel = np.asarray(snapshot.velocities, dtype=np.float64).reshape(m, 2)
        times = dt * np.arange(n_steps + 1)
        return constant_turn_track(pos, vel, self.turn_rates(snapshot), times)


PREDICTORS = Registry(
    "predictor",
    {
        "constant_velocity": "usvplan.prediction.predictors:ConstantVelocity",
        "constant_turn": "usvplan.prediction.predictors:ConstantTurn",
        "track_memory": "usvplan.prediction.memory:TrackMemory",
    },
)
