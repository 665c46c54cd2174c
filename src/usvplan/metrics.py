"""Path metrics (SPEC section 6): pure functions on ``(N, 2)`` arrays.

Lengths are in the units of the input (metres for world paths, cells for cell
paths). Angles are radians unless a name ends in ``_deg``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from usvplan.errors import ParameterError

__all__ = [
    "continuity_class",
    "discrete_curvature",
    "max_abs_curvature",
    "min_clearance",
    "polyline_clearance",
    "polyline_length",
    "timing_stats",
    "total_heading_change",
    "total_heading_change_deg",
    "turning_points",
]


def _as_points(points: np.ndarray) -> np.ndarray:
    """``points`` as an ``(N, 2)`` float array (N may be 0); anything else is an error."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        if p.size == 0:
            return p.reshape(0, 2)
        raise ParameterError(f"points must have shape (N, 2), got {p.shape}")
    return p


def polyline_length(points: np.ndarray) -> float:
    """Sum of segment lengths of an ``(N, 2)`` polyline.

    Examples
    --------
    >>> polyline_length(np.array([[0, 0], [3, 4], [3, 5]]))
    6.0
    """
    p = _as_points(points)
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
    p = _as_points(points)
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


def _headings(points: np.ndarray) -> np.ndarray:
    p = _as_points(points)
    seg = np.diff(p, axis=0)
    seg = seg[np.hypot(*seg.T) > 0] if len(seg) else seg
    return np.arctan2(seg[:, 1], seg[:, 0]) if len(seg) else np.zeros(0)


def total_heading_change(points: np.ndarray) -> float:
    """Sum of absolute heading changes [rad] between consecutive segments.

    For dense samples of a smooth curve this converges to the integral of
    ``|curvature|`` along it; for a polyline it is the sum of its turning angles.

    Examples
    --------
    >>> round(total_heading_change(np.array([[0, 0], [1, 0], [1, 1], [2, 1]])), 6)
    3.141593
    """
    h = _headings(points)
    if len(h) < 2:
        return 0.0
    d = np.diff(h)
    d = (d + np.pi) % (2.0 * np.pi) - np.pi
    return float(np.abs(d).sum())


def total_heading_change_deg(points: np.ndarray) -> float:
    """:func:`total_heading_change` in degrees (for tables and plots).

    Examples
    --------
    >>> round(total_heading_change_deg(np.array([[0, 0], [1, 0], [2, 1]])), 6)
    45.0
    """
    return math.degrees(total_heading_change(points))


def discrete_curvature(points: np.ndarray) -> np.ndarray:
    """Signed Menger curvature [1/units] at every interior sample of ``(N, 2)`` points.

    The curvature of the circle through three consecutive points (positive =
    turning left); ``(N - 2,)`` values.

    Examples
    --------
    >>> t = np.linspace(0, np.pi, 7); c = np.c_[2 * np.cos(t), 2 * np.sin(t)]
    >>> discrete_curvature(c).round(6).tolist()
    [0.5, 0.5, 0.5, 0.5, 0.5]
    """
    p = _as_points(points)
    if len(p) < 3:
        return np.zeros(0)
    a, b, c = p[:-2], p[1:-1], p[2:]
    ab, bc, ca = b - a, c - b, a - c
    cross = ab[:, 0] * bc[:, 1] - ab[:, 1] * bc[:, 0]
    den = np.hypot(*ab.T) * np.hypot(*bc.T) * np.hypot(*ca.T)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(den > 0, 2.0 * cross / den, 0.0)
    return k


def max_abs_curvature(
    curvature: np.ndarray | None = None, points: np.ndarray | None = None
) -> float:
    """Largest |curvature| [1/units] of a path.

    Give analytic ``curvature`` samples (``nan`` marks a corner: the result is
    ``inf``), or a polyline ``points``: ``inf`` if it turns anywhere, else 0.

    Examples
    --------
    >>> max_abs_curvature(np.array([0.0, -0.5, 0.25]))
    0.5
    >>> max_abs_curvature(points=np.array([[0, 0], [1, 0], [2, 1]]))
    inf
    """
    if curvature is not None:
        k = np.asarray(curvature, dtype=float)
        if np.isnan(k).any():
            return math.inf
        return float(np.abs(k).max()) if len(k) else 0.0
    if points is None:
        raise ParameterError("give curvature or points")
    return math.inf if turning_points(points) > 0 else 0.0


def continuity_class(curve: Any, kink_deg: float | None = None) -> str:
    """Continuity class ``'C0'``, ``'G1'`` or ``'G2'`` of a curve.

    Parameters
    ----------
    curve : PiecewiseBezier or (N, 2) array
        A piecewise curve (exact joint analysis) or points. Points are read as a
        polyline (any turn is a corner: ``'C0'``; a straight line is ``'G2'``)
        unless ``kink_deg`` is given: then they are samples of a curve, a turn
        above ``kink_deg`` between consecutive segments is a corner, and a
        change of discrete curvature above 10 times its median step is a
        curvature jump (``'G1'``).

    Examples
    --------
    >>> continuity_class(np.array([[0, 0], [1, 0], [2, 1]]))
    'C0'
    >>> t = np.linspace(0, 1, 50); continuity_class(np.c_[t, t**3], kink_deg=5.0)
    'G2'
    """
    if hasattr(curve, "continuity"):
        return str(curve.continuity())
    p = np.asarray(curve, dtype=float)
    if kink_deg is None:
        return "C0" if turning_points(p) > 0 else "G2"
    h = _headings(p)
    if len(h) >= 2:
        d = np.abs((np.diff(h) + np.pi) % (2.0 * np.pi) - np.pi)
        if d.max() > math.radians(kink_deg):
            return "C0"
    k = discrete_curvature(p)
    if len(k) >= 3:
        jumps = np.abs(np.diff(k))
        typical = float(np.median(jumps))
        if jumps.max() > 10.0 * typical + 1e-9 * (1.0 + np.abs(k).max()):
            return "G1"
    return "G2"


def polyline_clearance(points: np.ndarray, grid: Any) -> float:
    """Exact minimum distance [m] from a world polyline to the obstacle squares.

    Segment-to-square geometry on every segment (no sampling); the map border
    counts as an obstacle.

    Examples
    --------
    >>> from usvplan.maps.grid import GridMap
    >>> occ = np.zeros((4, 6), dtype=bool); occ[2, 2] = True
    >>> polyline_clearance(np.array([[0.5, 1.5], [5.5, 1.5]]), GridMap(occ))
    0.5
    >>> round(polyline_clearance(np.array([[0.5, 0.5], [5.0, 3.5]]), GridMap(occ)), 6)
    0.0
    """
    from usvplan.maps.grid import as_gridmap
    from usvplan.smoothing.geometry import polyline_clearance_cells as _clear

    g = as_gridmap(grid)
    p = np.asarray(points, dtype=float)
    if len(p) == 0:
        return math.nan
    cap = float(np.min(g.clearance(p))) / g.resolution
    q = np.ascontiguousarray(g.world_to_grid(p), dtype=np.float64)
    return float(_clear(g.occupancy, q, cap)) * g.resolution


def min_clearance(points: np.ndarray, grid: Any, *, polyline: bool = True) -> float:
    """Minimum clearance [m] of a path: exact per segment, or at the points only.

    ``polyline=True`` treats ``points`` as a polyline (:func:`polyline_clearance`);
    ``polyline=False`` takes the exact point clearance of each sample (for dense
    curve samples, via ``GridMap.clearance``).

    Examples
    --------
    >>> from usvplan.maps.grid import GridMap
    >>> g = GridMap(np.zeros((3, 3), dtype=bool))
    >>> min_clearance(np.array([[0.5, 1.5], [1.5, 1.5]]), g, polyline=False)
    0.5
    """
    if polyline:
        return polyline_clearance(points, grid)
    from usvplan.maps.grid import as_gridmap

    return float(np.min(as_gridmap(grid).clearance(np.asarray(points, dtype=float))))


def timing_stats(fn: Callable[[], Any], runs: int = 50, warmup: int = 3) -> dict[str, float]:
    """Wall time of ``fn()`` over ``runs`` calls after ``warmup`` untimed calls.

    Returns ``{"median_s", "mean_s", "min_s", "max_s", "runs"}`` (SPEC section 6:
    the paper averages 50 runs; we report median and mean of N >= 50).

    Examples
    --------
    >>> sorted(timing_stats(lambda: None, runs=5, warmup=1))
    ['max_s', 'mean_s', 'median_s', 'min_s', 'runs']
    """
    if runs < 1 or warmup < 0:
        raise ParameterError(f"runs must be >= 1 and warmup >= 0, got {runs}, {warmup}")
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    import statistics  # here: it pulls fractions/decimal, ~10 ms of every CLI start

    return {
        "median_s": statistics.median(times),
        "mean_s": statistics.fmean(times),
        "min_s": min(times),
        "max_s": max(times),
        "runs": float(runs),
    }
