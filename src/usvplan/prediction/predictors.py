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
import math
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
    "TrackMemory",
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

    >>> p = constant_turn_track(np.zeros((1, 2)), np.array([[1.0, 0.0]]),
    ...                         np.array([math.pi / 2]), np.array([1.0]))
    >>> np.round(p[0, 0] * math.pi / 2, 6).tolist()  # a quarter circle of radius 2 / pi
    [1.0, 1.0]
    """
    t = np.asarray(times, dtype=np.float64)[:, None]
    w = np.asarray(turn_rates, dtype=np.float64)[None, :]
    return _arc(positions[None, :, :], velocities[None, :, :], w, t)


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
        # (t [s], velocities (m, 2)); bounded: one entry per control step over the window
        self._history: deque[tuple[float, np.ndarray]] = deque()

    def reset(self) -> None:
        self._history.clear()

    def observe(self, snapshot: ObstacleSnapshot) -> None:
        vel = np.array(snapshot.velocities, dtype=np.float64).reshape(-1, 2)
        h = self._history
        if h and (h[-1][1].shape != vel.shape or snapshot.t <= h[-1][0]):
            h.clear()  # other discs, or time went back: a new track
        h.append((float(snapshot.t), vel))
        while len(h) > 2 and h[-1][0] - h[1][0] >= self.params.window:
            h.popleft()

    def turn_rates(self, snapshot: ObstacleSnapshot) -> np.ndarray:
        """Estimated turn rate [rad/s] of every disc of ``snapshot`` (m,)."""
        m = len(snapshot)
        vel = np.asarray(snapshot.velocities, dtype=np.float64).reshape(m, 2)
        h = self._history
        if not h or h[0][1].shape != vel.shape or snapshot.t - h[0][0] <= 1e-9:
            return np.zeros(m)
        t0, v0 = h[0]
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


class TrackMemory(Predictor):
    """Replays each disc's own recorded track once it comes round again; constant turn else.

    Every observed snapshot is recorded (times, positions, velocities; at most
    ``max_samples``, the oldest dropped: a lap longer than the memory is never
    replayed). At :meth:`predict` each disc is matched afresh against its record: a
    point of the record (between samples, on the arcs of constant turn that join them)
    within ``match_distance`` of the disc, at a heading within ``match_heading`` and a
    speed within the relative ``match_speed`` of the disc's, and from which the disc
    has since gone farther than ``leave_distance`` (it left and came back: a lap). A
    matched disc is predicted by replaying its record from that point, time-shifted
    and at the ratio of its present speed to the recorded one, the last lap repeated
    as often as the horizon needs. An unmatched disc (no lap yet, or it left its
    recorded route by more than the thresholds) is predicted by
    :class:`ConstantTurn` with the same ``window``, ``min_speed`` and
    ``max_turn_rate``. The snapshot predicted from must be the last one observed
    (else every disc falls back).

    >>> pred = TrackMemory()
    >>> for k in range(80):  # a disc on the unit circle at 1 rad/s, seen every 0.1 s
    ...     t = 0.1 * k
    ...     pos = np.array([[math.cos(t), math.sin(t)]])
    ...     vel = np.array([[-math.sin(t), math.cos(t)]])
    ...     snap = ObstacleSnapshot(pos, vel, np.ones(1), t=t)
    ...     pred.observe(snap)
    >>> p = pred.predict(snap, 0.25, 40)[-1, 0]  # 10 s ahead, more than a lap
    >>> bool(np.allclose(p, [math.cos(17.9), math.sin(17.9)], atol=1e-9))
    True
    """

    name = "track_memory"

    @dataclasses.dataclass(frozen=True)
    class Params(ConstantTurn.Params):
        max_samples: int = param(
            3000, low=3, high=100_000, doc="snapshots recorded (the oldest dropped)"
        )
        match_distance: float = param(
            0.3, unit="m", low=0.0, low_open=True, doc="a disc this near its record may replay it"
        )
        match_heading: float = param(
            0.35, unit="rad", low=0.0, high=math.pi, doc="largest heading difference of a match"
        )
        match_speed: float = param(
            0.2, low=0.0, high=1.0, doc="largest relative speed difference of a match"
        )
        leave_distance: float = param(
            1.0, unit="m", low=0.0, low_open=True, doc="how far a disc goes off a point in a lap"
        )

    def __init__(self, params: Params | None = None) -> None:
        super().__init__(params)
        p = self.params
        keys = [f.name for f in dataclasses.fields(ConstantTurn.Params)]
        self._fallback = ConstantTurn(ConstantTurn.Params(**{k: getattr(p, k) for k in keys}))
        self.reset()

    def reset(self) -> None:
        self._fallback.reset()
        self._n = 0  # samples recorded, in the first _n rows of the buffers
        self._t = np.zeros(0)
        self._p = np.zeros((0, 0, 2))
        self._v = np.zeros((0, 0, 2))

    def record(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The recorded times (n,) [s], positions and velocities (n, m, 2) [m, m/s]."""
        n = self._n
        return self._t[:n], self._p[:n], self._v[:n]

    def observe(self, snapshot: ObstacleSnapshot) -> None:
        self._fallback.observe(snapshot)
        m = len(snapshot)
        pos = np.asarray(snapshot.positions, dtype=np.float64).reshape(m, 2)
        vel = np.asarray(snapshot.velocities, dtype=np.float64).reshape(m, 2)
        t, n = float(snapshot.t), self._n
        if n and (self._p.shape[1] != m or t < self._t[n - 1]):
            self.reset()  # other discs, or time went back: a new record
            self._fallback.observe(snapshot)
            n = 0
        if n and t == self._t[n - 1]:
            n -= 1  # the same instant seen again: the newer view replaces it
        elif n == self.params.max_samples:
            for buf in (self._t, self._p, self._v):
                buf[:-1] = buf[1:]  # full: drop the oldest
            n -= 1
        elif n == len(self._t):  # grow by doubling, up to the cap
            size = min(self.params.max_samples, max(64, 2 * n))
            self._t = np.concatenate([self._t[:n], np.zeros(size - n)])
            self._p = np.concatenate([self._p[:n].reshape(n, m, 2), np.zeros((size - n, m, 2))])
            self._v = np.concatenate([self._v[:n].reshape(n, m, 2), np.zeros((size - n, m, 2))])
        self._t[n], self._p[n], self._v[n] = t, pos, vel
        self._n = n + 1

    def _curve(self, i: int, phase: np.ndarray) -> np.ndarray:
        """Disc ``i``'s recorded position [m] at record times ``phase`` [s]: between two
        samples, the blend of the constant-turn arcs from either end (exact on a circle
        or a line, through every sample)."""
        t, p, v = self.record()
        j = np.clip(np.searchsorted(t, phase, side="right") - 1, 0, len(t) - 2)
        v0, v1 = v[j, i], v[j + 1, i]
        h = t[j + 1] - t[j]
        turn = np.arctan2(v0[..., 0] * v1[..., 1] - v0[..., 1] * v1[..., 0], (v0 * v1).sum(-1))
        slow = np.minimum(np.hypot(*v0.T), np.hypot(*v1.T)) < self.params.min_speed
        w = np.where(slow, 0.0, turn / h)
        u = phase - t[j]
        lam = (u / h)[..., None]
        return (1.0 - lam) * _arc(p[j, i], v0, w, u) + lam * _arc(p[j + 1, i], v1, w, u - h)

    def match(self, snapshot: ObstacleSnapshot) -> list[tuple[float, float] | None]:
        """Per disc, the matched record time [s] and the speed ratio, or None."""
        m, n = len(snapshot), self._n
        t, p, v = self.record()
        if n < 3 or p.shape[1] != m or snapshot.t != t[-1]:
            return [None] * m
        q = self.params
        d = np.hypot(*np.moveaxis(p[:-1] - p[-1], -1, 0))  # (n - 1, m) to the present point
        speed = np.hypot(*np.moveaxis(v, -1, 0))  # (n, m)
        cos = (v[:-1] * v[-1]).sum(-1) / np.maximum(speed[:-1] * speed[-1], 1e-300)
        near = (
            (d < q.match_distance)
            & (cos >= math.cos(q.match_heading))
            & (np.abs(speed[-1] - speed[:-1]) <= q.match_speed * speed[:-1])
            & (speed[-1] >= q.min_speed)
        )
        out: list[tuple[float, float] | None] = []
        for i in range(m):
            far = np.flatnonzero(d[:, i] > q.leave_distance)
            hits = np.flatnonzero(near[: far[-1], i]) if far.size else far
            if hits.size == 0:
                out.append(None)
                continue
            # the latest pass near the present point, at its nearest sample
            gaps = np.flatnonzero(np.diff(hits) > 1)
            run = hits[gaps[-1] + 1 :] if gaps.size else hits
            phase = float(t[run[np.argmin(d[run, i])]])
            lo, hi = float(t[0]), float(t[far[-1]])
            for _ in range(8):  # Gauss-Newton onto the foot of the present point
                e = 1e-6
                c, c1, c2 = self._curve(i, np.array([phase, phase - e, phase + e]))
                tangent = (c2 - c1) / (2.0 * e)
                step = float((p[-1, i] - c) @ tangent / max(tangent @ tangent, 1e-300))
                phase = min(max(phase + step, lo), hi)
            c = self._curve(i, np.array([phase]))[0]
            k = min(int(np.searchsorted(t, phase, side="right")) - 1, n - 2)
            lam = (phase - t[k]) / (t[k + 1] - t[k])
            then = (1.0 - lam) * speed[k, i] + lam * speed[k + 1, i]
            if np.hypot(*(c - p[-1, i])) >= q.match_distance or then < q.min_speed:
                out.append(None)
                continue
            out.append((phase, float(speed[-1, i] / then)))
        return out

    def predict(self, snapshot: ObstacleSnapshot, dt: float, n_steps: int) -> np.ndarray:
        track = self._fallback.predict(snapshot, dt, n_steps)
        ahead = dt * np.arange(n_steps + 1)
        for i, hit in enumerate(self.match(snapshot)):
            if hit is not None:
                phase, ratio = hit
                lap = float(snapshot.t) - phase  # record time of the last lap
                replay = self._curve(i, phase + np.mod(ahead * ratio, lap))
                # shifted onto the present position (row 0 is where the disc is)
                track[:, i] = replay + (track[0, i] - replay[0])
        return track


PREDICTORS = Registry(
    "predictor",
    {
        "constant_velocity": "usvplan.prediction.predictors:ConstantVelocity",
        "constant_turn": "usvplan.prediction.predictors:ConstantTurn",
        "track_memory": "usvplan.prediction.predictors:TrackMemory",
    },
)
