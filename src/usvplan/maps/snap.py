"""Moving a query's end off land: the nearest free cell connected to the other end.

A position typed from a chart, or a port's listed coordinates, often falls on a
quay, on the shore cell that the rasteriser blocks because the shoreline passes
through it, or a few metres inland. :func:`snap_ends` moves such an end to the
nearest free cell of the component (4-connected, so connected under every corner
rule) that holds the other end, and no farther than a limit: an end farther from
that water than the limit is refused, not moved (Madrid is not a harbour).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import ndimage

from usvplan.maps.grid import GridMap

__all__ = ["Snap", "nearest_water", "snap_ends"]


@dataclasses.dataclass(frozen=True)
class Snap:
    """Where an end went: ``cell`` (x, y), ``distance`` [m] from the cell given
    (centre to centre; 0 when it was free), ``moved``."""

    cell: tuple[int, int]
    distance: float

    @property
    def moved(self) -> bool:
        return self.distance > 0.0


def nearest_water(
    grid: GridMap, cell: tuple[int, int], limit: float, component: np.ndarray | None = None
) -> Snap | None:
    """The free cell nearest ``cell`` within ``limit`` [m] (in ``component``, a
    boolean mask, when given), or ``None`` when there is none that near.

    Only a window of ``limit`` around the cell is searched, so the cost is bounded
    by the limit, not by the map.

    Examples
    --------
    >>> grid = GridMap(np.array([[0, 1, 1, 1]], dtype=bool), resolution=10.0)
    >>> nearest_water(grid, (3, 0), 40.0)
    Snap(cell=(0, 0), distance=30.0)
    >>> nearest_water(grid, (3, 0), 25.0) is None
    True
    """
    free = ~grid.occupancy if component is None else component
    x, y = cell
    if free[y, x]:
        return Snap((x, y), 0.0)
    r = int(min(math.floor(limit / grid.resolution), max(grid.width, grid.height)))
    x0, y0 = max(0, x - r), max(0, y - r)
    window = free[y0 : y + r + 1, x0 : x + r + 1]
    if r < 1 or not window.any():
        return None
    dist, (iy, ix) = ndimage.distance_transform_edt(~window, return_indices=True)
    wx, wy = x - x0, y - y0
    metres = float(dist[wy, wx]) * grid.resolution
    if metres > limit:
        return None
    return Snap((int(ix[wy, wx]) + x0, int(iy[wy, wx]) + y0), metres)


def snap_ends(
    grid: GridMap, start: tuple[int, int], goal: tuple[int, int], limits: tuple[float, float]
) -> tuple[Snap | None, Snap | None]:
    """``(start, goal)`` moved onto water connected to each other, each within its
    limit [m] (``0``: not moved); ``None`` for an end that cannot be moved that near.

    A free end stays; a blocked end moves to the nearest free cell of the other
    end's component (both blocked: the start to its nearest water, the goal into
    that water's component).

    Examples
    --------
    A wall of land (x = 2) with water either side, and the start on land:

    >>> grid = GridMap(np.array([[0, 0, 1, 1, 0, 0]], dtype=bool), resolution=10.0)
    >>> snap_ends(grid, (3, 0), (5, 0), (50.0, 50.0))
    (Snap(cell=(4, 0), distance=10.0), Snap(cell=(5, 0), distance=0.0))
    """
    labels, _ = ndimage.label(~grid.occupancy)
    ends = [start, goal]
    snaps: list[Snap | None] = [None, None]
    free = [bool(labels[y, x]) for x, y in ends]
    order = (1, 0) if free[1] and not free[0] else (0, 1)
    for i in order:
        if free[i]:  # stays, even when cut off from the other end (then: "no path")
            snaps[i] = Snap(ends[i], 0.0)
            continue
        other = snaps[1 - i]
        ox, oy = other.cell if other is not None else ends[1 - i]
        component = labels == labels[oy, ox] if labels[oy, ox] else None
        snaps[i] = nearest_water(grid, ends[i], limits[i], component)
    return snaps[0], snaps[1]
