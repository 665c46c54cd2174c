"""The narrowest passage on the best route: a widest-path (bottleneck) search.

The clearance field of a :class:`~usvplan.maps.grid.GridMap` is exact at cell
centres and 1-Lipschitz in between, so a 4-connected chain of cell centres whose
clearances are all at least ``c`` keeps at least ``c - resolution / 2`` everywhere
on the straight segments between them. :func:`bottleneck_clearance` finds the
largest ``c`` for which start and goal are joined by such a chain (the maximin
path value, found exactly by bisection over the field's distinct values with a
connected-component labelling per probe).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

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
    values = np.unique(field[(field > 0) & (field <= cap)])
    lo, hi = 0, len(values) - 1  # invariant: values[lo - 1] joins (or lo == 0)
    best = 0.0
    while lo <= hi:
        mid = (lo + hi) // 2
        labels, _ = ndimage.label(field >= values[mid])
        if labels[sy, sx] != 0 and labels[sy, sx] == labels[gy, gx]:
            best = float(values[mid])
            lo = mid + 1
        else:
            hi = mid - 1
    return best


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
