"""Numba kernels for Bezier pieces of any (small) degree: points, derivatives, curvature, length.

Control points are ``(n+1, 2)`` float64 arrays; parameters ``t`` in [0, 1].
Evaluation is de Casteljau's algorithm (numerically stable); derivatives are the
de Casteljau evaluation of the hodograph's control points.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["arc_length", "curvature", "derivatives", "points"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X = np.ascontiguousarray(0.5 * (_GL_X + 1.0))
_GL_W = np.ascontiguousarray(0.5 * _GL_W)


@numba.njit(cache=True, inline="always")
def _casteljau(c: np.ndarray, t: float, work: np.ndarray) -> tuple[float, float]:
    m = c.shape[0]
    for k in range(m):
        work[k, 0] = c[k, 0]
        work[k, 1] = c[k, 1]
    for r in range(1, m):
        for k in range(m - r):
            work[k, 0] = (1.0 - t) * work[k, 0] + t * work[k + 1, 0]
            work[k, 1] = (1.0 - t) * work[k, 1] + t * work[k + 1, 1]
    return work[0, 0], work[0, 1]


@numba.njit(cache=True)
def points(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``(len(t), 2)`` points of the Bezier curve with control points ``c``."""
    out = np.empty((t.shape[0], 2))
    work = np.empty_like(c)
    for i in range(t.shape[0]):
        out[i, 0], out[i, 1] = _casteljau(c, t[i], work)
    return out


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def derivatives(c: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives, each ``(len(t), 2)``."""
    d1c = _hodograph(c)
    d2c = _hodograph(d1c) if c.shape[0] > 2 else np.zeros((1, 2))
    return points(d1c, t), points(d2c, t)


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def _arc_length(c: np.ndarray, gx: np.ndarray, gw: np.ndarray) -> float:
    if c.shape[0] == 2:
        return math.hypot(c[1, 0] - c[0, 0], c[1, 1] - c[0, 1])
    d1c = _hodograph(c)
    work = np.empty_like(d1c)
    total = 0.0
    for a in range(4):  # 4 sub-intervals x 16 Gauss-Legendre nodes
        for k in range(gx.shape[0]):
            vx, vy = _casteljau(d1c, (a + gx[k]) / 4.0, work)
            total += gw[k] * math.hypot(vx, vy) / 4.0
    return total


def arc_length(c: np.ndarray) -> float:
    """Arc length (exact for segments, 64-node Gauss-Legendre otherwise)."""
    return float(_arc_length(c, _GL_X, _GL_W))
