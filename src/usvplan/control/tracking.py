"""Path tracking for a local controller: progress along the global path and the look-ahead point.

The path is densified to a quarter cell. Each control step advances the progress
index to the path point nearest to the USV (searched forward from the last one,
so progress is monotonic) and picks the point ``ahead`` metres (arc length) beyond
it. Where the path turns round a wall that point lies across it, and steering at
it drives the USV into the pocket in front of the wall: with ``visible`` it is
pulled back along the path to the farthest point the hull can drive to in a
straight line, keeping ``need`` metres from the map (or as much as the ends of the
line keep); if there is none, the far point stays.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.maps.kernels import clearance_at

__all__ = ["PathFollowing", "PathTracker", "TimedTracker"]


class PathFollowing:
    """What a controller following its path with a :class:`PathTracker` (``self.tracker``)
    and keeping ``self.params.static_margin`` from the map shares: the protocol's
    ``remaining``, the ``progress`` capability's ``observe`` and the ``margins``
    capability's ``static_margin`` (:class:`usvplan.control.base.Capability`)."""

    tracker: PathTracker
    params: Any

    @property
    def remaining(self) -> float:
        """Arc length [m] of the path from the progress index to the goal (only shrinks)."""
        return self.tracker.remaining

    @property
    def static_margin(self) -> float:
        """Distance [m] kept between the hull and the map."""
        return self.params.static_margin

    def observe(self, state: Any, t: float) -> None:
        """A command from outside is held at ``t`` [s]: advance the progress along the path."""
        # progress only: the look-ahead point (and its line-of-sight search, the costliest
        # part) is of use to the controller's own command, which finds it afresh
        self.tracker.advance(state.x, state.y)


class PathTracker:
    """Progress along one global path on one map, and the look-ahead point.

    Parameters
    ----------
    grid : GridMap
        The true map (visibility is checked on it).
    ahead : float
        Look-ahead distance [m] along the path beyond the nearest point.
    visible : bool
        Pull the look-ahead point back until the hull can drive straight to it.
    need : float
        Distance [m] the straight line keeps from the map (hull + margin).
    window : int
        How many path points past the present index the nearest-point search scans.

    Examples
    --------
    >>> import numpy as np
    >>> from usvplan.maps.grid import GridMap
    >>> tr = PathTracker(GridMap(np.zeros((4, 10), bool)), ahead=2.0, visible=True, need=0.2)
    >>> tr.reset(np.array([[0.5, 2.0], [9.5, 2.0]]))
    >>> tr.lookahead_point(1.0, 2.0).tolist(), tr.remaining
    ([3.0, 2.0], 8.5)
    """

    def __init__(
        self, grid: GridMap, ahead: float, visible: bool, need: float, window: int = 8
    ) -> None:
        self.grid = grid
        self.ahead = float(ahead)
        self.visible = bool(visible)
        self.need = float(need)
        self.window = int(window)
        self.path = np.zeros((0, 2))
        self.arc = np.zeros(0)
        self.index = 0  # nearest path point (only moves forward)
        self.target_index = 0  # the look-ahead point

    def reset(self, path: np.ndarray) -> None:
        """Follow a new global ``path`` ((N, 2) world metres, start -> goal)."""
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(path) == 0:
            raise ValueError("path must contain at least one point")
        self.path = _densify(path, 0.25 * self.grid.resolution)
        seg = np.hypot(*np.diff(self.path, axis=0).T) if len(self.path) > 1 else np.zeros(0)
        self.arc = np.concatenate([[0.0], np.cumsum(seg)])
        self.index = 0
        self.target_index = 0

    @property
    def goal(self) -> np.ndarray:
        """Last point of the path [m]."""
        return self.path[-1]

    @property
    def remaining(self) -> float:
        """Arc length [m] of the path from the progress index to the goal.

        It only shrinks as the USV advances along the path (the index moves forward
        only), also along a detour that leads away from the goal for a while.
        0 before the first :meth:`reset`.
        """
        return float(self.arc[-1] - self.arc[self.index]) if self.arc.size else 0.0

    @property
    def targets_goal(self) -> bool:
        """Whether the last look-ahead point was the goal."""
        return self.target_index >= len(self.path) - 1

    @property
    def timed(self) -> bool:
        """Whether the path being followed is a timed one (a space-time plan)."""
        return False

    def speed_cap(self, x: float, y: float, t: float) -> float:
        """Speed [m/s] the path asks for at ``(x, y)`` at time ``t``: none (a timed path's)."""
        return math.inf

    def advance(self, x: float, y: float) -> None:
        """Advance the progress index to the nearest path point (as :meth:`lookahead_point`
        does) without finding the look-ahead point."""
        self.index, _ = _lookahead(self.path, self.arc, self.index, self.window, x, y, 0.0)

    def lookahead_point(self, x: float, y: float, t: float = 0.0) -> np.ndarray:
        """Advance the progress index to the nearest path point; return the look-ahead point
        (``t`` [s] is read by a timed path only)."""
        self.index, j = _lookahead(self.path, self.arc, self.index, self.window, x, y, self.ahead)
        if self.visible:
            # A point far along a path that turns round a wall lies across the wall:
            # steering at it drives into the pocket in front of it.
            v = self.grid.kernel_view
            j = _visible_target(
                path=self.path,
                nearest=self.index,
                target=j,
                x=x,
                y=y,
                left=v.left,
                right=v.right,
                origin_x=v.origin_x,
                origin_y=v.origin_y,
                resolution=v.resolution,
                need=self.need,
                stride=4,
            )
        self.target_index = j
        return self.path[j]


class TimedTracker(PathTracker):
    """Follows a timed path in time: the look-ahead point and the speed it needs.

    After :meth:`reset_timed` (points ``(N, 2)`` [m] at ``times`` (N,) [s], straight
    at constant speed between them, waits as repeated points) the progress index is
    still the nearest path point (monotonic), and at time ``t``:

    * the look-ahead point is the farther of the timed path's point at
      ``t + lead_time`` and the point ``ahead`` metres (arc) beyond the vessel's
      progress: the DWA steers along the path (also while it waits, so that it faces
      the way on);
    * :meth:`speed_cap` is the speed that brings the vessel to the timed path's point
      at ``t + lead_time`` in ``lead_time``: the arc from the vessel's progress to it
      (0 if the vessel is ahead of it: it waits) plus the vessel's distance off the
      path, over ``lead_time``.

    :meth:`reset` (an untimed path) makes it a :class:`PathTracker` again.

    Examples
    --------
    >>> import numpy as np
    >>> from usvplan.maps.grid import GridMap
    >>> tr = TimedTracker(GridMap(np.zeros((4, 10), bool)), ahead=1.0, visible=False,
    ...                   need=0.2, lead_time=2.0, window=40)
    >>> # 1 m/s to x = 3.5, a wait there until t = 6 s, on to x = 6.5
    >>> tr.reset_timed(np.array([[0.5, 2], [3.5, 2], [3.5, 2], [6.5, 2]]),
    ...                np.array([0.0, 3.0, 6.0, 9.0]))
    >>> tr.lookahead_point(0.5, 2.0, 0.0).tolist(), float(tr.speed_cap(0.5, 2.0, 0.0))
    ([2.5, 2.0], 1.0)
    >>> tr.lookahead_point(3.5, 2.0, 3.0).tolist(), float(tr.speed_cap(3.5, 2.0, 3.0))
    ([4.5, 2.0], 0.0)
    >>> float(tr.speed_cap(3.5, 2.0, 5.0))  # the wait ends at 6 s: 1 m to go by 7 s
    0.5
    """

    def __init__(
        self,
        grid: GridMap,
        ahead: float,
        visible: bool,
        need: float,
        lead_time: float,
        window: int = 8,
    ) -> None:
        super().__init__(grid, ahead, visible, need, window)
        self.lead_time = float(lead_time)
        self.times: np.ndarray | None = None  # per densified path point [s]

    def reset(self, path: np.ndarray) -> None:
        super().reset(path)
        self.times = None

    @property
    def timed(self) -> bool:
        return self.times is not None

    def reset_timed(self, path: np.ndarray, times: np.ndarray) -> None:
        """Follow the timed path ``path`` (N, 2) [m] at ``times`` (N,) [s] (nondecreasing)."""
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        times = np.asarray(times, dtype=float).reshape(-1)
        if len(path) == 0 or times.shape != (len(path),) or np.any(np.diff(times) < 0):
            raise ValueError("reset_timed: expected (N, 2) points at (N,) nondecreasing times")
        spacing = 0.25 * self.grid.resolution
        pts, ts = [path[:1]], [times[:1]]
        for k in range(len(path) - 1):
            a, b = path[k], path[k + 1]
            n = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
            f = np.arange(1, n + 1) / n
            pts.append(a + (b - a) * f[:, None])
            ts.append(times[k] + (times[k + 1] - times[k]) * f)
        self.path = np.vstack(pts)
        self.times = np.concatenate(ts)
        seg = np.hypot(*np.diff(self.path, axis=0).T) if len(self.path) > 1 else np.zeros(0)
        self.arc = np.concatenate([[0.0], np.cumsum(seg)])
        self.index = 0
        self.target_index = 0

    def _timed_index(self, t: float) -> int:
        """The last densified point the timed path reaches by ``t``."""
        assert self.times is not None
        return int(min(np.searchsorted(self.times, t, side="right") - 1, len(self.times) - 1))

    def lookahead_point(self, x: float, y: float, t: float = 0.0) -> np.ndarray:
        if self.times is None:
            return super().lookahead_point(x, y, t)
        self.index, j = _lookahead(self.path, self.arc, self.index, self.window, x, y, self.ahead)
        self.target_index = max(j, self._timed_index(t + self.lead_time))
        return self.path[self.target_index]

    def speed_cap(self, x: float, y: float, t: float) -> float:
        if self.times is None:
            return math.inf
        lead_arc = float(np.interp(t + self.lead_time, self.times, self.arc))
        along = max(0.0, lead_arc - float(self.arc[self.index]))
        off = math.hypot(x - self.path[self.index, 0], y - self.path[self.index, 1])
        return (along + off) / self.lead_time


def _densify(path: np.ndarray, spacing: float) -> np.ndarray:
    """Insert points so that consecutive path points are at most ``spacing`` apart.

    Segment ``a -> b`` cut into ``n`` gets the points ``a + (b - a) * (i / n)``, ``i = 1
    .. n``, the same arithmetic per element for all segments at once (a planner's path
    has thousands of segments; a loop over them was most of a reset's time).
    """
    if len(path) < 2:
        return path.copy()
    a, b = path[:-1], path[1:]
    d = b - a
    n = np.maximum(1, np.ceil(np.hypot(d[:, 0], d[:, 1]) / spacing)).astype(np.int64)
    seg = np.repeat(np.arange(len(n)), n)
    i = np.arange(1, len(seg) + 1) - np.repeat(np.cumsum(n) - n, n)  # 1 .. n per segment
    f = (i / n[seg])[:, None]
    return np.vstack([path[:1], a[seg] + d[seg] * f])


@numba.njit(cache=True)
def _lookahead(
    path: np.ndarray, arc: np.ndarray, index: int, window: int, x: float, y: float, ahead: float
) -> tuple[int, int]:
    """(nearest path index in ``[index, index + window)``, index ``ahead`` m further on)."""
    best, best_d = index, np.inf
    for k in range(index, min(path.shape[0], index + window)):
        d = (path[k, 0] - x) ** 2 + (path[k, 1] - y) ** 2
        if d < best_d:  # first minimum wins ties
            best, best_d = k, d
    j = int(np.searchsorted(arc, arc[best] + ahead))
    return best, min(j, path.shape[0] - 1)


@numba.njit(cache=True)
def _visible(
    left: np.ndarray,
    right: np.ndarray,
    gx0: float,
    gy0: float,
    gx1: float,
    gy1: float,
    need: float,
) -> bool:
    """Whether every point of the segment (grid units) keeps ``need`` cells from the map
    (checked every quarter cell), or as much as its ends keep if that is less (a path
    may end closer to the shore than the hull radius)."""
    need = min(
        need, clearance_at(left, right, gx0, gy0, need), clearance_at(left, right, gx1, gy1, need)
    )
    need *= 1.0 - 1e-9
    n = max(1, math.ceil(4.0 * math.hypot(gx1 - gx0, gy1 - gy0)))
    for q in range(1, n + 1):
        f = q / n
        if clearance_at(left, right, gx0 + f * (gx1 - gx0), gy0 + f * (gy1 - gy0), need) < need:
            return False
    return True


@numba.njit(cache=True)
def _visible_target(
    path: np.ndarray,
    nearest: int,
    target: int,
    x: float,
    y: float,
    left: np.ndarray,
    right: np.ndarray,
    origin_x: float,
    origin_y: float,
    resolution: float,
    need: float,
    stride: int,
) -> int:
    """The farthest path index in ``(nearest, target]`` whose straight line from (x, y)
    keeps ``need`` [m] from the map (:func:`_visible`), or ``target`` if there is none.

    Searched back from ``target`` ``stride`` points at a time, then point by point
    over the last stride beyond the hit (the first visible point may lie just past a
    corner). With nothing in sight (the USV hugs a wall) the far target gives the
    path's direction, better than a point under the USV's own hull.
    """
    gx, gy = (x - origin_x) / resolution, (y - origin_y) / resolution
    need_cells = need / resolution

    def sees(j: int) -> bool:
        px = (path[j, 0] - origin_x) / resolution
        py = (path[j, 1] - origin_y) / resolution
        return _visible(left, right, gx, gy, px, py, need_cells)

    hit = nearest
    j = target
    while j > nearest:
        if sees(j):
            hit = j
            break
        j -= stride
    if hit == target:
        return target
    for k in range(min(target, hit + stride - 1), hit, -1):  # farthest first
        if sees(k):
            return k
    return hit if hit > nearest else target
