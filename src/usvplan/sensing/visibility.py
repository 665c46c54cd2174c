"""Line-of-sight tests of a sensor: range, field of view, the map and other discs.

All functions are vectorised over the movers; positions in metres, angles in radians.
"""

from __future__ import annotations

import math

import numpy as np

from usvplan.maps.grid import GridMap

__all__ = ["blocked_by_discs", "blocked_by_map", "in_view"]

_SAMPLES = 1 << 20
"""Samples (or disc-line pairs) held at once: the memory of one block is a few tens of MB."""


def in_view(
    own: np.ndarray, heading: float, points: np.ndarray, max_range: float, field_of_view: float
) -> np.ndarray:
    """Whether each point (n, 2) [m] is within ``max_range`` [m] of ``own`` and within
    half of ``field_of_view`` [rad] of ``heading`` [rad] either side.

    >>> in_view(np.zeros(2), 0.0, np.array([[1.0, 0.0], [-1.0, 0.0], [5.0, 0.0]]),
    ...         2.0, math.pi).tolist()
    [True, False, False]
    """
    d = points - own[None, :]
    near = np.hypot(d[:, 0], d[:, 1]) <= max_range
    if field_of_view >= 2.0 * math.pi:
        return near
    bearing = np.arctan2(d[:, 1], d[:, 0]) - heading
    off = np.abs((bearing + math.pi) % (2.0 * math.pi) - math.pi)
    return near & (off <= 0.5 * field_of_view)


def blocked_by_map(grid: GridMap, own: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Whether the sight line from ``own`` to each point (n, 2) [m] crosses a blocked cell.

    The segment is sampled every quarter cell (both ends excluded: the sensor's own
    cell and the target's); a sample outside the map counts as blocked.

    >>> g = GridMap(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool))
    >>> blocked_by_map(g, np.array([0.5, 1.5]), np.array([[2.5, 1.5], [0.5, 0.2]])).tolist()
    [True, False]
    """
    n = len(points)
    out = np.ones(n, dtype=bool)
    d = points - own[None, :]
    length = np.hypot(d[:, 0], d[:, 1])
    # a sight line longer than the map's diagonal leaves the map: blocked, not sampled
    diagonal = math.hypot(grid.width, grid.height) * grid.resolution
    short = np.flatnonzero(length <= diagonal)
    if short.size == 0:
        return out
    k = max(2, math.ceil(float(length[short].max()) / (0.25 * grid.resolution)) + 1)
    s = np.linspace(0.0, 1.0, k)[1:-1]  # (k - 2,) fractions along each segment
    occ = grid.occupancy
    chunk = max(1, _SAMPLES // k)  # bounded memory: at most _SAMPLES samples at once
    for lo in range(0, short.size, chunk):
        idx = short[lo : lo + chunk]
        samples = own[None, None, :] + s[None, :, None] * d[idx, None, :]  # (m, k - 2, 2)
        cells = np.floor((samples - np.asarray(grid.origin)) / grid.resolution).astype(np.int64)
        inside = grid.in_bounds(cells)
        cx = np.clip(cells[..., 0], 0, grid.width - 1)
        cy = np.clip(cells[..., 1], 0, grid.height - 1)
        out[idx] = (~inside | occ[cy, cx]).any(axis=1)
    return out


def blocked_by_discs(own: np.ndarray, points: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Whether the sight line from ``own`` to each disc's centre passes through another,
    nearer disc (centres ``points`` (n, 2) [m], ``radii`` (n,) [m]).

    >>> blocked_by_discs(np.zeros(2), np.array([[2.0, 0.0], [4.0, 0.1], [0.0, 3.0]]),
    ...                  np.full(3, 0.5)).tolist()
    [False, True, False]
    """
    n = len(points)
    out = np.zeros(n, dtype=bool)
    if n < 2:
        return out
    d = points - own[None, :]  # (n, 2): sight line j
    length2 = np.maximum((d * d).sum(axis=1), 1e-300)
    chunk = max(1, _SAMPLES // n)  # bounded memory: sight lines in blocks
    for lo in range(0, n, chunk):
        dj = d[lo : lo + chunk]  # (m, 2)
        # foot of disc i's centre on sight line j, as a fraction of that line
        u = (d[:, None, :] * dj[None, :, :]).sum(axis=2) / length2[None, lo : lo + chunk]
        foot = u[:, :, None] * dj[None, :, :]
        gap = np.hypot(*np.moveaxis(d[:, None, :] - foot, -1, 0))  # (i, j)
        nearer = length2[:, None] < length2[None, lo : lo + chunk]  # i nearer than j: not j
        cover = (gap < radii[:, None]) & (u > 0.0) & (u < 1.0) & nearer
        out[lo : lo + chunk] = cover.any(axis=0)
    return out
