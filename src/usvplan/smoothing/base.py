"""The smoother contract: a polyline and a map in, a :class:`SmoothResult` out.

Every smoother (``prune``, ``bezier_paper``, ``g2``) is built from one frozen
parameter dataclass and answers any number of calls::

    result = SMOOTHERS.make({"type": "g2", "r_min": 2.0}).smooth(polyline, grid)

``polyline`` is ``(N, 2)`` world coordinates [m], start first. The result holds
the curve as a :class:`~usvplan.smoothing.curve.PiecewiseBezier` (which can
sample itself), dense samples with their signed curvature (paper Eq. 9), the
polyline the curve was built from (its nodes are the ones the paper counts as
turning points) and an ``info`` dict of diagnostics (repaired corners, sharp
corners, clearance).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.params import Params
from usvplan.smoothing.curve import PiecewiseBezier

__all__ = [
    "SmoothResult",
    "Smoother",
    "as_polyline",
    "piece_clearance_bound",
    "piece_keeps_clearance",
]


@dataclasses.dataclass(frozen=True, eq=False)
class SmoothResult:
    """What a smoother returns.

    Attributes
    ----------
    curve : PiecewiseBezier
        The smoothed path, world coordinates [m].
    points : numpy.ndarray
        ``(K, 2)`` dense samples of ``curve`` [m], first = start, last = goal.
    curvature : numpy.ndarray
        ``(K,)`` signed curvature [1/m] at ``points`` (positive = turning left);
        ``nan`` where the curve has a corner (a sharp polyline vertex).
    polyline : numpy.ndarray
        ``(M, 2)`` the polyline the curve was built from [m].
    info : Mapping
        Smoother-specific diagnostics.
    """

    curve: PiecewiseBezier
    points: np.ndarray
    curvature: np.ndarray
    polyline: np.ndarray
    info: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def length(self) -> float:
        """Arc length of the curve [m]."""
        return self.curve.length()


@runtime_checkable
class Smoother(Protocol):
    """Protocol every registered smoother follows."""

    name: ClassVar[str]
    params: Params

    def smooth(self, polyline: np.ndarray, grid: GridMap | np.ndarray) -> SmoothResult:
        """Smooth an ``(N, 2)`` world polyline [m] on ``grid``."""
        ...


def as_polyline(points: np.ndarray) -> np.ndarray:
    """Validate an ``(N, 2)`` finite float polyline with N >= 1 (returns a float copy).

    Consecutive repeated points are dropped (they carry no direction).

    Examples
    --------
    >>> as_polyline([[0, 0], [0, 0], [1, 0]]).tolist()
    [[0.0, 0.0], [1.0, 0.0]]
    """
    p = np.array(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
        raise ParameterError(f"polyline must have shape (N, 2) with N >= 1, got {p.shape}")
    if not np.isfinite(p).all():
        raise ParameterError("polyline contains non-finite coordinates")
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.any(np.diff(p, axis=0) != 0.0, axis=1)
    return np.ascontiguousarray(p[keep])


def _describe_info(info: Mapping[str, Any]) -> dict[str, Any]:
    """JSON-friendly copy of an info mapping (arrays become lists)."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        out[key] = value.tolist() if isinstance(value, np.ndarray) else value
    return out


def piece_clearance_bound(
    grid: GridMap, ctrl: np.ndarray, step: float, need: float = -np.inf
) -> float:
    """Certified lower bound [m] on the clearance of one Bezier piece ``ctrl`` [m].

    The piece is sampled so that consecutive samples are at most ``step`` [m]
    apart along the curve; clearance is 1-Lipschitz, so every point of the
    curve is at least ``min(sample clearance) - step / 2`` from land. A straight
    piece is measured exactly (segment-to-square geometry). With ``need`` given
    the scan may stop at the first sample proving the bound is below ``need``
    (the value returned is then some bound below ``need``).

    Examples
    --------
    >>> g = GridMap(np.zeros((4, 4), dtype=bool))
    >>> piece_clearance_bound(g, np.array([[0.5, 2.0], [3.5, 2.0]]), 0.05)
    0.5
    >>> b = piece_clearance_bound(g, np.array([[1.0, 1.0], [2.0, 3.0], [3.0, 1.0]]), 0.01)
    >>> 0.995 <= b <= 1.0
    True
    """
    from usvplan.smoothing._geometry import bezier_clearance_bound, segment_clearance

    c = np.asarray(ctrl, dtype=float)
    q = np.ascontiguousarray(grid.world_to_grid(c), dtype=np.float64)
    res = grid.resolution
    if len(c) == 2:
        cap = float(grid.clearance(c).min()) / res
        return (
            float(segment_clearance(grid.occupancy, q[0, 0], q[0, 1], q[1, 0], q[1, 1], cap)) * res
        )
    left, right = grid.row_tables
    need_cells = need / res if np.isfinite(need) else -1e300
    return float(bezier_clearance_bound(left, right, q, step / res, need_cells)) * res


def piece_keeps_clearance(grid: GridMap, ctrl: np.ndarray, need: float) -> bool:
    """Whether a Bezier piece ``ctrl`` [m] keeps clearance ``>= need`` [m] everywhere.

    Exact for straight pieces (segment-to-square geometry); certified by
    sphere tracing for curves (conservative by 1e-3 cells), see
    :func:`usvplan.smoothing._geometry.bezier_keeps_clearance`.

    Examples
    --------
    >>> g = GridMap(np.zeros((4, 4), dtype=bool))
    >>> piece_keeps_clearance(g, np.array([[1.0, 1.0], [2.0, 3.0], [3.0, 1.0]]), 0.99)
    True
    >>> piece_keeps_clearance(g, np.array([[1.0, 1.0], [2.0, 3.0], [3.0, 1.0]]), 1.01)
    False
    """
    from usvplan.smoothing._geometry import bezier_keeps_clearance, segment_clear

    c = np.asarray(ctrl, dtype=float)
    q = np.ascontiguousarray(grid.world_to_grid(c), dtype=np.float64)
    res = grid.resolution
    if len(c) == 2:
        return bool(segment_clear(grid.occupancy, q[0, 0], q[0, 1], q[1, 0], q[1, 1], need / res))
    left, right = grid.row_tables
    return bool(bezier_keeps_clearance(left, right, q, need / res, 1e-3))
