"""The sensor models of :data:`usvplan.sensing.SENSORS`: perfect, detections, AIS.

* ``perfect`` — every mover's exact position and velocity, with its identity, at
  every control step: what the simulator handed the controller before sensing was a
  part (the simulator then bypasses the tracker, so old results stay exactly).
* ``detections`` — a radar, lidar or camera: noisy positions only, no identities,
  at ``rate`` scans per second, within ``max_range`` and the ``field_of_view``, not
  through the map nor through a nearer disc; each visible mover is detected with
  probability ``p_detect``, and ``clutter`` false alarms a scan (Poisson) fall
  uniformly in the sensor's view.
* ``ais`` — Automatic Identification System reports: position, speed and course over
  ground with the vessel's identity, each mover on its own clock at the class A
  reporting interval for its speed (ITU-R M.1371, table 1), with noise and lost
  reports.

A scan is taken at the first control instant at or after it is due, so a rate above
the control rate is the control rate.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from usvplan.params import Params, param
from usvplan.sensing.base import Report, Sensor, Truth
from usvplan.sensing.visibility import blocked_by_discs, blocked_by_map, in_view

__all__ = ["AIS", "Detections", "Perfect", "ais_interval"]

_KNOT = 1852.0 / 3600.0  # one knot [m/s]


class Perfect(Sensor):
    """Exact positions and velocities of every mover, with identities, at every step.

    >>> truth = Truth(0.0, np.zeros(2), 0.0, np.array([[1.0, 2.0]]),
    ...               np.array([[0.5, 0.0]]), np.array([0.5]))
    >>> r = Perfect().scan(truth)
    >>> r.values.tolist(), r.ids.tolist()
    ([[1.0, 2.0, 0.5, 0.0]], [0])
    """

    name = "perfect"

    def scan(self, truth: Truth) -> Report:
        n = len(truth.positions)
        values = np.hstack([truth.positions, truth.velocities]).reshape(n, 4)
        cov = np.broadcast_to(1e-12 * np.eye(4), (n, 4, 4)).copy()  # exact, kept invertible
        return Report(float(truth.t), values, cov, np.arange(n))

    def revisit(self) -> float:
        return 0.0


class Detections(Sensor):
    """Noisy unlabelled positions of the movers in view (see the module docs).

    >>> s = Detections(Detections.Params(sigma=0.0, clutter=0.0))
    >>> s.reset(np.random.default_rng(0))
    >>> truth = Truth(0.0, np.zeros(2), 0.0, np.array([[3.0, 0.0], [20.0, 0.0]]),
    ...               np.zeros((2, 2)), np.array([0.5, 0.5]))
    >>> s.scan(truth).values.tolist()  # the second mover is out of range
    [[3.0, 0.0]]
    """

    name = "detections"

    @dataclasses.dataclass(frozen=True)
    class Params(Params):
        sigma: float = param(0.1, unit="m", low=0.0, high=1e6, doc="position noise (std)")
        rate: float = param(10.0, unit="Hz", low=0.0, low_open=True, high=1e3, doc="scans")
        max_range: float = param(10.0, unit="m", low=0.0, low_open=True, doc="detection range")
        field_of_view: float = param(
            2.0 * math.pi, unit="rad", low=0.0, low_open=True, high=2.0 * math.pi,
            doc="angular width of the view, centred on the heading",
        )  # fmt: skip
        p_detect: float = param(0.95, low=0.0, high=1.0, doc="probability of detection")
        clutter: float = param(
            0.5, low=0.0, high=1000.0, doc="mean number of false alarms per scan (Poisson)"
        )
        occlusion: bool = param(True, doc="the map and nearer discs hide a mover")

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self._next = -math.inf

    def revisit(self) -> float:
        return 1.0 / self.params.rate

    def scan(self, truth: Truth) -> Report | None:
        p = self.params
        if truth.t < self._next - 1e-9:
            return None
        self._next += 1.0 / p.rate
        if self._next <= truth.t + 1e-9:  # the first scan, or one the control rate missed
            self._next = truth.t + 1.0 / p.rate
        own = np.asarray(truth.own, dtype=float)
        seen = in_view(own, truth.heading, truth.positions, p.max_range, p.field_of_view)
        if p.occlusion and seen.any():
            if truth.grid is not None:
                seen[seen] &= ~blocked_by_map(truth.grid, own, truth.positions[seen])
            seen &= ~blocked_by_discs(own, truth.positions, truth.radii)
        seen &= self.rng.random(len(seen)) < p.p_detect
        hits = truth.positions[seen] + self.rng.normal(0.0, p.sigma, size=(int(seen.sum()), 2))
        values = np.vstack([hits, self._clutter(truth, own)])
        values = values[self.rng.permutation(len(values))]  # the order tells nothing
        var = max(p.sigma, 1e-6) ** 2  # a noiseless sensor stays invertible for the filter
        cov = np.broadcast_to(var * np.eye(2), (len(values), 2, 2)).copy()
        return Report(float(truth.t), values, cov)

    def _clutter(self, truth: Truth, own: np.ndarray) -> np.ndarray:
        """False alarms, uniform over the sector in view (and inside the map)."""
        p = self.params
        n = int(self.rng.poisson(p.clutter)) if p.clutter > 0.0 else 0
        r = p.max_range * np.sqrt(self.rng.random(n))
        a = truth.heading + p.field_of_view * (self.rng.random(n) - 0.5)
        pts = own + np.column_stack([r * np.cos(a), r * np.sin(a)])
        if truth.grid is not None and n:
            pts = pts[truth.grid.in_bounds(truth.grid.world_to_cell(pts))]
        return pts.reshape(-1, 2)


def ais_interval(speed: np.ndarray, changing_course: np.ndarray) -> np.ndarray:
    """Class A reporting interval [s] of ships under way, ITU-R M.1371 table 1.

    ``speed`` [m/s] over ground; ``changing_course`` whether each ship is turning.
    0-14 kn: 10 s (3 1/3 s changing course); 14-23 kn: 6 s (2 s); above 23 kn: 2 s.
    (Ships at anchor or moored, 3 min, need the navigational status, which the
    scenario does not give: every mover counts as under way.)

    >>> ais_interval(np.array([1.0, 1.0, 9.0, 13.0]), np.array([False, True, False, True]))
    array([10.        ,  3.33333333,  6.        ,  2.        ])
    """
    kn = np.asarray(speed, dtype=float) / _KNOT
    turn = np.asarray(changing_course, dtype=bool)
    slow = np.where(turn, 10.0 / 3.0, 10.0)
    mid = np.where(turn, 2.0, 6.0)
    return np.where(kn <= 14.0, slow, np.where(kn <= 23.0, mid, 2.0))


class AIS(Sensor):
    """AIS reports of the movers: position, SOG and COG, with identities.

    Each mover reports on its own clock (a first report at a random phase of its
    interval, then every :func:`ais_interval` for its present speed and whether it
    is changing course, i.e. turning faster than ``turn_threshold``); a report is
    lost with probability ``p_loss``; within ``max_range`` only. Position noise
    ``sigma`` [m]; speed noise ``sog_sigma`` [m/s] and course noise ``cog_sigma``
    [rad], turned into a velocity ``[vx, vy]`` whose covariance the report carries.

    >>> s = AIS(AIS.Params(p_loss=0.0))
    >>> s.reset(np.random.default_rng(0))
    >>> truth = lambda t: Truth(t, np.zeros(2), 0.0, np.array([[t, 0.0]]),
    ...                         np.array([[1.0, 0.0]]), np.array([0.5]))
    >>> times = [t / 10 for t in range(350) if s.scan(truth(t / 10)) is not None]
    >>> [round(b - a, 1) for a, b in zip(times, times[1:])]
    [10.0, 10.0]
    """

    name = "ais"

    @dataclasses.dataclass(frozen=True)
    class Params(Params):
        sigma: float = param(0.1, unit="m", low=0.0, high=1e6, doc="position noise (std)")
        sog_sigma: float = param(0.05, unit="m/s", low=0.0, high=1e3, doc="speed noise (std)")
        cog_sigma: float = param(0.02, unit="rad", low=0.0, high=math.pi, doc="course noise")
        p_loss: float = param(0.1, low=0.0, high=1.0, doc="probability a report is lost")
        max_range: float = param(math.inf, unit="m", low=0.0, low_open=True, doc="VHF range")
        turn_threshold: float = param(
            0.035, unit="rad/s", low=0.0, doc="turning faster is 'changing course' (2 deg/s)"
        )

    def reset(self, rng: np.random.Generator) -> None:
        super().reset(rng)
        self._next: np.ndarray | None = None
        self._last_vel: np.ndarray | None = None
        self._last_t = -math.inf

    def revisit(self) -> float:
        return 10.0

    def scan(self, truth: Truth) -> Report | None:
        p = self.params
        n = len(truth.positions)
        vel = np.asarray(truth.velocities, dtype=float).reshape(n, 2)
        speed = np.hypot(vel[:, 0], vel[:, 1])
        turning = np.zeros(n, dtype=bool)
        if self._last_vel is not None and self._last_vel.shape == vel.shape:
            v0, h = self._last_vel, truth.t - self._last_t
            turn = np.arctan2(v0[:, 0] * vel[:, 1] - v0[:, 1] * vel[:, 0], (v0 * vel).sum(1))
            turning = np.abs(turn) > p.turn_threshold * max(h, 1e-9)
        self._last_vel, self._last_t = vel.copy(), float(truth.t)
        interval = ais_interval(speed, turning)
        if self._next is None or len(self._next) != n:
            self._next = truth.t + interval * self.rng.random(n)
        due = truth.t >= self._next - 1e-9
        # the next report is due one interval on (a turn shortens the wait from now)
        self._next = np.where(due, truth.t + interval, np.minimum(self._next, truth.t + interval))
        d = truth.positions - np.asarray(truth.own, dtype=float)[None, :]
        sent = due & (np.hypot(d[:, 0], d[:, 1]) <= p.max_range)
        sent &= self.rng.random(n) >= p.p_loss
        if not sent.any():
            return None
        idx = np.flatnonzero(sent)
        k = len(idx)
        pos = truth.positions[idx] + self.rng.normal(0.0, p.sigma, size=(k, 2))
        sog = np.maximum(speed[idx] + self.rng.normal(0.0, p.sog_sigma, size=k), 0.0)
        cog = np.arctan2(vel[idx, 1], vel[idx, 0]) + self.rng.normal(0.0, p.cog_sigma, size=k)
        values = np.column_stack([pos, sog * np.cos(cog), sog * np.sin(cog)])
        cov = np.zeros((k, 4, 4))
        cov[:, 0, 0] = cov[:, 1, 1] = max(p.sigma, 1e-6) ** 2
        # velocity noise: sog_sigma along the course, sog * cog_sigma across it
        c, s = np.cos(cog), np.sin(cog)
        along = max(p.sog_sigma, 1e-6) ** 2
        across = np.maximum(sog * p.cog_sigma, 1e-6) ** 2
        cov[:, 2, 2] = along * c * c + across * s * s
        cov[:, 3, 3] = along * s * s + across * c * c
        cov[:, 2, 3] = cov[:, 3, 2] = (along - across) * c * s
        return Report(float(truth.t), values, cov, idx.astype(np.int64))
