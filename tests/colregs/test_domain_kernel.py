"""The numba hull-against-domain kernel equals the numpy functions it replaces, exactly."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.colregs._domain_kernel import HullTrack, VesselDomains, hull_domain_gaps
from usvplan.colregs.domain import (
    DomainParams,
    domain_axes,
    domain_distance,
    hull_local,
    hull_points,
)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 9), st.integers(2, 12), st.integers(1, 4))
def test_kernel_equals_numpy(seed, n_s, n_t, n_k):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-60, 60, (n_s, n_t, 2))
    heading = rng.uniform(-4, 4, (n_s, n_t))
    centres = rng.uniform(-60, 60, (n_t, n_k, 2))
    course = rng.uniform(-4, 4, n_k)
    axes = domain_axes(rng.uniform(3, 30, n_k), rng.uniform(0, 8, n_k), DomainParams())
    length, beam = rng.uniform(1, 10), rng.uniform(0.5, 4)
    use = rng.random(n_k) < 0.7
    hull = HullTrack(xy[..., 0], xy[..., 1], np.cos(heading), np.sin(heading),
                     hull_local(length, beam))  # fmt: skip
    domains = VesselDomains(centres[..., 0], centres[..., 1], np.cos(course), np.sin(course), axes)
    least, centre = hull_domain_gaps(hull, domains, use)
    pts = hull_points(xy, heading, length, beam)  # (S, T, 7, 2)
    gaps = domain_distance(pts[:, :, :, None, :], centres[None, :, None], course, axes)
    want_least = np.where(use[None], gaps.min(axis=(1, 2)), np.inf)
    want_centre = np.where(use[None], gaps[:, :, -1].min(axis=1), np.inf)
    np.testing.assert_array_equal(least, want_least)
    np.testing.assert_array_equal(centre, want_centre)


def test_point_on_the_boundary_and_at_the_centre():
    # one hull point (the centre) on the fore boundary, then at the domain's centre
    hull = HullTrack(np.array([[40.0, 0.0]]), np.zeros((1, 2)), np.ones((1, 2)), np.zeros((1, 2)),
                     np.zeros((1, 2)))  # fmt: skip
    domains = VesselDomains(np.zeros((2, 1)), np.zeros((2, 1)), np.ones(1), np.zeros(1),
                            np.array([[40.0, 20.0, 10.0, 8.0]]))  # fmt: skip
    least, centre = hull_domain_gaps(hull, domains, np.ones(1, dtype=bool))
    assert least.tolist() == [[-8.0]] and centre.tolist() == [[-8.0]]  # -inner at the centre
