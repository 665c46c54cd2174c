"""Node optimisation (paper section 2.3, SPEC section 4) — "improvement 2".

1. Remove every interior node collinear with its two neighbours (an exact
   integer cross-product test on grid paths).
2. Then sweep deterministically from the start, repeatedly until nothing
   changes: delete node ``n_j`` when the segment ``n_{j-1} n_{j+1}`` keeps an
   exact Euclidean clearance ``>= safe_radius`` from every obstacle square (the
   paper's two parallel lines at +-0.4 cells; the map border counts as land).
   After a deletion the same position is tried again with the new neighbour.

Each deletion replaces two segments by one, so the result is never longer
than the input; every new segment keeps the safe radius, so the result's
clearance is at least ``min(safe_radius, clearance of the input)``.

Units: ``safe_radius`` is in metres (``GridMap.resolution`` converts it to
cells); the paper's 0.4 cells is the default 0.4 m on its 1 m grids.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numpy as np

from usvplan._tiered import tiered
from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap, as_gridmap
from usvplan.params import Params, param
from usvplan.smoothing._geometry import segment_clear
from usvplan.smoothing.base import SmoothResult, as_polyline
from usvplan.smoothing.curve import PiecewiseBezier

__all__ = ["Prune", "PruneParams", "prune_cells", "prune_polyline", "remove_collinear"]


@dataclasses.dataclass(frozen=True)
class PruneParams(Params):
    """Parameters of node optimisation."""

    safe_radius: float = param(
        0.4,
        unit="m",
        low=0.0,
        doc="clearance every shortcut segment must keep from obstacle squares "
        "(paper: 0.4 cells on a 1 m grid)",
    )
    max_sweeps: int = param(1000, low=1, doc="upper bound on deletion sweeps (never reached)")


@tiered(cache=True)
def _collinear_keep_int(cells: np.ndarray) -> np.ndarray:
    """Mask of nodes to keep: exact integer test, reversals are kept."""
    n = cells.shape[0]
    keep = np.ones(n, dtype=np.bool_)
    last = 0  # index of the last kept node
    for j in range(1, n - 1):
        ax = cells[j, 0] - cells[last, 0]
        ay = cells[j, 1] - cells[last, 1]
        bx = cells[j + 1, 0] - cells[j, 0]
        by = cells[j + 1, 1] - cells[j, 1]
        if ax * by - ay * bx == 0 and ax * bx + ay * by > 0:
            keep[j] = False
        else:
            last = j
    return keep


def remove_collinear(points: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Drop interior nodes collinear with their neighbours (same direction).

    Integer input uses an exact integer test; float input counts a node as
    collinear when the cross product is within ``tol`` times the product of the
    two segment lengths.

    Examples
    --------
    >>> remove_collinear(np.array([[0, 0], [1, 1], [2, 2], [3, 2], [4, 2]])).tolist()
    [[0, 0], [2, 2], [4, 2]]
    """
    p = np.asarray(points)
    if len(p) < 3:
        return p.copy()
    if np.issubdtype(p.dtype, np.integer):
        return p[_collinear_keep_int(np.ascontiguousarray(p, dtype=np.int64))]
    q = np.asarray(p, dtype=float)
    keep = np.ones(len(q), dtype=bool)
    last = 0
    for j in range(1, len(q) - 1):
        a = q[j] - q[last]
        b = q[j + 1] - q[j]
        cross = a[0] * b[1] - a[1] * b[0]
        scale = np.hypot(*a) * np.hypot(*b)
        if abs(cross) <= tol * scale and float(a @ b) > 0:
            keep[j] = False
        else:
            last = j
    return q[keep]


@tiered(cache=True)
def _prune_kernel(occ: np.ndarray, pts: np.ndarray, r: float, max_sweeps: int) -> np.ndarray:
    """Deterministic line-of-sight deletion on continuous cell coordinates."""
    n = pts.shape[0]
    nxt = np.arange(1, n + 1)
    prv = np.arange(-1, n - 1)
    alive = n
    for _ in range(max_sweeps):
        changed = False
        j = nxt[0]
        while j < n - 1:
            a = prv[j]
            b = nxt[j]
            if segment_clear(occ, pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1], r):
                # delete j; retry position with the new middle node b
                nxt[a] = b
                prv[b] = a
                alive -= 1
                changed = True
                j = b
            else:
                j = b
        if not changed:
            break
    keep = np.zeros(n, dtype=np.bool_)
    i = 0
    while i < n:
        keep[i] = True
        i = nxt[i]
    return keep


def prune_cells(
    cells: np.ndarray, grid: GridMap | np.ndarray, safe_radius: float = 0.4
) -> np.ndarray:
    """Node optimisation of an integer cell path; returns the kept cells ``(M, 2)``.

    Parameters
    ----------
    cells : (N, 2) int array
        Cells ``(x, y)`` from start to goal (path nodes are cell centres).
    grid : GridMap or bool array
        The map; cells outside it are obstacles.
    safe_radius : float
        Clearance [m] each shortcut segment keeps from every obstacle square.

    Examples
    --------
    >>> occ = np.zeros((3, 5), dtype=bool); occ[2, 2] = True
    >>> path = np.array([[0, 0], [1, 1], [2, 1], [3, 1], [4, 0]])
    >>> prune_cells(path, occ).tolist()  # (0,0)-(4,0) is 0.5 from the border: clear
    [[0, 0], [4, 0]]
    >>> prune_cells(path, occ, safe_radius=0.6).tolist()
    [[0, 0], [1, 1], [3, 1], [4, 0]]
    """
    g = as_gridmap(grid)
    c = np.ascontiguousarray(np.asarray(cells), dtype=np.int64)
    if c.ndim != 2 or c.shape[1] != 2:
        raise ParameterError(f"cells must have shape (N, 2), got {c.shape}")
    if len(c) < 3:
        return c.copy()
    c = remove_collinear(c)
    if len(c) < 3:
        return c
    keep = _prune_kernel(g.occupancy, c + 0.5, safe_radius / g.resolution, 1000)
    return c[keep]


def prune_polyline(
    points: np.ndarray, grid: GridMap | np.ndarray, safe_radius: float = 0.4, max_sweeps: int = 1000
) -> np.ndarray:
    """Node optimisation of a world polyline [m]; returns the kept nodes ``(M, 2)``.

    Nodes that are cell centres use the exact integer collinearity test; other
    points the float test of :func:`remove_collinear`.

    Examples
    --------
    >>> occ = np.zeros((3, 5), dtype=bool)
    >>> prune_polyline(np.array([[0.5, 0.5], [1.5, 1.5], [2.5, 1.5], [4.5, 0.5]]), occ).tolist()
    [[0.5, 0.5], [4.5, 0.5]]
    """
    g = as_gridmap(grid)
    p = as_polyline(points)
    if len(p) < 3:
        return p
    q = g.world_to_grid(p)
    centred = q - 0.5
    if np.abs(centred - np.round(centred)).max() < 1e-9:
        ints = remove_collinear(np.round(centred).astype(np.int64))
        q = ints + 0.5
    else:
        q = remove_collinear(q)
    if len(q) < 3:
        return g.grid_to_world(q)
    q = np.ascontiguousarray(q, dtype=np.float64)
    keep = _prune_kernel(g.occupancy, q, safe_radius / g.resolution, max_sweeps)
    return g.grid_to_world(q[keep])


class Prune:
    """Smoother ``prune``: node optimisation only (the curve is the pruned polyline)."""

    name: ClassVar[str] = "prune"
    Params = PruneParams

    def __init__(self, params: PruneParams | None = None) -> None:
        self.params = params or PruneParams()

    def prune_cells(self, cells: np.ndarray, grid: GridMap | np.ndarray) -> np.ndarray:
        """The kept cells of a path of cells (:func:`prune_cells`: exact integer test, no curve)."""
        return prune_cells(cells, grid, self.params.safe_radius)

    def smooth(self, polyline: np.ndarray, grid: GridMap | np.ndarray) -> SmoothResult:
        """Prune ``polyline`` (world [m]) on ``grid``."""
        g = as_gridmap(grid)
        nodes = prune_polyline(polyline, g, self.params.safe_radius, self.params.max_sweeps)
        curve = PiecewiseBezier.from_polyline(nodes)
        curvature = np.zeros(len(nodes))
        curvature[1:-1] = np.nan  # every kept interior node is a corner
        return SmoothResult(curve, nodes, curvature, nodes, {"nodes_in": len(polyline)})
