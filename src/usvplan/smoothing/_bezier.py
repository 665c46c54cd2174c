"""Numba kernels for Bezier pieces of any (small) degree: points, derivatives, curvature, length.

Control points are ``(n+1, 2)`` float64 arrays; parameters ``t`` in [0, 1].
Evaluation is de Casteljau's algorithm (numerically stable); derivatives are the
de Casteljau evaluation of the hodograph's control points.
"""

from __future__ import annotations

import math

import numpy as np

from usvplan._tiered import tiered

__all__ = [
    "arc_length",
    "casteljau",
    "curvature",
    "derivatives",
    "end_curvatures",
    "end_tangents",
    "max_abs_curvature",
    "points",
    "sample_chain",
]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X = np.ascontiguousarray(0.5 * (_GL_X + 1.0))
_GL_W = np.ascontiguousarray(0.5 * _GL_W)


@tiered(cache=True, inline="always")
def casteljau(
    c: np.ndarray, start: int, stop: int, t: float, work: np.ndarray
) -> tuple[float, float]:
    """De Casteljau at ``t`` of the control points ``c[start:stop]`` in ``work`` (no allocation)."""
    m = stop - start
    for k in range(m):
        work[k, 0] = c[start + k, 0]
        work[k, 1] = c[start + k, 1]
    for r in range(1, m):
        for k in range(m - r):
            work[k, 0] = (1.0 - t) * work[k, 0] + t * work[k + 1, 0]
            work[k, 1] = (1.0 - t) * work[k, 1] + t * work[k + 1, 1]
    return work[0, 0], work[0, 1]


@tiered(cache=True)
def points(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``(len(t), 2)`` points of the Bezier curve with control points ``c``."""
    out = np.empty((t.shape[0], 2))
    work = np.empty_like(c)
    for i in range(t.shape[0]):
        out[i, 0], out[i, 1] = casteljau(c, 0, c.shape[0], t[i], work)
    return out


@tiered(cache=True)
def _hodograph(c: np.ndarray) -> np.ndarray:
    n = c.shape[0] - 1
    d = np.empty((max(n, 1), 2))
    if n == 0:
        d[0, 0] = 0.0
        d[0, 1] = 0.0
        return d
    for k in range(n):
        d[k, 0] = n * (c[k + 1, 0] - c[k, 0])
        d[k, 1] = n * (c[k + 1, 1] - c[k, 1])
    return d


@tiered(cache=True)
def derivatives(c: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives, each ``(len(t), 2)``."""
    d1c = _hodograph(c)
    d2c = _hodograph(d1c) if c.shape[0] > 2 else np.zeros((1, 2))
    return points(d1c, t), points(d2c, t)


@tiered(cache=True)
def curvature(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Signed curvature (paper Eq. 9); at a vanishing speed, the limit from inside."""
    d1, d2 = derivatives(c, t)
    out = np.empty(t.shape[0])
    for i in range(t.shape[0]):
        s2 = d1[i, 0] ** 2 + d1[i, 1] ** 2
        if s2 > 1e-24:
            out[i] = (d1[i, 0] * d2[i, 1] - d1[i, 1] * d2[i, 0]) / s2**1.5
            continue
        tt = np.empty(1)
        tt[0] = min(1.0, t[i] + 1e-6) if t[i] < 0.5 else max(0.0, t[i] - 1e-6)
        e1, e2 = derivatives(c, tt)
        s2 = e1[0, 0] ** 2 + e1[0, 1] ** 2
        out[i] = (e1[0, 0] * e2[0, 1] - e1[0, 1] * e2[0, 0]) / s2**1.5 if s2 > 0 else 0.0
    return out


@tiered(cache=True)
def _arc_length(c: np.ndarray, gx: np.ndarray, gw: np.ndarray) -> float:
    if c.shape[0] == 2:
        return math.hypot(c[1, 0] - c[0, 0], c[1, 1] - c[0, 1])
    d1c = _hodograph(c)
    work = np.empty_like(d1c)
    total = 0.0
    for a in range(4):  # 4 sub-intervals x 16 Gauss-Legendre nodes
        for k in range(gx.shape[0]):
            vx, vy = casteljau(d1c, 0, d1c.shape[0], (a + gx[k]) / 4.0, work)
            total += gw[k] * math.hypot(vx, vy) / 4.0
    return total


def arc_length(c: np.ndarray) -> float:
    """Arc length (exact for segments, 64-node Gauss-Legendre otherwise)."""
    return float(_arc_length(c, _GL_X, _GL_W))


# -- a whole chain at once --------------------------------------------------------
# A chain is packed as ``ctrl`` ((sum of n_i + 1), 2) with piece ``i`` at rows
# ``offsets[i]:offsets[i + 1]``: one numba call instead of a Python loop of several
# calls per piece (a G2 path on a large map has hundreds of pieces).


@tiered(cache=True)
def _unit_grid(n: int) -> np.ndarray:
    """``n`` parameters from 0 to 1, the values of ``np.linspace(0, 1, n)``."""
    t = np.empty(n)
    step = 1.0 / (n - 1)
    for j in range(n):
        t[j] = j * step
    t[n - 1] = 1.0
    return t


@tiered(cache=True)
def sample_chain(
    ctrl: np.ndarray, offsets: np.ndarray, counts: np.ndarray, g1: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Points and signed curvature of every piece at ``counts[i]`` parameter-uniform
    samples, consecutive pieces sharing their joint sample.

    At a joint the point is the next piece's start and the curvature the
    larger-magnitude side's, or ``nan`` where ``g1[joint]`` is false (a corner).
    """
    n_pieces = offsets.shape[0] - 1
    total = 1
    for i in range(n_pieces):
        total += counts[i] - 1
    pts = np.empty((total, 2))
    kap = np.empty(total)
    pos = 0
    for i in range(n_pieces):
        c = ctrl[offsets[i] : offsets[i + 1]]
        n = counts[i]
        t = _unit_grid(n)
        p = points(c, t)
        k = np.zeros(n) if c.shape[0] == 2 else curvature(c, t)
        if i > 0:
            pos -= 1  # the joint: the previous piece's last sample is replaced
            prev = kap[pos]
            if not g1[i - 1]:
                k[0] = np.nan
            elif np.isfinite(prev) and abs(prev) > abs(k[0]):
                k[0] = prev
        for j in range(n):
            pts[pos, 0] = p[j, 0]
            pts[pos, 1] = p[j, 1]
            kap[pos] = k[j]
            pos += 1
    return pts, kap


@tiered(cache=True)
def max_abs_curvature(ctrl: np.ndarray, offsets: np.ndarray, t: np.ndarray) -> float:
    """Largest |curvature| of the curved pieces at parameters ``t`` (0 for segments)."""
    best = 0.0
    for i in range(offsets.shape[0] - 1):
        c = ctrl[offsets[i] : offsets[i + 1]]
        if c.shape[0] > 2:
            k = curvature(c, t)
            for j in range(k.shape[0]):
                best = max(best, abs(k[j]))
    return best


@tiered(cache=True)
def end_curvatures(ctrl: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """``(pieces, 2)``: signed curvature at t = 0 and t = 1 of every piece."""
    out = np.zeros((offsets.shape[0] - 1, 2))
    ends = np.array([0.0, 1.0])
    for i in range(offsets.shape[0] - 1):
        c = ctrl[offsets[i] : offsets[i + 1]]
        if c.shape[0] > 2:
            k = curvature(c, ends)
            out[i, 0] = k[0]
            out[i, 1] = k[1]
    return out


@tiered(cache=True)
def _end_tangent(c: np.ndarray, at_end: bool) -> tuple[float, float]:
    """Unit tangent at t = 0 or t = 1: the first control-point difference longer than
    ``1e-12 (1 + |end point|)`` from that end; (0, 0) for a piece that is a point."""
    m = c.shape[0]
    k0 = m - 1 if at_end else 0
    fx, fy = c[k0, 0], c[k0, 1]
    scale = 1e-12 * (1.0 + max(abs(fx), abs(fy)))
    for q in range(1, m):
        k = m - 1 - q if at_end else q
        vx, vy = c[k, 0] - fx, c[k, 1] - fy
        n = math.hypot(vx, vy)
        if n > scale:
            return (-vx / n, -vy / n) if at_end else (vx / n, vy / n)
    return 0.0, 0.0


@tiered(cache=True)
def end_tangents(ctrl: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """``(pieces, 4)``: unit tangent at t = 0 (columns 0-1) and t = 1 (2-3) of every piece."""
    out = np.empty((offsets.shape[0] - 1, 4))
    for i in range(offsets.shape[0] - 1):
        c = ctrl[offsets[i] : offsets[i + 1]]
        out[i, 0], out[i, 1] = _end_tangent(c, False)
        out[i, 2], out[i, 3] = _end_tangent(c, True)
    return out
