"""Cost of the proven curvature bound against the sampled maximum it replaced.

``PiecewiseBezier.max_curvature()`` proves ``max |kappa| <= K <= max |kappa| (1 + 1e-10)``
per piece (usvplan.smoothing._curvature_bound). The old certificate took the largest
|kappa| at 257 parameters per piece, which under-reported. Both run here on the G2
curve of a hybrid plan across a seeded 300 x 300 random map (one process,
interleaved, medians), and the script prints how far the sampled maximum fell short.

    python benchmarks/curvature_certificate.py [--repeats 21]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import usvplan
from usvplan.smoothing import _bezier, _curvature_bound


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=21)
    args = ap.parse_args()
    occ = np.random.default_rng(3).random((300, 300)) < 0.1
    occ[0, 0] = occ[-1, -1] = False
    res = usvplan.plan(occ, (0, 0), (299, 299), "hybrid")
    ctrl, offsets = res.info["curve"]._chain()
    grid = np.linspace(0.0, 1.0, 257)
    proven, sampled = [], []
    for _ in range(args.repeats + 1):  # the first round compiles / loads the cache
        t = time.perf_counter()
        bound = _curvature_bound.chain_bound(ctrl, offsets, _curvature_bound.RTOL)
        proven.append(time.perf_counter() - t)
        t = time.perf_counter()
        old = _bezier.max_abs_curvature(ctrl, offsets, grid)
        sampled.append(time.perf_counter() - t)
    p, s = statistics.median(proven[1:]), statistics.median(sampled[1:])
    print(f"pieces: {len(offsets) - 1}")
    print(f"proven bound   {bound:.12g} 1/m  median {p * 1e3:.3f} ms")
    print(f"257 samples    {old:.12g} 1/m  median {s * 1e3:.3f} ms  (ratio {p / s:.1f}x)")
    print(f"sampled maximum short of the bound by {(bound - old) / bound:.2e} (relative)")


if __name__ == "__main__":
    main()
