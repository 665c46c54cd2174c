"""Seeded benchmark maps and query choice shared by the benchmark scripts."""

from __future__ import annotations

import numpy as np
from scipy import ndimage


def random_map(n=1024, density=0.25, seed=1):
    """``n`` x ``n`` cells, each blocked with probability ``density`` (seeded)."""
    return np.random.default_rng(seed).random((n, n)) < density


def islands_map(n=1024, seed=7, count=120):
    """Open water with round islands of radius 8-45 cells (seeded)."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:n, 0:n]
    occ = np.zeros((n, n), dtype=bool)
    for _ in range(count):
        cx, cy = rng.integers(0, n, 2)
        r = rng.uniform(8, 45)
        occ |= (xx - cx) ** 2 + (yy - cy) ** 2 < r * r
    return occ


def far_pair4(occ):
    """Lower-left-most and upper-right-most cells of the largest 4-connected free region."""
    labels, _ = ndimage.label(~occ)
    big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    ys, xs = np.nonzero(labels == big)
    i, j = np.argmin(xs + ys), np.argmax(xs + ys)
    return (int(xs[i]), int(ys[i])), (int(xs[j]), int(ys[j]))
