"""Numba kernels of the 3-DOF kinematics (paper Eq. 15), shared by the model and DWA.

For constant body velocities ``(u, v)`` and yaw rate ``r`` over a step ``dt`` the
heading is ``psi(t) = psi0 + r t`` and Eq. 15 integrates in closed form: the
displacement is the chord of the arc, ``dt * sinc(r dt / 2)`` times the body
velocity rotated to the mid-step heading ``psi0 + r dt / 2``. This is exact for
any ``r`` (the ``sinc`` is evaluated by its series near 0), so no small-step
Euler error enters the model or the rollouts.
"""

from __future__ import annotations

import math

import numba

__all__ = ["arc_advance", "sinc_half"]


@numba.njit(cache=True, inline="always")
def sinc_half(r: float, dt: float) -> float:
    """``sin(h) / h`` with ``h = r dt / 2``, accurate near ``h = 0``."""
    h = 0.5 * r * dt
    if abs(h) < 1e-4:
        return 1.0 - h * h / 6.0
    return math.sin(h) / h


@numba.njit(cache=True)
def arc_advance(
    x: float, y: float, psi: float, u: float, v: float, r: float, dt: float
) -> tuple[float, float, float]:
    """Pose after ``dt`` [s] at constant surge ``u``, sway ``v`` [m/s] and yaw rate ``r`` [rad/s].

    Exact integral of Eq. 15; ``psi`` [rad] counter-clockwise from +x.
    """
    k = dt * sinc_half(r, dt)
    mid = psi + 0.5 * r * dt
    c = math.cos(mid)
    s = math.sin(mid)
    return x + k * (u * c - v * s), y + k * (u * s + v * c), psi + r * dt
