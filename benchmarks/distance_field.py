"""Distance field at every cell centre: numba separable transform vs scipy half-lattice EDT.

Run: python benchmarks/distance_field.py   (about 1 minute)
Both are exact (checked equal here); times are medians of interleaved runs, memory is
the tracemalloc peak of one run.
"""

import statistics
import time
import tracemalloc

import numpy as np

from usvplan.maps import _distance


def maps():
    rng = np.random.default_rng(0)
    for n in (1000, 4000):
        yield f"{n}x{n} random 20 % blocked", rng.random((n, n)) < 0.2
        open_water = np.zeros((n, n), bool)
        open_water[n // 2, n // 2] = True
        yield f"{n}x{n} open water, one rock", open_water


def measure(fn, occ):
    tracemalloc.start()
    fn(occ)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def main():
    ours, ref = _distance.centre_clearance_field, _distance.centre_clearance_field_edt
    ours(np.zeros((4, 4), bool))  # compile / load the numba cache
    for name, occ in maps():
        runs = 3 if occ.size > 2e6 else 7
        times = {"numba": [], "scipy": []}
        for _ in range(runs):
            for label, fn in (("numba", ours), ("scipy", ref)):
                t = time.perf_counter()
                fn(occ)
                times[label].append(time.perf_counter() - t)
        assert np.allclose(ours(occ), ref(occ))
        mem = {"numba": measure(ours, occ) / 1e6, "scipy": measure(ref, occ) / 1e6}
        a, b = statistics.median(times["numba"]), statistics.median(times["scipy"])
        print(
            f"{name:34s} numba {a:6.3f} s {mem['numba']:6.0f} MB | "
            f"scipy {b:6.3f} s {mem['scipy']:6.0f} MB | speed-up {b / a:4.1f}x"
        )


if __name__ == "__main__":
    main()
