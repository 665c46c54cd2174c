"""Exact Euclidean distance from points to the union of obstacle squares.

Three exact methods, cross-checked in the tests:

* :func:`centre_clearance_field` — at every cell centre, with a separable numba
  transform in O(H W). From a cell centre, an obstacle square ``dx`` columns and
  ``dy`` rows away is at distance ``sqrt(g(dx)^2 + g(dy)^2)`` with ``g(0) = 0`` and
  ``g(n) = |n| - 1/2`` (the nearest point is the facing edge or corner). Pass 1
  finds, per row, the nearest obstacle column (``g`` is monotone, so it is the
  nearest one); pass 2 takes, per column, the lower envelope of the parabolas
  ``h[b] + (j - (b +- 1/2))^2`` (Felzenszwalb and Huttenlocher, "Distance
  Transforms of Sampled Functions", 2012). A parabola centred at ``b + 1/2`` is
  exact for rows ``b < j`` and over-estimates for ``b >= j`` (and mirrored), so
  the minimum of the two envelopes and the row's own term is exact.
* :func:`centre_clearance_field_edt` — the same field with scipy's Euclidean
  distance transform on the half-cell lattice (the nearest obstacle point seen
  from a cell centre is a corner or an edge midpoint, both on that lattice). Four
  times the points, ~8x the time and ~17x the memory; kept as the independent reference.
* :func:`point_clearance` — at arbitrary points, with a numba row scan over per-row
  nearest-obstacle tables: in each row the nearest square is the first obstacle to
  the left or to the right, and rows are visited outward until the vertical gap
  alone exceeds the best distance found.

Distances are in cells; cells outside the map count as obstacles.
"""

from __future__ import annotations

import numpy as np

from usvplan._tiered import tiered

__all__ = [
    "centre_clearance_field",
    "centre_clearance_field_edt",
    "point_clearance",
    "row_neighbour_tables",
]


def centre_clearance_field(occupancy: np.ndarray) -> np.ndarray:
    """Distance [cells] from each cell centre to the nearest obstacle square.

    Obstacle cells get 0. ``occupancy`` is ``(H, W)`` bool, row index = y.

    Examples
    --------
    >>> occ = np.zeros((3, 5), dtype=bool); occ[1, 4] = True
    >>> centre_clearance_field(occ).round(4).tolist()
    [[0.5, 0.5, 0.5, 0.5, 0.5], [0.5, 1.5, 1.5, 0.5, 0.0], [0.5, 0.5, 0.5, 0.5, 0.5]]
    """
    occ = np.ascontiguousarray(occupancy, dtype=np.bool_)
    field = _row_gap_squared(occ)
    _column_envelope(field)  # in place: squared distances
    return np.sqrt(field, out=field)


def centre_clearance_field_edt(occupancy: np.ndarray) -> np.ndarray:
    """Reference for :func:`centre_clearance_field`: scipy's EDT on the half-cell lattice."""
    padded = np.pad(occupancy, 1, constant_values=True)
    h, w = padded.shape
    centres = np.zeros((2 * h + 1, 2 * w + 1), dtype=bool)
    centres[1::2, 1::2] = padded
    # Every lattice point of a closed obstacle square (centre, edge midpoints, corners).
    from scipy import ndimage  # the reference only (tests): not on the start-up path

    features = ndimage.binary_dilation(centres, structure=np.ones((3, 3), dtype=bool))
    lattice = ndimage.distance_transform_edt(~features)
    field = 0.5 * lattice[3:-3:2, 3:-3:2]
    return np.ascontiguousarray(field)


@tiered(cache=True)
def _row_gap_squared(occ: np.ndarray) -> np.ndarray:
    """Per row, ``g(dx)^2`` to the nearest obstacle column (columns -1 and W blocked)."""
    h, w = occ.shape
    out = np.empty((h, w))
    for y in range(h):
        last = -1
        for x in range(w):
            if occ[y, x]:
                last = x
            out[y, x] = x - last  # gap to the left obstacle, in columns
        nxt = w
        for x in range(w - 1, -1, -1):
            if occ[y, x]:
                nxt = x
            gap = min(out[y, x], nxt - x)
            out[y, x] = 0.0 if gap == 0 else (gap - 0.5) * (gap - 0.5)
    return out


@tiered(cache=True)
def _envelope(f: np.ndarray, shift: float, out: np.ndarray) -> None:
    """``out[j] = min(out[j], min_b f[b] + (j - (b + shift))^2)`` over ``b`` in -1..n.

    Rows -1 and n are the map border (``f = 0``). Lower envelope of parabolas.
    """
    n = f.shape[0]
    m = n + 2
    centre = np.empty(m)
    value = np.empty(m)
    bound = np.empty(m + 1)
    k = 0
    centre[0] = -1.0 + shift
    value[0] = 0.0
    bound[0] = -np.inf
    bound[1] = np.inf
    for b in range(0, n + 1):
        q = b + shift
        fq = f[b] if b < n else 0.0
        while True:
            s = ((fq + q * q) - (value[k] + centre[k] * centre[k])) / (2.0 * (q - centre[k]))
            if s <= bound[k]:
                k -= 1
                continue
            break
        k += 1
        centre[k] = q
        value[k] = fq
        bound[k] = s
        bound[k + 1] = np.inf
    k = 0
    for j in range(n):
        while bound[k + 1] < j:
            k += 1
        d = j - centre[k]
        cand = value[k] + d * d
        if cand < out[j]:
            out[j] = cand


@tiered(cache=True)
def _column_envelope(field: np.ndarray) -> None:
    """Pass 2 in place: ``field`` holds pass 1's ``g(dx)^2``, then squared distances.

    Each column is copied to a contiguous buffer (8 bytes per row), so the whole
    transform needs one float64 array of the map's size.
    """
    h, w = field.shape
    column = np.empty(h)
    best = np.empty(h)
    for x in range(w):
        for y in range(h):
            column[y] = field[y, x]
            best[y] = column[y]  # the row's own term: obstacles in the same row
        _envelope(column, 0.5, best)
        _envelope(column, -0.5, best)
        for y in range(h):
            field[y, x] = best[y]


def row_neighbour_tables(occupancy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the nearest obstacle column at or left of / right of each column.

    ``left[y, x]`` is the largest obstacle column ``<= x`` (``-1`` = the map's left
    border), ``right[y, x]`` the smallest ``>= x`` (``W`` = the right border).

    Examples
    --------
    >>> left, right = row_neighbour_tables(np.array([[False, True, False, False]]))
    >>> left.tolist(), right.tolist()
    ([[-1, 1, 1, 1]], [[1, 1, 4, 4]])
    """
    return _row_tables(np.ascontiguousarray(occupancy, dtype=np.bool_))


@tiered(cache=True)
def _row_tables(occ: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both tables in one sweep per row and direction (no temporaries: 8 bytes a cell)."""
    h, w = occ.shape
    left = np.empty((h, w), dtype=np.int32)
    right = np.empty((h, w), dtype=np.int32)
    for y in range(h):
        last = -1
        for x in range(w):
            if occ[y, x]:
                last = x
            left[y, x] = last
        nxt = w
        for x in range(w - 1, -1, -1):
            if occ[y, x]:
                nxt = x
            right[y, x] = nxt
    return left, right


@tiered(cache=True, inline="always")
def _gap(p: float, cell: int, target: int) -> float:
    """Distance along one axis from coordinate ``p`` (in cell ``cell``) to cell ``target``."""
    if target == cell:
        return 0.0
    if target < cell:
        return p - (target + 1.0)
    return target - p


@tiered(cache=True)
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


@tiered(cache=True)
def point_clearance(
    left: np.ndarray, right: np.ndarray, points: np.ndarray, cap: float
) -> np.ndarray:
    """Vectorised :func:`clearance_at` over an ``(N, 2)`` array of points in cells."""
    out = np.empty(points.shape[0])
    for i in range(points.shape[0]):
        out[i] = clearance_at(left, right, points[i, 0], points[i, 1], cap)
    return out
