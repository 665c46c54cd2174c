"""Velocity sampler of the DWA: the window V_m ∩ V_d (paper Eq. 16-17) on a grid.

The window is ``[max(v_min, v0 - a_v dt), min(v_max, v0 + a_v dt)]`` times
``[max(-w_max, w0 - a_w dt), min(w_max, w0 + a_w dt)]`` with ``dt`` the control
period; ``n_v x n_w`` samples span it evenly (both edges included). Sample 0 is
always the current velocity ``(v0, w0)`` (clipped into the window), so ties in the
evaluation keep the present command, and the list always contains the hardest
brake ``(v_lo, 0)`` and ``(v_lo, w0)``.

A speed cap (e.g. to stop at the goal, ``sqrt(2 a_v d_goal)``) lowers the upper
edge but never below the lower one.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from usvplan.vehicle.model import VehicleParams

__all__ = ["sample_window", "window"]


def window(
    v0: float, w0: float, limits: VehicleParams, dt: float, v_cap: float = math.inf
) -> tuple[float, float, float, float]:
    """The dynamic window ``(v_lo, v_hi, w_lo, w_hi)`` = V_m ∩ V_d.

    >>> lim = VehicleParams(v_max=1.0, a_v_max=0.5, omega_max=1.0, a_omega_max=2.0)
    >>> window(0.2, 0.0, lim, 0.5)
    (0.0, 0.45, -1.0, 1.0)
    """
    v0 = min(max(v0, limits.v_min), limits.v_max)
    w0 = min(max(w0, -limits.omega_max), limits.omega_max)
    v_lo = max(limits.v_min, v0 - limits.a_v_max * dt)
    v_hi = min(limits.v_max, v0 + limits.a_v_max * dt, max(v_cap, v_lo))
    w_lo = max(-limits.omega_max, w0 - limits.a_omega_max * dt)
    w_hi = min(limits.omega_max, w0 + limits.a_omega_max * dt)
    return v_lo, v_hi, w_lo, w_hi


def sample_window(
    v0: float,
    w0: float,
    limits: VehicleParams,
    dt: float,
    n_v: int,
    n_w: int,
    v_cap: float = math.inf,
    accelerating: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sampled commands ``(vs, ws, accs)``.

    Order: current velocity, brake straight, brake keeping the yaw rate, then for
    each of the ``n_v`` speeds (evenly spaced, both window edges): ``omega = 0``
    (or the window edge nearest 0), the present yaw rate, and ``n_w`` yaw rates
    from edge to edge, spaced quadratically around the present one — fine steps
    for smooth tracking over a long horizon, the full window for avoidance. That
    is ``3 + n_v * (n_w + 2)`` samples of constant speed (``accs = 0``).

    With ``accelerating`` (and room to speed up), ``n_w + 2`` more samples follow:
    the top speed of the window with each yaw rate, whose rollouts keep
    accelerating at ``a_v_max`` up to ``min(v_max, v_cap)`` (``accs = a_v_max``).
    Constant-speed rollouts from a slow start cannot show that speeding up escapes
    a closing obstacle; these can.

    >>> lim = VehicleParams(v_max=1.0, a_v_max=0.5, omega_max=1.0, a_omega_max=2.0)
    >>> vs, ws, accs = sample_window(0.2, 0.0, lim, 0.5, 2, 3)
    >>> vs.tolist()
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.45, 0.45, 0.45, 0.45, 0.45]
    >>> ws.tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 1.0]
    >>> vs, ws, accs = sample_window(0.2, 0.0, lim, 0.5, 2, 3, accelerating=True)
    >>> vs.size, accs[-5:].tolist()
    (18, [0.5, 0.5, 0.5, 0.5, 0.5])
    """
    v_lo, v_hi, w_lo, w_hi = window(v0, w0, limits, dt, v_cap)
    v_cur = min(max(v0, v_lo), v_hi)
    w_cur = min(max(w0, w_lo), w_hi)
    extra = bool(accelerating and v_hi < min(limits.v_max, v_cap))
    return _grid(
        v_lo=v_lo,
        v_hi=v_hi,
        v_cur=v_cur,
        w_lo=w_lo,
        w_hi=w_hi,
        w_cur=w_cur,
        n_v=n_v,
        n_w=n_w,
        extra=extra,
        a_v_max=limits.a_v_max,
    )


@numba.njit(cache=True)
def _grid(
    v_lo: float,
    v_hi: float,
    v_cur: float,
    w_lo: float,
    w_hi: float,
    w_cur: float,
    n_v: int,
    n_w: int,
    extra: bool,
    a_v_max: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sample arrays of :func:`sample_window` (numba: this runs every control step)."""
    w_zero = min(max(0.0, w_lo), w_hi)
    n_row = n_w + 2
    yaw = np.empty(n_row)
    yaw[0] = w_zero
    yaw[1] = w_cur
    for k in range(n_w):
        if n_w == 1:
            yaw[2] = w_cur
            break
        s = -1.0 + 2.0 * k / (n_w - 1)
        yaw[2 + k] = w_cur + (w_lo - w_cur) * s * s if s < 0.0 else w_cur + (w_hi - w_cur) * s * s
    total = 3 + n_v * n_row + (n_row if extra else 0)
    vs = np.empty(total)
    ws = np.empty(total)
    accs = np.zeros(total)
    vs[0], ws[0] = v_cur, w_cur
    vs[1], ws[1] = v_lo, w_zero
    vs[2], ws[2] = v_lo, w_cur
    for a in range(n_v):
        v = v_hi if n_v == 1 else v_lo + (v_hi - v_lo) * a / (n_v - 1)
        if a == n_v - 1:
            v = v_hi  # exact edge
        for b in range(n_row):
            vs[3 + a * n_row + b] = v
            ws[3 + a * n_row + b] = yaw[b]
    if extra:
        base = 3 + n_v * n_row
        for b in range(n_row):
            vs[base + b] = v_hi
            ws[base + b] = yaw[b]
            accs[base + b] = a_v_max
    return vs, ws, accs
