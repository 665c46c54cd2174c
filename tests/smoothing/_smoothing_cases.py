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
