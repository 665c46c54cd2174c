"""Shared helpers of the smoothing tests: random maps and safe polylines on them."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from usvplan.maps.grid import GridMap
from usvplan.planning import PLANNERS


def random_grid(seed: int, size: int = 24, density: float = 0.25, resolution: float = 1.0):
    rng = np.random.default_rng(seed)
    occ = rng.random((size, size)) < density
    return GridMap(occ, resolution=resolution, origin=(-3.0, 7.0))


def improved_path(grid: GridMap, seed: int):
    """Improved A* cells between two cells of the largest free region, or None."""
    labels, count = ndimage.label(~grid.occupancy)
    if count == 0:
        return None
    sizes = np.bincount(labels.ravel())[1:]
    ys, xs = np.nonzero(labels == np.argmax(sizes) + 1)
    if len(xs) < 2:
        return None
    rng = np.random.default_rng(seed)
    i, j = rng.choice(len(xs), size=2, replace=False)
    result = PLANNERS.make("improved_astar").plan(grid, (xs[i], ys[i]), (xs[j], ys[j]))
    return result.cells if result.found and len(result.cells) >= 2 else None


def brute_clearance(grid: GridMap, a, b, samples: int = 4001) -> float:
    """Point clearance on a dense sampling of segment a-b [m] (an upper bound)."""
    t = np.linspace(0.0, 1.0, samples)[:, None]
    pts = np.asarray(a, float) + t * (np.asarray(b, float) - np.asarray(a, float))
    return float(grid.clearance(pts).min())


def convex_clearance(grid: GridMap, a, b, iterations: int = 90) -> float:
    """Distance [m] from segment a-b to the obstacle squares, the map border included.

    Independent of the library's geometry: for each square the distance from
    ``a + t (b - a)`` to it is convex in ``t``, so a golden-section search over
    ``t`` finds its minimum (to ~1e-15 of the segment length).
    """
    occ = np.pad(grid.occupancy, 1, constant_values=True)  # the border ring is land
    ys, xs = np.nonzero(occ)
    res = grid.resolution
    x0 = grid.origin[0] + (xs - 1) * res  # lower-left corners [m]
    y0 = grid.origin[1] + (ys - 1) * res
    a = np.asarray(a, float)
    d = np.asarray(b, float) - a

    def dist(t):
        px = a[0] + t * d[0]
        py = a[1] + t * d[1]
        dx = np.maximum(np.maximum(x0 - px, px - x0 - res), 0.0)
        dy = np.maximum(np.maximum(y0 - py, py - y0 - res), 0.0)
        return np.hypot(dx, dy)

    lo = np.zeros(len(xs))
    hi = np.ones(len(xs))
    golden = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(iterations):
        m1 = hi - golden * (hi - lo)
        m2 = lo + golden * (hi - lo)
        left = dist(m1) <= dist(m2)
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    best = np.minimum(np.minimum(dist(lo), dist(hi)), np.minimum(dist(0.0), dist(1.0)))
    return float(best.min())
