"""The ``track_memory`` predictor: each mover's own observed laps, replayed.

A ferry, a patrol boat or a survey vessel repeats its route; once a mover has come
round to where it was before, the record of its last lap predicts it far better than
any turn held for seconds (docs/simulation.md, *Predictors*). Before its first lap,
and when it leaves its route, a mover is predicted by constant turn.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from usvplan.params import param
from usvplan.prediction.predictors import ConstantTurn, Predictor, _arc
from usvplan.snapshot import ObstacleSnapshot

__all__ = ["TrackMemory"]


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
    (else every disc falls back). With identities (``snapshot.ids``: a tracker's
    tracks, which come and go) each identity has its own column of the record (NaN
    while it is not seen; a gap in the lap means no replay); without them a changed
    number of discs starts a new record.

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
        # tuned on the first 20 arenas of seed 0 (0.1 m and 0.05 m/s: 13 of 20 reached;
        # these: 15), checked on seed 1 (10 -> 13 of 20): docs/performance.md
        replay_error: float = param(
            0.05, unit="m", low=0.0, high=100.0, doc="a replayed disc's error bound at once"
        )
        replay_growth: float = param(
            0.02, unit="m/s", low=0.0, high=10.0, doc="and its growth with the replay's age"
        )
        max_discs: int = param(
            512, low=1, high=100_000, doc="identities recorded (then a new record)"
        )

    def __init__(self, params: Params | None = None) -> None:
        super().__init__(params)
        p = self.params
        keys = [f.name for f in dataclasses.fields(ConstantTurn.Params)]
        self._fallback = ConstantTurn(ConstantTurn.Params(**{k: getattr(p, k) for k in keys}))
        self.reset()

    def reset(self) -> None:
        self._fallback.reset()
        self._replayed = np.zeros(0, dtype=bool)  # discs the last predict replayed
        self._n = 0  # samples recorded, in the first _n rows of the buffers
        self._t = np.zeros(0)
        self._p = np.zeros((0, 0, 2))  # (samples, columns, 2); NaN: not seen then
        self._v = np.zeros((0, 0, 2))
        self._column: dict[int, int] | None = None  # identity -> column (None: rows)

    def record(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The recorded times (n,) [s], positions and velocities (n, columns, 2) [m, m/s]."""
        n = self._n
        return self._t[:n], self._p[:n], self._v[:n]

    def _columns(self, snapshot: ObstacleSnapshot, add: bool) -> np.ndarray:
        """The record's column of each row of ``snapshot`` (-1: none), new identities
        given new columns when ``add`` (:meth:`observe`, which has started a new record
        if the snapshot's discs without identities are not the record's)."""
        m = len(snapshot)
        if snapshot.ids is None:
            same = add or (self._column is None and self._p.shape[1] == m)
            return np.arange(m) if same else np.full(m, -1)
        cols = self._column if self._column is not None else {}
        out = np.empty(m, dtype=np.int64)
        for r, key in enumerate(np.asarray(snapshot.ids, dtype=np.int64).tolist()):
            if key not in cols and add:
                cols[key] = len(cols)
            out[r] = cols.get(key, -1)
        if add:
            self._column = cols
        return out

    def observe(self, snapshot: ObstacleSnapshot) -> None:
        self._fallback.observe(snapshot)
        m = len(snapshot)
        pos = np.asarray(snapshot.positions, dtype=np.float64).reshape(m, 2)
        vel = np.asarray(snapshot.velocities, dtype=np.float64).reshape(m, 2)
        t, n = float(snapshot.t), self._n
        keyed = snapshot.ids is not None
        if n and (
            t < self._t[n - 1]
            or keyed != (self._column is not None)
            or (not keyed and self._p.shape[1] != m)
            or (keyed and len(self._column) + m > self.params.max_discs)
        ):
            self.reset()  # time went back, or other discs: a new record
            self._fallback.observe(snapshot)
            n = 0
        cols = self._columns(snapshot, add=True)
        width = int(cols.max(initial=-1)) + 1
        if width > self._p.shape[1]:  # new identities (or a new record): unseen until now
            more = np.full((len(self._t), width - self._p.shape[1], 2), np.nan)
            self._p = np.concatenate([self._p, more], axis=1)
            self._v = np.concatenate([self._v, more.copy()], axis=1)
        if n and t == self._t[n - 1]:
            n -= 1  # the same instant seen again: the newer view replaces it
        elif n == self.params.max_samples:
            for buf in (self._t, self._p, self._v):
                buf[:-1] = buf[1:]  # full: drop the oldest
            n -= 1
        elif n == len(self._t):  # grow by doubling, up to the cap
            size = min(self.params.max_samples, max(64, 2 * n))
            w = self._p.shape[1]
            self._t = np.concatenate([self._t[:n], np.zeros(size - n)])
            self._p = np.concatenate([self._p[:n], np.full((size - n, w, 2), np.nan)])
            self._v = np.concatenate([self._v[:n], np.full((size - n, w, 2), np.nan)])
        self._t[n] = t
        self._p[n], self._v[n] = np.nan, np.nan  # whoever is not seen now
        self._p[n, cols], self._v[n, cols] = pos, vel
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
        return self._match(snapshot, self._columns(snapshot, add=False))

    def _match(
        self, snapshot: ObstacleSnapshot, cols: np.ndarray
    ) -> list[tuple[float, float] | None]:
        m, n = len(snapshot), self._n
        t, p, v = self.record()
        if n < 3 or snapshot.t != t[-1] or (snapshot.ids is None and (cols < 0).any()):
            return [None] * m
        p, v = p[:, np.maximum(cols, 0)], v[:, np.maximum(cols, 0)]  # the snapshot's discs
        q = self.params
        with np.errstate(invalid="ignore"):  # NaN: a track not seen then, never near
            d = np.hypot(*np.moveaxis(p[:-1] - p[-1], -1, 0))  # (n - 1, m) to the present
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
            if cols[i] < 0 or hits.size == 0:
                out.append(None)
                continue
            # the latest pass near the present point, at its nearest sample; the lap
            # since then recorded whole (a track unseen for a while is not replayed; from
            # one sample before the search's lower end, which its finite difference reads)
            gaps = np.flatnonzero(np.diff(hits) > 1)
            run = hits[gaps[-1] + 1 :] if gaps.size else hits
            if not np.isfinite(p[max(run[0] - 2, 0) :, i]).all():
                out.append(None)
                continue
            phase = float(t[run[np.argmin(d[run, i])]])
            lo, hi = float(t[max(run[0] - 1, 0)]), float(t[far[-1]])
            for _ in range(8):  # Gauss-Newton onto the foot of the present point
                e = 1e-6
                c, c1, c2 = self._curve(cols[i], np.array([phase, phase - e, phase + e]))
                tangent = (c2 - c1) / (2.0 * e)
                step = float((p[-1, i] - c) @ tangent / max(tangent @ tangent, 1e-300))
                phase = min(max(phase + step, lo), hi)
            c = self._curve(cols[i], np.array([phase]))[0]
            k = min(int(np.searchsorted(t, phase, side="right")) - 1, n - 2)
            lam = (phase - t[k]) / (t[k + 1] - t[k])
            then = (1.0 - lam) * speed[k, i] + lam * speed[k + 1, i]
            # (not `>=`: NaN, a step into a sample the track was unseen at, is no match)
            if not (np.hypot(*(c - p[-1, i])) < q.match_distance and then >= q.min_speed):
                out.append(None)
                continue
            out.append((phase, float(speed[-1, i] / then)))
        return out

    def predict(self, snapshot: ObstacleSnapshot, dt: float, n_steps: int) -> np.ndarray:
        track = self._fallback.predict(snapshot, dt, n_steps)
        ahead = dt * np.arange(n_steps + 1)
        cols = self._columns(snapshot, add=False)
        hits = self._match(snapshot, cols)
        self._replayed = np.array([hit is not None for hit in hits], dtype=bool)
        for i, hit in enumerate(hits):
            if hit is not None:
                phase, ratio = hit
                lap = float(snapshot.t) - phase  # record time of the last lap
                replay = self._curve(cols[i], phase + np.mod(ahead * ratio, lap))
                # shifted onto the present position (row 0 is where the disc is)
                track[:, i] = replay + (track[0, i] - replay[0])
        return track

    def error_bound(self, ages: np.ndarray) -> np.ndarray | None:
        """``replay_error + replay_growth * age`` for the discs the last :meth:`predict`
        replayed, NaN for those it predicted by constant turn (a loop seen once repeats
        to within a lap's drift; a turn held for seconds does not)."""
        replayed = self._replayed
        if not replayed.any():
            return None
        q = self.params
        bound = q.replay_error + q.replay_growth * np.asarray(ages, dtype=np.float64)
        return np.where(replayed[:, None], bound[None, :], np.nan)
