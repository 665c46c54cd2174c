"""The narrowest passage on the best route: a widest-path (bottleneck) search.

The clearance field of a :class:`~usvplan.maps.grid.GridMap` is exact at cell
centres and 1-Lipschitz in between, so a 4-connected chain of cell centres whose
clearances are all at least ``c`` keeps at least ``c - resolution / 2`` everywhere
on the straight segments between them. :func:`bottleneck_clearance` finds the
largest ``c`` for which start and goal are joined by such a chain (the maximin
path value, found exactly: the cells are joined widest first until start and goal
are in one set).
"""

from __future__ import annotations

import numba
import numpy as np

from usvplan.maps.grid import GridMap

__all__ = ["bottleneck_clearance", "route_clearance"]


def bottleneck_clearance(field: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """Largest ``c`` such that a 4-connected chain of cells with ``field >= c`` joins
    cells ``start`` and ``goal`` (``(x, y)``); ``0.0`` when even ``c = 0+`` fails.

    Examples
    --------
    >>> f = np.array([[3.0, 1.0, 3.0], [3.0, 2.0, 3.0], [0.0, 0.0, 0.0]])
    >>> bottleneck_clearance(f, (0, 0), (2, 0))  # around through the 2.0 cell
    2.0
    """
    sx, sy = start
    gx, gy = goal
    cap = min(float(field[sy, sx]), float(field[gy, gx]))
    if cap <= 0.0:
        return 0.0
    flat = np.ascontiguousarray(field, dtype=np.float64).ravel()
    order = np.argsort(-flat)  # widest first (the order among equals does not matter)
    w = field.shape[1]
    return float(_join_value(flat, order, w, sy * w + sx, gy * w + gx))


@numba.njit(cache=True)
def _join_value(flat: np.ndarray, order: np.ndarray, w: int, s: int, g: int) -> float:
    """Add the cells widest first, joining each to its added 4-neighbours (union-find),
    until ``s`` and ``g`` are joined: the field value of the cell that joined them is
    the largest ``c`` for which cells of ``field >= c`` connect them (all cells added by
    then are at least as wide, and without that cell's value they were apart). The
    bisection this replaced labelled the components once per probed value."""
    n = flat.shape[0]
    h = n // w
    parent = np.full(n, -1, dtype=np.int64)  # -1: not added yet
    for c in order:
        v = flat[c]
        if v <= 0.0:
            break
        parent[c] = c
        y, x = c // w, c % w
        for dy, dx in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            yy, xx = y + dy, x + dx
            if 0 <= yy < h and 0 <= xx < w and parent[yy * w + xx] >= 0:
                a, b = _root(parent, c), _root(parent, yy * w + xx)
                if a != b:
                    parent[a] = b
        if parent[s] >= 0 and parent[g] >= 0 and _root(parent, s) == _root(parent, g):
            return v
    return 0.0


@numba.njit(cache=True, inline="always")
def _root(parent: np.ndarray, c: int) -> int:
    """The representative of ``c``'s set (halving the path on the way)."""
    while parent[c] != c:
        parent[c] = parent[parent[c]]
        c = parent[c]
    return c


def route_clearance(grid: GridMap, start: np.ndarray, goal: np.ndarray) -> float:
    """Guaranteed least clearance [m] of the best route between two world points.

    ``bottleneck_clearance`` on the map's exact clearance field, less half a cell
    (the Lipschitz bound between cell centres): a disc of any radius below the
    returned value can move from ``start``'s cell centre to ``goal``'s without
    touching an obstacle.
    """
    s = tuple(int(v) for v in grid.world_to_cell(start))
    g = tuple(int(v) for v in grid.world_to_cell(goal))
    best = bottleneck_clearance(grid.clearance_field, s, g)  # type: ignore[arg-type]
    return max(0.0, best - 0.5 * grid.resolution)
