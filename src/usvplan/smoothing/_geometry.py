"""Exact segment-versus-obstacle-square geometry (numba kernels).

Everything here works in CELL units on continuous grid coordinates: cell
``(x, y)`` is the closed square ``[x, x+1] x [y, y+1]``, and every cell outside
the map counts as an obstacle square (the map border is land). Callers convert
metres with ``GridMap.world_to_grid`` and divide radii by ``GridMap.resolution``.

No sampling: the distance between a segment and a square is computed exactly
(zero if they intersect, else the smallest of the segment-end-to-square and
square-corner-to-segment distances, which is where the minimum between two
disjoint convex sets lies). A corridor test enumerates only the cells that can
be within ``r`` of the segment: column by column, the rows that the segment
clipped to the column's slab (widened by ``r``) can reach.
"""

from __future__ import annotations

import math

import numpy as np

from usvplan._tiered import tiered
from usvplan.maps.kernels import clearance_at
from usvplan.smoothing._bezier import casteljau

__all__ = [
    "bezier_clearance_bound",
    "bezier_keeps_clearance",
    "nearest_obstacle_point",
    "path_segments_clear",
    "polyline_clearance_cells",
    "segment_clear",
    "segment_clearance",
    "segment_square_distance",
]


@tiered(cache=True, inline="always")
def _blocked(occ: np.ndarray, cx: int, cy: int) -> bool:
    h, w = occ.shape
    if cx < 0 or cy < 0 or cx >= w or cy >= h:
        return True
    return occ[cy, cx]


@tiered(cache=True, inline="always")
def _point_square_d2(px: float, py: float, x0: float, y0: float) -> float:
    """Squared distance from a point to the square [x0, x0+1] x [y0, y0+1]."""
    dx = 0.0
    if px < x0:
        dx = x0 - px
    elif px > x0 + 1.0:
        dx = px - x0 - 1.0
    dy = 0.0
    if py < y0:
        dy = y0 - py
    elif py > y0 + 1.0:
        dy = py - y0 - 1.0
    return dx * dx + dy * dy


@tiered(cache=True, inline="always")
def _point_segment_d2(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    ux = bx - ax
    uy = by - ay
    den = ux * ux + uy * uy
    t = 0.0
    if den > 0.0:
        t = ((px - ax) * ux + (py - ay) * uy) / den
        t = min(1.0, max(0.0, t))
    qx = ax + t * ux - px
    qy = ay + t * uy - py
    return qx * qx + qy * qy


@tiered(cache=True, inline="always")
def _segment_hits_square(ax: float, ay: float, bx: float, by: float, x0: float, y0: float) -> bool:
    """Liang-Barsky clip of segment a-b against the closed square."""
    t0 = 0.0
    t1 = 1.0
    dx = bx - ax
    dy = by - ay
    for axis in range(2):
        p = dx if axis == 0 else dy
        q0 = (ax if axis == 0 else ay) - (x0 if axis == 0 else y0)  # >= 0 inside low face
        lo_q = q0
        hi_q = 1.0 - q0  # distance to the high face
        if p == 0.0:
            if lo_q < 0.0 or hi_q < 0.0:
                return False
            continue
        # a + t p >= low  and  a + t p <= low + 1
        ta = -lo_q / p
        tb = hi_q / p
        if ta > tb:
            ta, tb = tb, ta
        t0 = max(t0, ta)
        t1 = min(t1, tb)
        if t0 > t1:
            return False
    return True


@tiered(cache=True)
def segment_square_distance(
    ax: float, ay: float, bx: float, by: float, cx: float, cy: float
) -> float:
    """Exact distance [cells] from segment a-b to the square with lower-left corner (cx, cy).

    Examples
    --------
    >>> segment_square_distance(0.0, 0.0, 4.0, 0.0, 1.0, 1.5)
    1.5
    >>> round(segment_square_distance(0.0, 0.0, 1.0, 1.0, 1.0, 0.0), 6)  # through the corner
    0.0
    >>> round(segment_square_distance(0.0, 2.0, 2.0, 4.0, 1.0, 0.0), 6)  # corner (1, 1) to (0, 2)
    1.414214
    """
    if _segment_hits_square(ax, ay, bx, by, cx, cy):
        return 0.0
    best = min(_point_square_d2(ax, ay, cx, cy), _point_square_d2(bx, by, cx, cy))
    for k in range(4):
        qx = cx + (1.0 if k & 1 else 0.0)
        qy = cy + (1.0 if k & 2 else 0.0)
        best = min(best, _point_segment_d2(qx, qy, ax, ay, bx, by))
    return math.sqrt(best)


@tiered(cache=True)
def _segment_min_d2(
    occ: np.ndarray, ax: float, ay: float, bx: float, by: float, r: float, stop_below: float
) -> float:
    """Smallest squared distance from a-b to the obstacle squares within ``r`` of it.

    Returns ``r*r`` when no square is closer than ``r``; returns early (with a
    value < ``stop_below``) as soon as a square closer than ``sqrt(stop_below)`` is found.
    """
    best = r * r
    xmin = min(ax, bx)
    xmax = max(ax, bx)
    # Every square outside the map is blocked, and the ring just outside it is nearer
    # than any beyond: scanning one cell past each edge is exact, and bounds the work
    # by the map's size whatever ``r`` is (a radius of 1e9 cells looped for ever).
    h, w = occ.shape
    c_lo = math.floor(max(xmin - r, -1.0))
    c_hi = math.floor(min(xmax + r, float(w)))
    dx = bx - ax
    dy = by - ay
    for cx in range(c_lo, c_hi + 1):
        # Part of the segment whose x lies in the column's slab widened by r.
        s_lo = cx - r
        s_hi = cx + 1.0 + r
        if dx != 0.0:
            t_a = (s_lo - ax) / dx
            t_b = (s_hi - ax) / dx
            if t_a > t_b:
                t_a, t_b = t_b, t_a
            t_a = max(0.0, t_a)
            t_b = min(1.0, t_b)
            if t_a > t_b:
                continue
            y_a = ay + t_a * dy
            y_b = ay + t_b * dy
        else:
            y_a = ay
            y_b = by
        y_lo = min(y_a, y_b) - r
        y_hi = max(y_a, y_b) + r
        for cy in range(math.floor(max(y_lo, -1.0)), math.floor(min(y_hi, float(h))) + 1):
            if not _blocked(occ, cx, cy):
                continue
            d = segment_square_distance(ax, ay, bx, by, float(cx), float(cy))
            d2 = d * d
            if d2 < best:
                best = d2
                if best < stop_below:
                    return best
    return best


@tiered(cache=True)
def segment_clear(occ: np.ndarray, ax: float, ay: float, bx: float, by: float, r: float) -> bool:
    """Whether segment a-b keeps a distance >= ``r`` [cells] from every obstacle square.

    Examples
    --------
    >>> import numpy as np
    >>> occ = np.zeros((5, 5), dtype=np.bool_); occ[2, 2] = True
    >>> bool(segment_clear(occ, 0.5, 1.5, 4.5, 1.5, 0.4))  # 0.5 below the square
    True
    >>> bool(segment_clear(occ, 0.5, 1.5, 4.5, 1.5, 0.6))
    False
    >>> bool(segment_clear(occ, 0.5, 0.5, 4.5, 4.5, 0.1))  # through the obstacle
    False
    """
    if r <= 0.0:
        # Radius 0 means "must not touch": any distance above 1e-9 cells passes.
        r = 1e-9
    return _segment_min_d2(occ, ax, ay, bx, by, r, r * r) >= r * r


@tiered(cache=True)
def segment_clearance(
    occ: np.ndarray, ax: float, ay: float, bx: float, by: float, cap: float
) -> float:
    """Exact distance [cells] from segment a-b to the obstacles, capped at ``cap``."""
    return math.sqrt(_segment_min_d2(occ, ax, ay, bx, by, cap, -1.0))


@tiered(cache=True)
def polyline_clearance_cells(occ: np.ndarray, pts: np.ndarray, cap: float) -> float:
    """Exact minimum distance [cells] from an ``(N, 2)`` polyline to the obstacles (capped)."""
    best = cap
    n = pts.shape[0]
    if n == 1:
        return math.sqrt(_segment_min_d2(occ, pts[0, 0], pts[0, 1], pts[0, 0], pts[0, 1], cap, -1))
    for i in range(n - 1):
        d = math.sqrt(
            _segment_min_d2(occ, pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1], best, -1.0)
        )
        if d < best:
            best = d
    return best


@tiered(cache=True)
def path_segments_clear(occ: np.ndarray, pts: np.ndarray, r: float) -> bool:
    """Whether every segment of an ``(N, 2)`` polyline keeps distance >= ``r`` [cells]."""
    for i in range(pts.shape[0] - 1):
        if not segment_clear(occ, pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1], r):
            return False
    return True


@tiered(cache=True)
def nearest_obstacle_point(occ: np.ndarray, px: float, py: float, radius: float) -> np.ndarray:
    """Nearest point of the obstacle squares to (px, py), searched within ``radius`` [cells].

    Returns ``[qx, qy, distance]``; ``distance`` is ``inf`` (and q = p) when no
    square lies within ``radius``. Ties go to the first square found scanning rows
    upward, then columns rightward (deterministic).

    Examples
    --------
    >>> import numpy as np
    >>> occ = np.zeros((4, 4), dtype=np.bool_); occ[2, 2] = True
    >>> nearest_obstacle_point(occ, 1.5, 2.5, 10.0).tolist()
    [2.0, 2.5, 0.5]
    """
    best = radius * radius
    qx = px
    qy = py
    found = False
    # squares [c, c+1] within radius: c from floor(p - radius - 1) (touching ones included)
    for cy in range(math.floor(py - radius - 1.0), math.floor(py + radius) + 1):
        for cx in range(math.floor(px - radius - 1.0), math.floor(px + radius) + 1):
            if not _blocked(occ, cx, cy):
                continue
            nx = min(max(px, float(cx)), cx + 1.0)
            ny = min(max(py, float(cy)), cy + 1.0)
            d2 = (nx - px) ** 2 + (ny - py) ** 2
            if d2 < best or (not found and d2 <= best):
                best = d2
                qx = nx
                qy = ny
                found = True
    out = np.empty(3)
    out[0] = qx
    out[1] = qy
    out[2] = math.sqrt(best) if found else math.inf
    return out


@tiered(cache=True)
def bezier_clearance_bound(
    left: np.ndarray, right: np.ndarray, ctrl: np.ndarray, step: float, need: float
) -> float:
    """Certified lower bound [cells] on the clearance of a Bezier piece (control points in cells).

    Samples are at most ``step`` apart along the curve (the speed of a degree-n
    Bezier is at most ``n * max |C_{k+1} - C_k|``); clearance is 1-Lipschitz, so
    the curve keeps at least ``min(sample clearance) - step / 2``. Stops early
    (returning a value below ``need``) at the first sample that proves a violation.
    ``left``/``right`` are ``GridMap.row_tables``.
    """
    n = ctrl.shape[0] - 1
    vmax = 0.0
    for k in range(n):
        vmax = max(vmax, math.hypot(ctrl[k + 1, 0] - ctrl[k, 0], ctrl[k + 1, 1] - ctrl[k, 1]))
    vmax *= n
    count = max(2, math.ceil(vmax / step) + 1)
    work = np.empty_like(ctrl)
    best = math.inf
    cap = need + step + 1.0
    for i in range(count):
        x, y = casteljau(ctrl, 0, n + 1, i / (count - 1), work)
        d = clearance_at(left, right, x, y, cap) - 0.5 * step
        if d < best:
            best = d
            if best < need:
                return best
    return best


@tiered(cache=True)
def bezier_keeps_clearance(
    left: np.ndarray, right: np.ndarray, ctrl: np.ndarray, need: float, tol: float
) -> bool:
    """Whether a Bezier piece (control points in cells) keeps clearance >= ``need`` [cells].

    Certified by sphere tracing: at a point with clearance ``c >= need`` every
    point within arc length ``c - need`` is safe (clearance is 1-Lipschitz), and
    the arc length over ``dt`` is at most ``vmax * dt`` (``vmax = n max |C_{k+1} -
    C_k|`` bounds the speed). Conservative: a margin ``c - need < tol`` or more
    than 200000 steps counts as a violation. Few evaluations in open water.
    """
    n = ctrl.shape[0] - 1
    vmax = 0.0
    for k in range(n):
        vmax = max(vmax, math.hypot(ctrl[k + 1, 0] - ctrl[k, 0], ctrl[k + 1, 1] - ctrl[k, 1]))
    vmax *= n
    work = np.empty_like(ctrl)
    cap = need + 16.0
    t = 0.0
    for _ in range(200000):
        for k in range(n + 1):
            work[k, 0] = ctrl[k, 0]
            work[k, 1] = ctrl[k, 1]
        for r in range(1, n + 1):
            for k in range(n + 1 - r):
                work[k, 0] = (1.0 - t) * work[k, 0] + t * work[k + 1, 0]
                work[k, 1] = (1.0 - t) * work[k, 1] + t * work[k + 1, 1]
        gap = clearance_at(left, right, work[0, 0], work[0, 1], cap) - need
        if gap < tol:
            return False
        if t >= 1.0 or vmax == 0.0:
            return True
        t = min(1.0, t + gap / vmax)
    return False
