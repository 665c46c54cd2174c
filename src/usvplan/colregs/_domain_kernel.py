"""Numba kernel: own hull along every candidate against every vessel's ship domain.

:func:`hull_domain_gaps` gives, per candidate ``s`` and vessel ``k``, the least radial
gap (:func:`usvplan.colregs.domain.domain_distance`) of own hull's seven points
(:func:`usvplan.colregs.domain.hull_points`) to the domain over all rollout times, and
the least gap of the hull centre alone. It is the ``(S, T, 7, K)`` part of
:func:`usvplan.colregs.cost.colregs_cost`, which numpy evaluated as arrays of that
shape (most of the cost's time). The arithmetic is the numpy code's, operation by
operation (the sines and cosines come in precomputed by numpy), so the results are
the same floating-point numbers (``tests/colregs/test_cost.py`` compares them).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

__all__ = ["HullTrack", "VesselDomains", "hull_domain_gaps"]


class HullTrack(NamedTuple):
    """Own hull along ``S`` candidates at ``T`` times (arrays ``(S, T)``) and its shape."""

    x: np.ndarray  #: hull centre east [m]
    y: np.ndarray  #: hull centre north [m]
    cos: np.ndarray  #: cosine of the heading
    sin: np.ndarray  #: sine of the heading
    local: np.ndarray  #: (7, 2) hull points in the hull frame [m] (the centre last)


class VesselDomains(NamedTuple):
    """``K`` vessels: domain centres at the ``T`` times (``(T, K)``), course, semi-axes."""

    x: np.ndarray  #: centre east [m], (T, K)
    y: np.ndarray  #: centre north [m], (T, K)
    cos: np.ndarray  #: cosine of the course, (K,)
    sin: np.ndarray  #: sine of the course, (K,)
    axes: np.ndarray  #: (K, 4) fore, aft, starboard, port [m]


@numba.njit(cache=True)
def _gaps(hx, hy, hc, hs, local, cx, cy, cc, cs, axes, use, least, centre):  # noqa: ANN001
    n_s, n_t = hx.shape
    n_p = local.shape[0]
    for k in range(cx.shape[1]):
        if not use[k]:
            continue
        fore, aft, stbd, port = axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]
        inner = min(min(fore, aft), min(stbd, port))
        for s in range(n_s):
            lo = np.inf
            lo_centre = np.inf
            for t in range(n_t):
                c, sn = hc[s, t], hs[s, t]
                for p in range(n_p):
                    px = hx[s, t] + c * local[p, 0] - sn * local[p, 1]
                    py = hy[s, t] + sn * local[p, 0] + c * local[p, 1]
                    dx = px - cx[t, k]
                    dy = py - cy[t, k]
                    along = dx * cc[k] + dy * cs[k]
                    left = -dx * cs[k] + dy * cc[k]
                    a = fore if along >= 0.0 else aft
                    b = port if left >= 0.0 else stbd
                    rho = np.hypot(along / a, left / b)
                    r = np.hypot(along, left)
                    gap = r - r / rho if rho > 0.0 else -inner
                    lo = min(lo, gap)
                    if p == n_p - 1:
                        lo_centre = min(lo_centre, gap)
            least[s, k] = lo
            centre[s, k] = lo_centre


def hull_domain_gaps(
    hull: HullTrack, vessels: VesselDomains, use: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Least gap [m] of the hull's points and of its centre to each domain, ``(S, K)`` each.

    Vessels with ``use[k]`` false are not evaluated (their columns are ``inf``).

    >>> t = HullTrack(np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
    ...               np.array([[2.0, 0.0], [0.0, 0.0]]))
    >>> v = VesselDomains(np.full((1, 1), 50.0), np.zeros((1, 1)), np.ones(1), np.zeros(1),
    ...                   np.array([[40.0, 20.0, 10.0, 8.0]]))
    >>> [g.tolist() for g in hull_domain_gaps(t, v, np.ones(1, dtype=bool))]
    [[[28.0]], [[30.0]]]
    """
    n_s, n_k = hull.x.shape[0], vessels.x.shape[1]
    least = np.full((n_s, n_k), np.inf)
    centre = np.full((n_s, n_k), np.inf)
    _gaps(
        *(np.ascontiguousarray(a, dtype=np.float64) for a in hull),
        *(np.ascontiguousarray(a, dtype=np.float64) for a in vessels),
        np.ascontiguousarray(use, dtype=np.bool_), least, centre,
    )  # fmt: skip
    return least, centre
