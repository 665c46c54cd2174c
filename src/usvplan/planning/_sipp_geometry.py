"""numba kernels of SIPP's geometry: safe intervals per cell, exact motion checks.

Geometry (SI units): the vessel is a point on cell centres (``x = ox + (i + 0.5)
res``), moving in straight lines at a constant speed between 8-neighbours or
waiting on a centre; mover ``m`` is a disc whose centre and radius ``reach[m, k]``
(its radius + the hull radius + a tiny pad, >= 0) are both linear in time between
the shared knot ``times`` and hold their first/last values before/after them (a
radius that grows with the prediction's age). On each knot piece, ``h(s) =
|d + s w|^2 - (r + s q)^2`` (``d``, ``w``: offset and relative velocity of a
moving point and the centre, ``r``, ``q``: radius and its rate) is a quadratic in
time, negative exactly when the point is inside the disc (``r + s q >= 0`` on the
piece); ``|d + s w| - (r + s q)`` is convex, so the unsafe times of a cell centre
on a piece are one interval (the roots of ``h``) and a move meets the disc iff
``h`` dips below 0 (vertex or end points, clamped to the piece): closed forms,
nothing is sampled.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

__all__ = [
    "GridView",
    "Intervals",
    "MoverView",
    "motion_clear",
    "safe_intervals",
    "span_bound",
    "unsafe_spans",
]

_INF = np.inf


class GridView(NamedTuple):
    """The static map: ``free`` (H, W) bool, row = y; lower-left ``ox``, ``oy`` [m]; ``res``."""

    free: np.ndarray
    ox: float
    oy: float
    res: float


class MoverView(NamedTuple):
    """Movers: knot ``times`` (K,) [s], ``pos`` (M, K, 2) [m], ``reach`` (M, K) [m] at
    the knots, ``vmax`` (M,) fastest piece [m/s], ``rmax`` (M,) largest reach [m]."""

    times: np.ndarray
    pos: np.ndarray
    reach: np.ndarray
    vmax: np.ndarray
    rmax: np.ndarray


class Intervals(NamedTuple):
    """Safe intervals of every cell (CSR): cell ``c`` owns ``lo/hi[first[c]:first[c+1]]``."""

    first: np.ndarray
    lo: np.ndarray
    hi: np.ndarray


# -- safe intervals --------------------------------------------------------------
@numba.njit(cache=True)
def _piece(mv: MoverView, m: int, k: int) -> tuple[float, float, float, float, float, float]:
    """Piece ``k`` of mover ``m``: start point, end point, times (-1 and K-1: still ends)."""
    k_count = mv.pos.shape[1]
    if k == -1:
        x, y = mv.pos[m, 0, 0], mv.pos[m, 0, 1]
        return x, y, x, y, -_INF, mv.times[0]
    if k == k_count - 1:
        x, y = mv.pos[m, k, 0], mv.pos[m, k, 1]
        return x, y, x, y, mv.times[k], _INF
    return (
        mv.pos[m, k, 0],
        mv.pos[m, k, 1],
        mv.pos[m, k + 1, 0],
        mv.pos[m, k + 1, 1],
        mv.times[k],
        mv.times[k + 1],
    )


@numba.njit(cache=True)
def _piece_reach(mv: MoverView, m: int, k: int) -> tuple[float, float]:
    """Reach of mover ``m`` at the start and the end of piece ``k`` [m]."""
    k_count = mv.pos.shape[1]
    if k == -1:
        return mv.reach[m, 0], mv.reach[m, 0]
    if k == k_count - 1:
        return mv.reach[m, k], mv.reach[m, k]
    return mv.reach[m, k], mv.reach[m, k + 1]


@numba.njit(cache=True)
def _below_zero(qa: float, qb: float, qc: float, dur: float) -> tuple[float, float]:
    """The interval of ``s`` in ``[0, dur]`` where ``qa s^2 + qb s + qc < 0``, known to
    be one interval (``(1, 0)`` when empty); a doubt gives the larger answer (sound)."""
    if qa == 0.0:
        if qb == 0.0:
            return (0.0, dur) if qc < 0.0 else (1.0, 0.0)
        root = -qc / qb
        return (0.0, min(root, dur)) if qb > 0.0 else (max(root, 0.0), dur)
    disc = qb * qb - 4.0 * qa * qc
    if disc <= 0.0:
        return (1.0, 0.0) if qa > 0.0 else (0.0, dur)
    # stable roots: no cancellation when qa is tiny
    sq = math.sqrt(disc)
    big = -0.5 * (qb + sq) if qb >= 0.0 else -0.5 * (qb - sq)
    r1, r2 = big / qa, qc / big
    s1, s2 = min(r1, r2), max(r1, r2)
    if qa > 0.0:
        return max(s1, 0.0), min(s2, dur)
    # concave: below zero outside the roots; on the piece only one side can be
    left = s1 > 0.0
    right = s2 < dur
    if left and right:
        return 0.0, dur
    if left:
        return 0.0, min(s1, dur)
    if right:
        return max(s2, 0.0), dur
    return 1.0, 0.0


@numba.njit(cache=True)
def _box(grid: GridView, p0x: float, p0y: float, p1x: float, p1y: float, r: float) -> tuple:
    """Cell index ranges (inclusive) whose centres can lie within ``r`` of the segment."""
    h, w = grid.free.shape
    ix0 = max(0, math.ceil((min(p0x, p1x) - r - grid.ox) / grid.res - 0.5))
    ix1 = min(w - 1, math.floor((max(p0x, p1x) + r - grid.ox) / grid.res - 0.5))
    iy0 = max(0, math.ceil((min(p0y, p1y) - r - grid.oy) / grid.res - 0.5))
    iy1 = min(h - 1, math.floor((max(p0y, p1y) + r - grid.oy) / grid.res - 0.5))
    return ix0, ix1, iy0, iy1


@numba.njit(cache=True)
def span_bound(grid: GridView, mv: MoverView) -> int:
    """Most spans :func:`unsafe_spans` can return (cells in every piece's box)."""
    cap = 1
    for m in range(mv.pos.shape[0]):
        for k in range(-1, mv.pos.shape[1]):
            p0x, p0y, p1x, p1y, _, _ = _piece(mv, m, k)
            r0, r1 = _piece_reach(mv, m, k)
            ix0, ix1, iy0, iy1 = _box(grid, p0x, p0y, p1x, p1y, max(r0, r1))
            cap += max(0, ix1 - ix0 + 1) * max(0, iy1 - iy0 + 1)
    return cap


@numba.njit(cache=True)
def unsafe_spans(
    grid: GridView, mv: MoverView, cap: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every (cell, lo, hi): an open time span in which a mover covers a free cell centre
    (``cap`` from :func:`span_bound`)."""
    h, w = grid.free.shape
    m_count, k_count = mv.pos.shape[0], mv.pos.shape[1]
    buf_c = np.empty(cap, dtype=np.int64)
    buf_lo = np.empty(cap)
    buf_hi = np.empty(cap)
    n = 0
    # a mover's spans on one cell from consecutive pieces join into one (far fewer spans
    # to sort): ``last[c]`` is the index of mover ``owner[c]``'s latest span on cell c
    last = np.full(h * w, -1, dtype=np.int64)
    owner = np.full(h * w, -1, dtype=np.int64)
    for m in range(m_count):
        for k in range(-1, k_count):
            p0x, p0y, p1x, p1y, t0, t1 = _piece(mv, m, k)
            r, r1 = _piece_reach(mv, m, k)
            ix0, ix1, iy0, iy1 = _box(grid, p0x, p0y, p1x, p1y, max(r, r1))
            still = not (math.isfinite(t0) and math.isfinite(t1))
            dur = 0.0 if still else t1 - t0
            vx = 0.0 if still or dur <= 0.0 else (p1x - p0x) / dur
            vy = 0.0 if still or dur <= 0.0 else (p1y - p0y) / dur
            q = 0.0 if still or dur <= 0.0 else (r1 - r) / dur
            a = vx * vx + vy * vy - q * q
            for iy in range(iy0, iy1 + 1):
                cy = grid.oy + (iy + 0.5) * grid.res
                dy = p0y - cy
                for ix in range(ix0, ix1 + 1):
                    if not grid.free[iy, ix]:
                        continue
                    dx = p0x - (grid.ox + (ix + 0.5) * grid.res)
                    c = dx * dx + dy * dy - r * r
                    if still:
                        if c >= 0.0:
                            continue
                        lo, hi = t0, t1
                    else:
                        b = 2.0 * (dx * vx + dy * vy - r * q)
                        if q == 0.0 and a > 0.0:  # a disc of constant radius: the usual case
                            disc = b * b - 4.0 * a * c
                            if disc <= 0.0:
                                continue
                            sq = math.sqrt(disc)
                            s_lo = max((-b - sq) / (2.0 * a), 0.0)
                            s_hi = min((-b + sq) / (2.0 * a), dur)
                        else:
                            s_lo, s_hi = _below_zero(a, b, c, dur)
                        if s_lo >= s_hi:
                            continue
                        lo, hi = t0 + s_lo, t0 + s_hi
                    cell = iy * w + ix
                    j = last[cell]
                    if owner[cell] == m and buf_hi[j] >= lo:
                        buf_hi[j] = max(buf_hi[j], hi)
                        continue
                    buf_c[n] = cell
                    buf_lo[n] = lo
                    buf_hi[n] = hi
                    last[cell] = n
                    owner[cell] = m
                    n += 1
    return buf_c[:n], buf_lo[:n], buf_hi[:n]


@numba.njit(cache=True)
def safe_intervals(
    free_flat: np.ndarray, cells: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Complements of the unsafe spans per cell: CSR safe intervals, sorted in time.

    The spans are bucketed by cell (a counting sort, O(n)) and sorted by start
    within each cell (insertion sort: a cell has few spans).
    """
    n_cells = free_flat.shape[0]
    n = cells.shape[0]
    start = np.zeros(n_cells + 1, dtype=np.int64)
    for j in range(n):
        start[cells[j] + 1] += 1
    for c in range(n_cells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    slo = np.empty(n)
    shi = np.empty(n)
    for j in range(n):
        k = fill[cells[j]]
        slo[k] = lo[j]
        shi[k] = hi[j]
        fill[cells[j]] = k + 1
    first = np.zeros(n_cells + 1, dtype=np.int64)
    out_lo = np.empty(n_cells + n + 1)
    out_hi = np.empty(n_cells + n + 1)
    s = 0
    for c in range(n_cells):
        first[c] = s
        if not free_flat[c]:
            continue
        a, b = start[c], start[c + 1]
        for i in range(a + 1, b):  # insertion sort by span start
            x, y = slo[i], shi[i]
            k = i - 1
            while k >= a and slo[k] > x:
                slo[k + 1] = slo[k]
                shi[k + 1] = shi[k]
                k -= 1
            slo[k + 1] = x
            shi[k + 1] = y
        cur = -_INF
        for i in range(a, b):
            if slo[i] > cur:
                out_lo[s] = cur
                out_hi[s] = slo[i]
                s += 1
            cur = max(cur, shi[i])
        if cur < _INF:
            out_lo[s] = cur
            out_hi[s] = _INF
            s += 1
    first[n_cells] = s
    return first, out_lo[:s], out_hi[:s]


# -- exact motion check ------------------------------------------------------------
@numba.njit(cache=True)
def _mover_at(mv: MoverView, m: int, t: float) -> tuple[float, float, float, float, float, float]:
    """Position, velocity, reach and its rate of mover ``m`` at time ``t`` (piece that
    starts at ``t``)."""
    k_count = mv.times.shape[0]
    if k_count == 1 or t < mv.times[0]:
        return mv.pos[m, 0, 0], mv.pos[m, 0, 1], 0.0, 0.0, mv.reach[m, 0], 0.0
    if t >= mv.times[k_count - 1]:
        last = k_count - 1
        return mv.pos[m, last, 0], mv.pos[m, last, 1], 0.0, 0.0, mv.reach[m, last], 0.0
    k = np.searchsorted(mv.times, t, side="right") - 1
    dur = mv.times[k + 1] - mv.times[k]
    vx = (mv.pos[m, k + 1, 0] - mv.pos[m, k, 0]) / dur
    vy = (mv.pos[m, k + 1, 1] - mv.pos[m, k, 1]) / dur
    q = (mv.reach[m, k + 1] - mv.reach[m, k]) / dur
    u = t - mv.times[k]
    return (
        mv.pos[m, k, 0] + u * vx,
        mv.pos[m, k, 1] + u * vy,
        vx,
        vy,
        mv.reach[m, k] + u * q,
        q,
    )


@numba.njit(cache=True)
def motion_clear(
    mv: MoverView, ax: float, ay: float, bx: float, by: float, t0: float, t1: float
) -> bool:
    """Whether the point moving linearly from (ax, ay) at t0 to (bx, by) at t1 keeps at
    least the reach from every mover (``t1 >= t0``; equal means waiting)."""
    dur = t1 - t0
    wx = 0.0 if dur <= 0.0 else (bx - ax) / dur
    wy = 0.0 if dur <= 0.0 else (by - ay) / dur
    mx, my = 0.5 * (ax + bx), 0.5 * (ay + by)
    half = 0.5 * math.hypot(bx - ax, by - ay)
    k_count = mv.times.shape[0]
    for m in range(mv.pos.shape[0]):
        # coarse test at mid-time: both stay within a known radius of their mid points
        qx, qy, _, _, _, _ = _mover_at(mv, m, 0.5 * (t0 + t1))
        if math.hypot(qx - mx, qy - my) >= mv.rmax[m] + half + 0.5 * dur * mv.vmax[m] + 1e-9:
            continue
        u0 = t0
        while True:
            px, py, vx, vy, r, q = _mover_at(mv, m, u0)
            # end of this piece
            u1 = t1
            if k_count > 1 and mv.times[0] <= u0 < mv.times[k_count - 1]:
                k = np.searchsorted(mv.times, u0, side="right")
                u1 = min(t1, mv.times[k])
            elif u0 < mv.times[0]:
                u1 = min(t1, mv.times[0])
            sx = ax + (u0 - t0) * wx
            sy = ay + (u0 - t0) * wy
            dx, dy = sx - px, sy - py
            rx, ry = wx - vx, wy - vy
            # h(s) = |d + s rel|^2 - (r + s q)^2 below 0 somewhere on [0, u1 - u0]?
            qa = rx * rx + ry * ry - q * q
            qb = 2.0 * (dx * rx + dy * ry - r * q)
            span = u1 - u0
            s = span if qa * span + qb < 0.0 else 0.0  # concave or linear: an end point
            if qa > 0.0:
                s = min(max(-qb / (2.0 * qa), 0.0), span)
            ex, ey = dx + s * rx, dy + s * ry
            rs = r + s * q
            if ex * ex + ey * ey < rs * rs:
                return False
            if u1 >= t1:
                break
            u0 = u1
    return True


# -- the search ------------------------------------------------------------------------
