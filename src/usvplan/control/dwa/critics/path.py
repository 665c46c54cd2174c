"""Path critics of the DWA, after Nav2 DWB's PathDist, PathAlign and GoalDist/GoalAlign.

They score a trajectory's end pose against the *global path* (``ctx.path``), not
just the look-ahead point, so that in a narrow place the USV keeps to the route
the planner found through it instead of cutting a corner toward a point beyond.
Each end point is projected on the path's polyline near the USV: the segments from
``reach`` metres (arc length) behind the path point nearest to the USV to
``reach`` metres beyond the look-ahead point (the nearest point is searched up to
the look-ahead point only, so a path that comes back near itself cannot confuse
it; at most 96 segments, every k-th path point). Scores are ``>= 0``, higher is
better (:mod:`usvplan.control.dwa.critics`):

* ``path_dist`` — ``1 - min(d, cap) / cap``, ``d`` [m] the end point's distance
  to the path (DWB PathDist); ``cap`` defaults to twice the hull radius.
* ``path_align`` — ``1 - |psi_end - tangent| / pi``, the end heading against the
  path's direction at the projection (DWB PathAlign, which compares a point ahead
  of the pose; the heading itself is what a vessel can hold).
* ``path_progress`` — arc length gained along the path from the USV's projection
  to the end point's, shifted to ``[0, 1]`` as ``(gain + reach) / (2 reach)``
  (DWB GoalDist measured along the path; it counts the way round an obstacle,
  where the straight distance to the look-ahead point does not).

None of them is in the paper's default set; list them in ``dwa: {critics: [...]}``. Passage
mode uses all three (:func:`usvplan.control.dwa.params.passage_critics`).

Examples
--------
>>> import numpy as np
>>> from usvplan.control.dwa.critics import CriticContext
>>> from usvplan.control.dwa.generator import Trajectories
>>> path = np.array([[0.0, 0.0], [4.0, 0.0]])
>>> ctx = CriticContext(x=0.0, y=0.0, psi=0.0, target=np.array([4.0, 0.0]), v_max=1.0,
...     horizon=2.0, robot_radius=0.1, reach=2.0, path=path)
>>> t = Trajectories(v=np.ones(2), omega=np.zeros(2),
...     end_pose=np.array([[2.0, 0.0, 0.0], [1.0, 0.5, np.pi / 2]]),
...     gap=np.ones(2), time_to_caution=np.ones(2))
>>> PathDistCritic(PathDistCritic.Params(cap=1.0)).score(ctx, t).tolist()
[1.0, 0.5]
>>> PathAlignCritic(PathAlignCritic.Params()).score(ctx, t).tolist()
[1.0, 0.5]
>>> PathProgressCritic(PathProgressCritic.Params()).score(ctx, t).tolist()
[1.0, 0.75]
"""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np

from usvplan.control.dwa.critics import Critic, CriticContext
from usvplan.control.dwa.generator import Trajectories
from usvplan.params import Params, param

__all__ = ["PathAlignCritic", "PathDistCritic", "PathProgressCritic", "project_on_path"]


def project_on_path(ctx: CriticContext, points: np.ndarray) -> tuple[np.ndarray, ...]:
    """Distance [m], arc length [m] and tangent [rad] of ``points`` on ``ctx.path``, and
    the arc length of the USV's own projection (a 0-d array).

    ``points``: (n, 2) or (n, 3) (poses: the first two columns are used).

    The window of segments is that of the module docs. Without a path (or one of
    a single point) the distances are those to ``ctx.target``, arc lengths 0 and
    tangents the bearing from the USV to the target.
    """
    memo = ctx.memo.get("project_on_path")  # the other path critics' call, this step
    if memo is not None and memo[0] is points:
        return memo[1]
    path = ctx.path
    pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64)[:, :2])
    if path is None or len(path) < 2:
        tx, ty = float(ctx.target[0]), float(ctx.target[1])
        d = np.hypot(pts[:, 0] - tx, pts[:, 1] - ty)
        tangent = math.atan2(ty - ctx.y, tx - ctx.x)
        return d, np.zeros(len(pts)), np.full(len(pts), tangent), np.zeros(())
    path = np.ascontiguousarray(path, dtype=np.float64)
    d, s, tangent, s0 = _project(
        path, pts, float(ctx.x), float(ctx.y), float(ctx.target[0]), float(ctx.target[1]),
        float(ctx.reach), _MAX_SEGMENTS,
    )  # fmt: skip
    out = (d, s, tangent, np.asarray(s0))
    ctx.memo["project_on_path"] = (points, out)  # one control step's context holds it
    return out


_MAX_SEGMENTS = 96
"""Most polyline segments the end points are projected on (every k-th path point of
the window: the tracker's path has a point every quarter cell)."""


@numba.njit(cache=True)
def _segment(px: float, py: float, ax: float, ay: float, bx: float, by: float):
    """(squared distance, fraction along a->b) of the point's projection on the segment."""
    dx, dy = bx - ax, by - ay
    n2 = dx * dx + dy * dy
    f = 0.0
    if n2 > 0.0:
        f = min(max(((px - ax) * dx + (py - ay) * dy) / n2, 0.0), 1.0)
    qx, qy = ax + f * dx - px, ay + f * dy - py
    return qx * qx + qy * qy, f


@numba.njit(cache=True)
def _project(
    path: np.ndarray,
    pts: np.ndarray,
    x: float,
    y: float,
    tx: float,
    ty: float,
    reach: float,
    max_segments: int,
):
    n = path.shape[0]
    arc = np.zeros(n)
    for k in range(1, n):
        arc[k] = arc[k - 1] + math.hypot(path[k, 0] - path[k - 1, 0], path[k, 1] - path[k - 1, 1])
    # the look-ahead point is a path point: its index bounds the USV's nearest point
    target, best = n - 1, np.inf
    for k in range(n):
        d2 = (path[k, 0] - tx) ** 2 + (path[k, 1] - ty) ** 2
        if d2 < best:
            target, best = k, d2
    s0, best = 0.0, np.inf
    for k in range(max(target, 1)):
        d2, f = _segment(x, y, path[k, 0], path[k, 1], path[k + 1, 0], path[k + 1, 1])
        if d2 < best:
            best, s0 = d2, arc[k] + f * (arc[k + 1] - arc[k])
    lo = int(np.searchsorted(arc, s0 - reach, side="right")) - 1
    hi = int(np.searchsorted(arc, arc[target] + reach, side="left"))
    lo, hi = max(lo, 0), min(max(hi, lo + 1), n - 1)
    stride = max(1, -(-(hi - lo) // max_segments))  # ceil
    idx = np.append(np.arange(lo, hi, stride), hi)
    m = pts.shape[0]
    dist, s, tangent = np.empty(m), np.empty(m), np.empty(m)
    for i in range(m):
        best, kb, fb = np.inf, 0, 0.0
        for q in range(idx.shape[0] - 1):
            a, b = idx[q], idx[q + 1]
            d2, f = _segment(pts[i, 0], pts[i, 1], path[a, 0], path[a, 1], path[b, 0], path[b, 1])
            if d2 < best:
                best, kb, fb = d2, q, f
        a, b = idx[kb], idx[kb + 1]
        dist[i] = math.sqrt(best)
        s[i] = arc[a] + fb * (arc[b] - arc[a])
        tangent[i] = math.atan2(path[b, 1] - path[a, 1], path[b, 0] - path[a, 0])
    return dist, s, tangent, s0


class PathDistCritic(Critic):
    """Closeness of the end point to the global path: ``1 - min(d, cap) / cap``."""

    name = "path_dist"

    @dataclasses.dataclass(frozen=True)
    class Params(Params):
        weight: float = param(1.0, low=0.0, doc="weight in Eq. 22")
        cap: float = param(
            0.0,
            unit="m",
            low=0.0,
            doc="distance at and beyond which it scores 0 (0: twice the hull radius)",
        )

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        d = project_on_path(ctx, traj.end_pose)[0]
        cap = self.params.cap or 2.0 * ctx.robot_radius
        return 1.0 - np.minimum(d, cap) / cap


class PathAlignCritic(Critic):
    """Alignment of the end heading with the path's direction: ``1 - |err| / pi``."""

    name = "path_align"

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        tangent = project_on_path(ctx, traj.end_pose)[2]
        err = (traj.end_pose[:, 2] - tangent + math.pi) % (2.0 * math.pi) - math.pi
        return 1.0 - np.abs(err) / math.pi


class PathProgressCritic(Critic):
    """Arc length gained along the path, ``(gain + reach) / (2 reach)`` in ``[0, 1]``."""

    name = "path_progress"

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        if ctx.reach <= 0.0:
            return np.full(traj.v.shape, 0.5)
        _, s, _, s0 = project_on_path(ctx, traj.end_pose)
        return np.clip((s - float(s0) + ctx.reach) / (2.0 * ctx.reach), 0.0, 1.0)
