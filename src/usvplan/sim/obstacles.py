"""Moving circular obstacles: constant velocity, waypoint tracks, sampled trajectories.

Every motion model is stored as one piecewise-linear track of knots
``(t_k, x_k, y_k)`` (times strictly increasing):

* ``velocity``: from ``start`` at ``start_time`` with constant ``[vx, vy]``, forever;
* ``waypoints``: along the polyline at ``speed`` from ``start_time``; with ``loop``
  it returns to the first waypoint and repeats, otherwise it stops at the last one;
* ``trajectory``: the given samples ``[[t, x, y], ...]`` (absolute times), linear in
  between; with ``loop`` the time wraps with period ``t_last - t_first``
  (repeat the first point at the end for a closed loop).

Before its first knot an obstacle waits at its first position; after the last knot
(non-looping, not ``velocity``) it stays at the last one. Positions in metres, times
in seconds.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from usvplan.snapshot import ObstacleSnapshot

__all__ = ["MovingObstacle", "ObstacleSet", "ObstacleSnapshot"]


@dataclasses.dataclass(frozen=True, eq=False)
class MovingObstacle:
    """A moving disc of ``radius`` [m] following a piecewise-linear track.

    Build it with :meth:`constant_velocity`, :meth:`along_waypoints` or
    :meth:`from_samples`.

    Examples
    --------
    >>> ob = MovingObstacle.constant_velocity((0.0, 0.0), (1.0, 0.5), radius=0.3, start_time=2.0)
    >>> ob.position([0.0, 2.0, 4.0]).tolist()
    [[0.0, 0.0], [0.0, 0.0], [2.0, 1.0]]
    >>> w = MovingObstacle.along_waypoints([(0, 0), (3, 0), (3, 4)], speed=1.0, radius=0.5)
    >>> w.position([1.5, 5.0, 100.0]).tolist()
    [[1.5, 0.0], [3.0, 2.0], [3.0, 4.0]]
    """

    radius: float
    times: np.ndarray  # (K,) strictly increasing [s]
    points: np.ndarray  # (K, 2) [m]
    loop: bool = False
    extrapolate: bool = False  # constant velocity past the last knot (velocity model)
    kind: str = "trajectory"
    # ``kind: vessel`` in a scenario: a ship with a hull [m] (heading = its motion),
    # which the COLREGs critic and the encounter log treat as a vessel
    vessel: bool = False
    length: float = 0.0
    beam: float = 0.0
    name: str = ""  # the scenario's free-text ``name`` (labels in figures and the viewer)

    @classmethod
    def constant_velocity(
        cls,
        start: Sequence[float],
        velocity: Sequence[float],
        *,
        radius: float,
        start_time: float = 0.0,
    ) -> MovingObstacle:
        """From ``start`` [m] at ``start_time`` [s] with ``velocity`` [m/s], forever."""
        p0 = np.asarray(start, dtype=float)
        vel = np.asarray(velocity, dtype=float)
        times = np.array([start_time, start_time + 1.0])
        return cls(float(radius), times, np.stack([p0, p0 + vel]), False, True, "velocity")

    @classmethod
    def along_waypoints(
        cls,
        waypoints: Sequence[Sequence[float]],
        *,
        speed: float,
        radius: float,
        loop: bool = False,
        start_time: float = 0.0,
    ) -> MovingObstacle:
        """Along ``waypoints`` [m] at ``speed`` [m/s] from ``start_time`` [s]."""
        pts = np.asarray(waypoints, dtype=float)
        if loop and not np.array_equal(pts[0], pts[-1]):
            pts = np.vstack([pts, pts[:1]])
        seg = np.hypot(*np.diff(pts, axis=0).T)
        keep = np.concatenate([[True], seg > 0.0])  # drop repeated points
        pts, seg = pts[keep], seg[seg > 0.0]
        if len(pts) == 1:  # a parked obstacle
            pts = np.vstack([pts, pts])
            seg = np.array([0.0])
            times = np.array([start_time, start_time + 1.0])
        else:
            times = start_time + np.concatenate([[0.0], np.cumsum(seg)]) / speed
        return cls(float(radius), times, pts, bool(loop) and len(seg) > 1, False, "waypoints")

    @classmethod
    def from_samples(
        cls, samples: Sequence[Sequence[float]], *, radius: float, loop: bool = False
    ) -> MovingObstacle:
        """From ``[[t, x, y], ...]`` samples (times strictly increasing); one sample
        is an obstacle standing at that point (before and after its time)."""
        arr = np.asarray(samples, dtype=float).reshape(-1, 3)
        if len(arr) == 1:  # a second sample 1 s later at the same place: stationary
            arr = np.vstack([arr, arr + np.array([1.0, 0.0, 0.0])])
        return cls(float(radius), arr[:, 0].copy(), arr[:, 1:3].copy(), bool(loop), False)

    def _wrapped(self, t: np.ndarray) -> np.ndarray:
        if not self.loop:
            return t
        t0, period = self.times[0], self.times[-1] - self.times[0]
        return np.where(t > t0, t0 + np.mod(t - t0, period), t)

    def position(self, t: float | Sequence[float] | np.ndarray) -> np.ndarray:
        """Position [m] at time(s) ``t`` [s]: shape ``(2,)`` or ``(N, 2)``."""
        tt = np.asarray(t, dtype=float)
        flat = self._wrapped(np.atleast_1d(tt))
        if self.extrapolate:
            vel = (self.points[1] - self.points[0]) / (self.times[1] - self.times[0])
            dt = np.maximum(flat - self.times[0], 0.0)
            out = self.points[0] + dt[:, None] * vel
        else:
            out = np.empty((flat.size, 2))
            out[:, 0] = np.interp(flat, self.times, self.points[:, 0])
            out[:, 1] = np.interp(flat, self.times, self.points[:, 1])
        return out[0] if tt.ndim == 0 else out

    def velocity(self, t: float | Sequence[float] | np.ndarray) -> np.ndarray:
        """Velocity [m/s] at ``t`` (of the segment that starts at or before ``t``)."""
        tt = np.asarray(t, dtype=float)
        flat = self._wrapped(np.atleast_1d(tt))
        seg_v = np.diff(self.points, axis=0) / np.diff(self.times)[:, None]
        idx = np.searchsorted(self.times, flat, side="right") - 1
        moving = (idx >= 0) & ((idx < len(seg_v)) | self.extrapolate)
        out = np.zeros((flat.size, 2))
        out[moving] = seg_v[np.clip(idx[moving], 0, len(seg_v) - 1)]
        return out[0] if tt.ndim == 0 else out

    def predict(self, t: float, horizon: float, dt: float) -> np.ndarray:
        """True future positions at ``t, t + dt, ...`` up to ``t + horizon``: ``(K, 2)``."""
        n = round(horizon / dt)
        return self.position(t + dt * np.arange(n + 1))


class ObstacleSet:
    """All moving obstacles of a scenario, queried together."""

    def __init__(self, obstacles: Sequence[MovingObstacle]) -> None:
        self.obstacles = tuple(obstacles)
        self.radii = np.array([o.radius for o in self.obstacles], dtype=float)
        self.vessel = np.array([o.vessel for o in self.obstacles], dtype=bool)
        self.length = np.array([o.length for o in self.obstacles], dtype=float)
        self.beam = np.array([o.beam for o in self.obstacles], dtype=float)

    def __len__(self) -> int:
        return len(self.obstacles)

    def positions(self, t: float) -> np.ndarray:
        """``(n, 2)`` positions [m] at time ``t`` [s]."""
        if not self.obstacles:
            return np.zeros((0, 2))
        return np.array([o.position(t) for o in self.obstacles])

    def snapshot(
        self, t: float, rng: np.random.Generator | None = None, noise: float = 0.0
    ) -> ObstacleSnapshot:
        """Positions and velocities at ``t``; optional Gaussian position noise [m]."""
        if not self.obstacles:
            return ObstacleSnapshot.empty(t)
        pos = self.positions(t)
        vel = np.array([o.velocity(t) for o in self.obstacles])
        if noise > 0.0 and rng is not None:
            pos = pos + rng.normal(0.0, noise, size=pos.shape)
        if not self.vessel.any():
            return ObstacleSnapshot(pos, vel, self.radii.copy(), t=float(t))
        return ObstacleSnapshot(
            pos, vel, self.radii.copy(), self.vessel, self.length, self.beam, float(t)
        )
