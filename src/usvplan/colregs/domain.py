"""Ship domains: the water around a vessel that others should keep out of.

Default model: the speed-dependent domain of **Kijima & Furukawa (2003)**, "Automatic
collision avoidance system using the concept of blocking area", IFAC Conference on
Manoeuvring and Control of Marine Craft, as restated (with the advance and tactical
diameter regressions) by Wang (2010), "An intelligent spatial collision risk based on
the quaternion ship domain", J. Navigation 63(4) 733-749. It is four quarter-ellipses
about the ship's position, with semi-axes

* fore ``R_f = (1 + 1.34 sqrt(k_AD^2 + (k_DT / 2)^2)) L``,
* aft ``R_a = (1 + 0.67 sqrt(k_AD^2 + (k_DT / 2)^2)) L``,
* starboard ``S_s = (0.2 + k_DT) L``, port ``S_p = (0.2 + 0.75 k_DT) L``,

where ``k_AD = 10^(0.3591 log10 V + 0.0952)`` and ``k_DT = 10^(0.5441 log10 V -
0.0795)`` are the advance and tactical diameter over length, ``V`` the speed in knots
and ``L`` the length [m]. (The starboard side is wider: others pass her on her port
side.) The alternative ``fujii`` is the ellipse of Fujii & Tanaka (1971), "Traffic
capacity", J. Navigation 24(4) 543-552: ``8 L x 3.2 L`` centred on the ship, speed
independent. ``scale`` multiplies either (USV-sized scenarios use less than the
merchant-ship figures).

Distances (:func:`domain_distance`) are *radial*: along the ray from the target's
centre through the point, the distance from the boundary, positive outside and
negative inside. That is zero exactly on the boundary and has the right sign
everywhere (which is what admissibility needs), without the iterative
point-to-ellipse projection.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from usvplan.params import Params, param

__all__ = ["DomainParams", "domain_axes", "domain_distance", "hull_points"]

_KNOT = 1852.0 / 3600.0  # [m/s]


@dataclasses.dataclass(frozen=True)
class DomainParams(Params):
    """Which ship domain, and how large (module docs)."""

    model: str = param("kijima", choices=("kijima", "fujii"), doc="domain model")
    scale: float = param(1.0, low=0.0, low_open=True, doc="multiplies every semi-axis")
    min_speed: float = param(
        0.05, unit="m/s", low=0.0, low_open=True, doc="speeds below count as this (log10 V)"
    )


def _kijima(length: np.ndarray, speed: np.ndarray, ps: DomainParams) -> np.ndarray:
    knots = np.maximum(speed, ps.min_speed) / _KNOT
    k_ad = 10.0 ** (0.3591 * np.log10(knots) + 0.0952)
    k_dt = 10.0 ** (0.5441 * np.log10(knots) - 0.0795)
    root = np.sqrt(k_ad**2 + (k_dt / 2.0) ** 2)
    return np.stack(
        [(1 + 1.34 * root) * length, (1 + 0.67 * root) * length,
         (0.2 + k_dt) * length, (0.2 + 0.75 * k_dt) * length], axis=-1,
    )  # fmt: skip


def _fujii(length: np.ndarray, speed: np.ndarray, ps: DomainParams) -> np.ndarray:
    del speed, ps
    return np.stack([4.0 * length, 4.0 * length, 1.6 * length, 1.6 * length], axis=-1)


_MODELS = {"kijima": _kijima, "fujii": _fujii}


def domain_axes(
    length: np.ndarray | float, speed: np.ndarray | float, params: DomainParams | None = None
) -> np.ndarray:
    """Semi-axes ``(fore, aft, starboard, port)`` [m] of the domain of ships of ``length`` [m].

    Parameters
    ----------
    length : array_like
        Ship lengths [m].
    speed : array_like
        Speeds through the water [m/s] (broadcast against ``length``).
    params : DomainParams, optional

    Returns
    -------
    numpy.ndarray, shape (..., 4)

    Examples
    --------
    A 100 m ship at 10 kn: fore 5.3 L, aft 3.1 L, starboard 3.1 L, port 2.4 L
    (Kijima & Furukawa); Fujii & Tanaka's 8 L x 3.2 L ellipse:

    >>> np.round(domain_axes(100.0, 10 * 1852 / 3600) / 100, 2).tolist()
    [5.29, 3.14, 3.11, 2.39]
    >>> domain_axes(100.0, 5.0, DomainParams(model="fujii")).tolist()
    [400.0, 400.0, 160.0, 160.0]
    """
    ps = params or DomainParams()
    length, speed = np.broadcast_arrays(
        np.asarray(length, dtype=float), np.asarray(speed, dtype=float)
    )
    return _MODELS[ps.model](length, speed, ps) * ps.scale


def domain_distance(
    points: np.ndarray, centre: np.ndarray, heading: np.ndarray | float, axes: np.ndarray
) -> np.ndarray:
    """Radial signed distance [m] of points from a domain's boundary (< 0 inside).

    All arguments broadcast: ``points`` and ``centre`` ``(..., 2)`` [m], ``heading``
    ``(...)`` [rad, CCW from east], ``axes`` ``(..., 4)`` from :func:`domain_axes`.
    For an ``(S, T, 2)`` set of trajectories against ``K`` targets predicted at the
    ``T`` times, pass ``points[:, :, None, :]`` with ``centre`` ``(T, K, 2)``,
    ``heading`` ``(T, K)`` and ``axes`` ``(K, 4)`` (or ``(T, K, 4)``): the result is
    ``(S, T, K)``.

    Examples
    --------
    Domain of a ship heading east with fore 40, aft 20, starboard 10, port 8 m:

    >>> ax = np.array([40.0, 20.0, 10.0, 8.0])
    >>> domain_distance(np.array([[50.0, 0], [-10, 0], [0, -10], [0, 16], [0, 0]]),
    ...                 np.zeros(2), 0.0, ax).tolist()
    [10.0, -10.0, 0.0, 8.0, -8.0]
    """
    d = np.asarray(points, dtype=float) - np.asarray(centre, dtype=float)
    heading = np.asarray(heading, dtype=float)
    axes = np.asarray(axes, dtype=float)
    c, s = np.cos(heading), np.sin(heading)
    along = d[..., 0] * c + d[..., 1] * s
    left = -d[..., 0] * s + d[..., 1] * c  # port side positive
    a = np.where(along >= 0.0, axes[..., 0], axes[..., 1])
    b = np.where(left >= 0.0, axes[..., 3], axes[..., 2])
    rho = np.hypot(along / a, left / b)  # 1 on the boundary
    r = np.hypot(along, left)
    inner = np.minimum(
        np.minimum(axes[..., 0], axes[..., 1]), np.minimum(axes[..., 2], axes[..., 3])
    )
    safe = np.where(rho > 0.0, rho, 1.0)
    return np.where(rho > 0.0, r - r / safe, -inner)


def hull_local(length: float, beam: float) -> np.ndarray:
    """The seven points of :func:`hull_points` in the hull frame (x forward, y to port) [m], (7, 2).

    >>> hull_local(4.0, 2.0)[[0, 2, 6]].tolist()
    [[2.0, 0.0], [2.0, 1.0], [0.0, 0.0]]
    """
    half_l, half_b = 0.5 * float(length), 0.5 * float(beam)
    return np.array(
        [[half_l, 0], [-half_l, 0], [half_l, half_b], [half_l, -half_b],
         [-half_l, half_b], [-half_l, -half_b], [0, 0]], dtype=float,
    )  # fmt: skip


def hull_points(
    xy: np.ndarray, heading: np.ndarray | float, length: float, beam: float
) -> np.ndarray:
    """Seven points of a rectangular hull: bow, stern, the four corners and the centre.

    ``xy`` ``(..., 2)`` [m] is the hull's centre, ``heading`` ``(...)`` [rad];
    returns ``(..., 7, 2)``. Checking these seven points, not the whole outline, can
    miss an intrusion only where the domain's boundary reaches between two of them
    (by less than the hull's half-beam); the cost's ``domain_margin`` covers that.

    >>> hull_points(np.zeros(2), 0.0, 4.0, 2.0).round(6).tolist()
    [[2.0, 0.0], [-2.0, 0.0], [2.0, 1.0], [2.0, -1.0], [-2.0, 1.0], [-2.0, -1.0], [0.0, 0.0]]
    """
    local = hull_local(length, beam)
    heading = np.asarray(heading, dtype=float)[..., None]
    c, s = np.cos(heading), np.sin(heading)
    x = np.asarray(xy, dtype=float)[..., None, :]
    return np.stack(
        [
            x[..., 0] + c * local[:, 0] - s * local[:, 1],
            x[..., 1] + s * local[:, 0] + c * local[:, 1],
        ],
        axis=-1,
    )
