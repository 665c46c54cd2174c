"""Chord clearance bounds by runs far from land are the per-chord ones where they matter."""

import types

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.planning.geodesic import chord_clearance_bounds


def _land(boxes):
    polys = np.array([shapely.box(x, y, x + w, y + h) for x, y, w, h in boxes], dtype=object)
    return types.SimpleNamespace(polygons=polys, polygon_tree=shapely.STRtree(polys))


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 400),
    exact_below=st.sampled_from([100.0, 5_000.0, 20_000.0, 200_000.0]),
)
def test_bounds_by_runs_equal_the_per_chord_ones_below_the_threshold(seed, n, exact_below):
    rng = np.random.default_rng(seed)
    # a wandering route (steps of up to ~5 km) among a few islands, at any latitude
    lat0, lon0 = rng.uniform(-70, 70), rng.uniform(-179, 179)
    lat = lat0 + np.cumsum(rng.normal(0.0, 0.02, n))
    lon = lon0 + np.cumsum(rng.normal(0.0, 0.02, n))
    boxes = [
        (lon0 + rng.normal(0, 0.5), lat0 + rng.normal(0, 0.5), rng.uniform(0.001, 0.1),
         rng.uniform(0.001, 0.1))
        for _ in range(int(rng.integers(1, 6)))
    ]  # fmt: skip
    land = _land(boxes)
    exact = chord_clearance_bounds(lat, lon, land)
    fast = chord_clearance_bounds(lat, lon, land, exact_below=exact_below)
    assert fast.shape == exact.shape
    near = exact < exact_below
    np.testing.assert_array_equal(fast[near], exact[near])
    assert np.all(fast[~near] >= exact_below)
    assert np.all(fast <= exact)  # still lower bounds
