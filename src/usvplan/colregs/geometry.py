"""Encounter geometry between own ship and many targets: CPA, TCPA, bearings, aspect.

Conventions (library-wide, SPEC section 7): positions [m] in the world frame (x east,
y north), headings and courses ``psi`` [rad] counter-clockwise from east, speeds [m/s].
Bearings *relative to a ship's bow* are measured the seaman's way, **clockwise** from
the bow, in ``[0, 2 pi)``: 0 dead ahead, ``pi/2`` on the starboard beam, ``pi`` astern,
``3 pi/2`` on the port beam. So a target with a relative bearing in ``(0, pi)`` is on
the starboard side.

Every function broadcasts over targets: own ship is given by scalars (or arrays of the
same shape) and the targets by arrays of shape ``(K,)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["aspect", "cpa_tcpa", "relative_bearing", "velocity", "wrap_2pi", "wrap_pi"]

TWO_PI = 2.0 * np.pi


def wrap_pi(angle: np.ndarray | float) -> np.ndarray:
    """Angle(s) wrapped to ``[-pi, pi)`` [rad].

    >>> float(wrap_pi(3 * np.pi / 2))
    -1.5707963267948966
    """
    return (np.asarray(angle, dtype=float) + np.pi) % TWO_PI - np.pi


def wrap_2pi(angle: np.ndarray | float) -> np.ndarray:
    """Angle(s) wrapped to ``[0, 2 pi)`` [rad]."""
    return np.asarray(angle, dtype=float) % TWO_PI


def velocity(course: np.ndarray | float, speed: np.ndarray | float) -> np.ndarray:
    """Velocity vectors ``(..., 2)`` [m/s] of ships on ``course`` [rad, CCW from east]."""
    course = np.asarray(course, dtype=float)
    speed = np.asarray(speed, dtype=float)
    return np.stack([speed * np.cos(course), speed * np.sin(course)], axis=-1)


def cpa_tcpa(
    own_xy: np.ndarray,
    own_v: np.ndarray,
    tgt_xy: np.ndarray,
    tgt_v: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Distance and time of the closest point of approach, both ships at constant velocity.

    Closed form: with relative position ``p = tgt - own`` and relative velocity
    ``w = v_tgt - v_own``, ``TCPA = -(p . w) / |w|^2`` and ``DCPA = |p + TCPA w|``.
    A TCPA below zero means the closest approach is past (the range is opening).
    Without relative motion (``|w| = 0``) the range never changes: TCPA is 0 and DCPA
    the present range.

    Parameters
    ----------
    own_xy, own_v : array_like, shape (..., 2)
        Own ship's position [m] and velocity [m/s].
    tgt_xy, tgt_v : array_like, shape (..., 2)
        Targets' positions [m] and velocities [m/s]; broadcast against own ship.

    Returns
    -------
    dcpa : numpy.ndarray
        Distance at CPA [m], shape of the broadcast leading dimensions.
    tcpa : numpy.ndarray
        Time to CPA [s] from now (negative: CPA is past).

    Examples
    --------
    Two ships on reciprocal courses, 1000 m apart, 100 m lateral offset, closing at 10 m/s:

    >>> d, t = cpa_tcpa([0, 0], [5, 0], [[1000, 100]], [[-5, 0]])
    >>> float(d[0]), float(t[0])
    (100.0, 100.0)
    """
    p = np.asarray(tgt_xy, dtype=float) - np.asarray(own_xy, dtype=float)
    w = np.asarray(tgt_v, dtype=float) - np.asarray(own_v, dtype=float)
    p, w = np.broadcast_arrays(p, w)
    ww = np.einsum("...i,...i->...", w, w)
    pw = np.einsum("...i,...i->...", p, w)
    moving = ww > 1e-12
    tcpa = np.where(moving, -pw / np.where(moving, ww, 1.0), 0.0)
    closest = p + tcpa[..., None] * w
    return np.hypot(closest[..., 0], closest[..., 1]), tcpa


def relative_bearing(
    from_xy: np.ndarray, from_heading: np.ndarray | float, to_xy: np.ndarray
) -> np.ndarray:
    """Bearing of ``to_xy`` seen from a ship at ``from_xy`` heading ``from_heading``, off its bow.

    Clockwise from the bow in ``[0, 2 pi)`` [rad] (starboard side ``(0, pi)``).

    >>> round(float(np.degrees(relative_bearing([0, 0], np.pi / 2, [10, 0]))), 6)
    90.0
    >>> round(float(np.degrees(relative_bearing([0, 0], 0.0, [0, 10]))), 6)
    270.0
    """
    d = np.asarray(to_xy, dtype=float) - np.asarray(from_xy, dtype=float)
    absolute = np.arctan2(d[..., 1], d[..., 0])  # CCW from east
    return wrap_2pi(np.asarray(from_heading, dtype=float) - absolute)


def aspect(own_xy: np.ndarray, tgt_xy: np.ndarray, tgt_heading: np.ndarray | float) -> np.ndarray:
    """Aspect of each target: the bearing of own ship relative to the *target's* bow.

    Clockwise from the target's bow in ``[0, 2 pi)`` [rad]: 0 means the target points
    straight at own ship, ``pi`` that own ship is dead astern of it.

    >>> round(float(np.degrees(aspect([0, 0], [[0, 100]], [-np.pi / 2])[0])), 6)
    0.0
    """
    return relative_bearing(tgt_xy, tgt_heading, own_xy)
