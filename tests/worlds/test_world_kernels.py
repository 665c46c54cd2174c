"""The clutter generator's compiled parts against the array versions they replaced.

Each reference below is how main at 3ac0a43 computed it (scipy's convolution and
labelling, a numpy stamp per post); the compiled parts must give the same arrays and
values exactly, so that every seed still draws the same world.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from usvplan.worlds._passage import bottleneck_clearance
from usvplan.worlds.clutter import CLUTTER_SETS, ClutterParams, _automaton, _rasterise


def convolved_automaton(rng, n, p0, steps):
    lattice = rng.random((n, n)) < p0
    kernel = np.ones((3, 3), dtype=int)
    kernel[1, 1] = 0
    for _ in range(steps):
        count = ndimage.convolve(lattice.astype(int), kernel, mode="constant")
        lattice = np.where(lattice, count >= 4, count >= 5)
    return lattice


def stamped_posts(lattice, p, offsets):
    res = p.resolution
    occ = np.zeros((round(p.field / res), round((2 * p.approach + p.field) / res)), dtype=bool)
    height, width = occ.shape
    r = 0.5 * p.lattice
    span = math.ceil(r / res) + 1
    for k, (ly, lx) in enumerate(zip(*np.nonzero(lattice), strict=True)):
        cx = p.approach + (lx + 0.5) * p.lattice
        cy = (ly + 0.5) * p.lattice
        if offsets is not None:
            cx, cy = cx + offsets[k, 0], cy + offsets[k, 1]
        xs = math.floor(cx / res) + np.arange(-span, span + 1)
        ys = math.floor(cy / res) + np.arange(-span, span + 1)
        inside = ((xs + 0.5) * res - cx)[None, :] ** 2 + ((ys + 0.5) * res - cy)[:, None] ** 2
        ok_y, ok_x = (ys >= 0) & (ys < height), (xs >= 0) & (xs < width)
        occ[np.ix_(ys[ok_y], xs[ok_x])] |= (inside < r * r)[np.ix_(ok_y, ok_x)]
    return occ


def bisected_bottleneck(field, start, goal):
    (sx, sy), (gx, gy) = start, goal
    cap = min(float(field[sy, sx]), float(field[gy, gx]))
    values = np.unique(field[(field > 0) & (field <= cap)])
    lo, hi, best = 0, len(values) - 1, 0.0
    while lo <= hi:
        mid = (lo + hi) // 2
        labels, _ = ndimage.label(field >= values[mid])
        if labels[sy, sx] != 0 and labels[sy, sx] == labels[gy, gx]:
            best, lo = float(values[mid]), mid + 1
        else:
            hi = mid - 1
    return best


def test_automaton_equals_the_convolution():
    for seed in range(200):
        n, p0, steps = 1 + seed % 40, (seed % 17) / 16, seed % 6
        expected = convolved_automaton(np.random.default_rng(seed), n, p0, steps)
        got = _automaton(np.random.default_rng(seed), n, p0, steps)
        np.testing.assert_array_equal(got, expected, err_msg=f"seed {seed}")


def test_rasterise_equals_the_stamps():
    rng = np.random.default_rng(0)
    sets = [ClutterParams(), CLUTTER_SETS["passages"], ClutterParams(resolution=0.03, jitter=0.1)]
    for i in range(24):
        p = sets[i % 3]
        lattice = _automaton(rng, round(p.field / p.lattice), 0.4, 3)
        offsets = None
        if p.jitter > 0:
            offsets = rng.uniform(-p.jitter, p.jitter, (int(lattice.sum()), 2))
        got = _rasterise(lattice, p, offsets).occupancy
        np.testing.assert_array_equal(got, stamped_posts(lattice, p, offsets), err_msg=str(i))


def test_bottleneck_equals_the_bisection():
    rng = np.random.default_rng(0)
    for k in range(300):  # ties (few distinct values), zeros and negatives included
        h, w = int(rng.integers(1, 30)), int(rng.integers(1, 30))
        if k % 2:
            field = rng.choice([0.0, 0.5, 1.0, 1.5, 2.0, 3.0], (h, w))
        else:
            field = rng.uniform(-0.5, 3.0, (h, w)).round(1)
        start = (int(rng.integers(w)), int(rng.integers(h)))
        goal = (int(rng.integers(w)), int(rng.integers(h)))
        assert bottleneck_clearance(field, start, goal) == bisected_bottleneck(field, start, goal)
