"""Exact Euclidean distance from points to the union of obstacle squares.

Two exact methods, cross-checked in the tests:

* :func:`centre_clearance_field` — at every cell centre, with scipy's Euclidean
  distance transform on the half-cell lattice. The nearest point of the obstacle
  region seen from a cell centre is a square's corner or the midpoint of the edge
  facing it, and both lie on the half-cell lattice, so the transform is exact there.
* :func:`point_clearance` — at arbitrary points, with a numba row scan over per-row
  nearest-obstacle tables: in each row the nearest square is the first obstacle to
  the left or to the right, and rows are visited outward until the vertical gap
  alone exceeds the best distance found.

Distances are in cells; cells outside the map count as obstacles.
"""

from __future__ import annotations

import numba
import numpy as np
from scipy import ndimage

__all__ = ["centre_clearance_field", "point_clearance", "row_neighbour_tables"]


def centre_clearance_field(occupancy: np.ndarray) -> np.ndarray:
    """Distance [cells] from each cell centre to the nearest obstacle square.

    Obstacle cells get 0. ``occupancy`` is ``(H, W)`` bool, row index = y.
    """
    padded = np.pad(occupancy, 1, constant_values=True)
    h, w = padded.shape
    centres = np.zeros((2 * h + 1, 2 * w + 1), dtype=bool)
    centres[1::2, 1::2] = padded
    # Every lattice point of a closed obstacle square (centre, edge midpoints, corners).
    features = ndimage.binary_dilation(centres, structure=np.ones((3, 3), dtype=bool))
    lattice = ndimage.distance_transform_edt(~features)
    field = 0.5 * lattice[3:-3:2, 3:-3:2]
    return np.ascontiguousarray(field)


def row_neighbour_tables(occupancy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the nearest obstacle column at or left of / right of each column.

    ``left[y, x]`` is the largest obstacle column ``<= x`` (``-1`` = the map's left
    border), ``right[y, x]`` the smallest ``>= x`` (``W`` = the right border).
    """
    w = occupancy.shape[1]
    cols = np.arange(w, dtype=np.int32)
    marked = np.where(occupancy, cols, np.int32(-1))
    left = np.maximum.accumulate(marked, axis=1).astype(np.int32)
    marked_r = np.where(occupancy, cols, np.int32(w))
    right = np.minimum.accumulate(marked_r[:, ::-1], axis=1)[:, ::-1].astype(np.int32)
    return np.ascontiguousarray(left), np.ascontiguousarray(right)


@numba.njit(cache=True, inline="always")
def _gap(p: float, cell: int, target: int) -> float:
    """Distance along one axis from coordinate ``p`` (in cell ``cell``) to cell ``target``."""
    if target == cell:
        return 0.0
    if target < cell:
        return p - (target + 1.0)
    return target - p


@numba.njit(cache=True)
def clearance_at(left: np.ndarray, right: np.ndarray, px: float, py: float, cap: float) -> float:
    """Exact distance [cells] from point (px, py) to the obstacles, capped at ``cap``."""
    h, w = left.shape
    qx = int(np.floor(px))
    qy = int(np.floor(py))
    if qx < 0 or qy < 0 or qx >= w or qy >= h:
        return 0.0
    best = cap * cap
    # Rows below and above, outward; rows -1 and h are the map border (all blocked).
    for direction in (0, 1):
        yc = qy if direction == 0 else qy + 1
        while True:
            dy = _gap(py, qy, yc)
            if dy * dy >= best:
                break
            if yc < 0 or yc >= h:
                best = min(best, dy * dy)
                break
            lx = left[yc, qx]
            dx = _gap(px, qx, lx) if lx >= 0 else px
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
            rx = right[yc, qx]
            dx = _gap(px, qx, rx) if rx < w else w - px
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
            if best == 0.0:
                return 0.0
            yc = yc - 1 if direction == 0 else yc + 1
    return np.sqrt(best)


@numba.njit(cache=True)
def point_clearance(
    left: np.ndarray, right: np.ndarray, points: np.ndarray, cap: float
) -> np.ndarray:
    """Vectorised :func:`clearance_at` over an ``(N, 2)`` array of points in cells."""
    out = np.empty(points.shape[0])
    for i in range(points.shape[0]):
        out[i] = clearance_at(left, right, points[i, 0], points[i, 1], cap)
    return out
