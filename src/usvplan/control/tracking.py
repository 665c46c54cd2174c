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

import itertools
import math

import numba
import numpy as np

from usvplan.maps._distance import clearance_at
from usvplan.maps.grid import GridMap

__all__ = ["PathTracker"]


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

    def lookahead_point(self, x: float, y: float) -> np.ndarray:
        """Advance the progress index to the nearest path point; return the look-ahead point."""
        self.index, j = _lookahead(self.path, self.arc, self.index, self.window, x, y, self.ahead)
        if self.visible:
            # A point far along a path that turns round a wall lies across the wall:
            # steering at it drives into the pocket in front of it.
            v = self.grid.kernel_view
            j = _visible_target(
                self.path,
                self.index,
                j,
                x,
                y,
                v.left,
                v.right,
                v.origin_x,
                v.origin_y,
                v.resolution,
                self.need,
                4,  # path points every quarter cell (reset): back one cell at a time
            )
        self.target_index = j
        return self.path[j]


def _densify(path: np.ndarray, spacing: float) -> np.ndarray:
    """Insert points so that consecutive path points are at most ``spacing`` apart."""
    if len(path) < 2:
        return path.copy()
    out = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
        out.append(a + (b - a) * (np.arange(1, n + 1)[:, None] / n))
    return np.vstack(out)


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
