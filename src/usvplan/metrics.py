"""Path metrics (SPEC section 6): pure functions on ``(N, 2)`` arrays.

Lengths are in the units of the input (metres for world paths, cells for cell
paths). Angles are radians unless a name ends in ``_deg``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["polyline_length", "turning_points"]


def polyline_length(points: np.ndarray) -> float:
    """Sum of segment lengths of an ``(N, 2)`` polyline.

    Examples
    --------
    >>> polyline_length(np.array([[0, 0], [3, 4], [3, 5]]))
    6.0
    """
    p = np.asarray(points, dtype=float)
    if len(p) < 2:
        return 0.0
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def turning_points(points: np.ndarray, tol: float = 1e-9) -> int:
    """Number of interior nodes where the polyline's direction changes.

    Repeated points are ignored. Two consecutive segments count as one direction
    when their cross product is within ``tol`` times the product of their lengths
    and they point the same way.

    Examples
    --------
    >>> turning_points(np.array([[0, 0], [1, 1], [2, 2], [3, 2], [4, 2], [4, 3]]))
    2
    """
    p = np.asarray(points, dtype=float)
    if len(p) < 3:
        return 0
    seg = np.diff(p, axis=0)
    seg = seg[np.hypot(*seg.T) > 0]
    if len(seg) < 2:
        return 0
    a, b = seg[:-1], seg[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    scale = np.hypot(*a.T) * np.hypot(*b.T)
    straight = (np.abs(cross) <= tol * scale) & (dot > 0)
    return int((~straight).sum())
