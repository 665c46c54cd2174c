"""Numba kernels for the geometry of DWA trajectories: exact arcs, map distances.

Each sample holds its yaw rate for the whole horizon and its speed too, or (the
"accelerating" samples) lets the speed grow at a given rate up to a top speed,
step by step; the pose advances by the exact arc of Eq. 15 for each step (chord
``v dt sinc(omega dt / 2)`` at the mid-step heading). The samples share a few
yaw rates (the sampler's grid), so the unit-speed arc of each distinct yaw rate
is computed once (a rotation recurrence, no sin/cos per step) and scaled by the
speed (:func:`roll_all`). The moving discs are swept over all samples at once
(:func:`_sweep_disc`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from usvplan.maps.grid import MapView
from usvplan.maps.kernels import clearance_at
from usvplan.vehicle.kernels import sinc_half

__all__ = ["map_distance", "roll_all", "static_clearance", "yaw_groups"]

_HALF_DIAGONAL = 0.7072  # cells; > sqrt(2) / 2


@numba.njit(cache=True)
def static_clearance(
    left: np.ndarray,
    right: np.ndarray,
    field: np.ndarray,
    gx: float,
    gy: float,
    cap: float,
) -> float:
    """Distance [cells] from grid point (gx, gy) to the obstacle squares.

    Exact when below ``cap``; otherwise some lower bound ``>= cap`` (the cell
    centre's clearance minus half a diagonal, or ``cap`` itself).
    """
    h, w = field.shape
    cx = math.floor(gx)
    cy = math.floor(gy)
    if cx < 0 or cy < 0 or cx >= w or cy >= h:
        return 0.0
    bound = field[cy, cx] - _HALF_DIAGONAL
    if bound >= cap:
        return bound
    return clearance_at(left, right, gx, gy, cap)


@numba.njit(cache=True, inline="always")
def map_distance(view: MapView, x: float, y: float, cap_cells: float) -> float:
    """Distance [m] from world point ``(x, y)`` to the map's obstacle squares: exact below
    ``cap_cells`` cells, else a lower bound at least that (:func:`static_clearance`)."""
    inv_res = 1.0 / view.resolution
    gx = (x - view.origin_x) * inv_res
    gy = (y - view.origin_y) * inv_res
    return view.resolution * static_clearance(view.left, view.right, view.field, gx, gy, cap_cells)


@numba.njit(cache=True)
def yaw_groups(ws: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distinct yaw rates, index of each sample's one): samples share few yaw rates.

    An open-addressing hash on the float's bits, O(n); ``-0.0`` and ``0.0`` count as
    two (they roll out identically).
    """
    n = ws.shape[0]
    bits = ws.view(np.int64)
    size = 16
    while size < 2 * n:
        size *= 2
    mask = size - 1
    slots = np.full(size, -1, dtype=np.int64)
    table = np.empty(n)
    table_bits = np.empty(n, dtype=np.int64)
    index = np.empty(n, dtype=np.int64)
    n_distinct = 0
    for i in range(n):
        b = bits[i]
        h = (b ^ (b >> 29) ^ (b >> 43)) & mask
        while True:
            s = slots[h]
            if s < 0:
                slots[h] = n_distinct
                table[n_distinct] = ws[i]
                table_bits[n_distinct] = b
                index[i] = n_distinct
                n_distinct += 1
                break
            if table_bits[s] == b:
                index[i] = s
                break
            h = (h + 1) & mask
    return table[:n_distinct], index


@numba.njit(cache=True)
def _unit_arcs(
    psi0: float, yaw: np.ndarray, dt: float, n_steps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per yaw rate: step chords and their running sums at unit speed [m per m/s].

    Step ``k`` (1..n_steps) moves ``dt sinc(w dt / 2)`` along the mid-step heading
    ``psi0 + (k - 1/2) w dt`` (the exact arc of Eq. 15), rotated step to step by a
    recurrence instead of a sin/cos per step. Returns ``(step_x, step_y, sum_x,
    sum_y)``, each ``(n_steps + 1, len(yaw))`` (step-major); row 0 is 0.
    """
    nw = yaw.shape[0]
    step_x = np.zeros((n_steps + 1, nw))
    step_y = np.zeros((n_steps + 1, nw))
    sum_x = np.zeros((n_steps + 1, nw))
    sum_y = np.zeros((n_steps + 1, nw))
    for a in range(nw):
        w = yaw[a]
        chord = dt * sinc_half(w, dt)
        cw = math.cos(w * dt)
        sw = math.sin(w * dt)
        hc = math.cos(psi0 + 0.5 * w * dt)
        hs = math.sin(psi0 + 0.5 * w * dt)
        for k in range(1, n_steps + 1):
            step_x[k, a] = chord * hc
            step_y[k, a] = chord * hs
            sum_x[k, a] = sum_x[k - 1, a] + step_x[k, a]
            sum_y[k, a] = sum_y[k - 1, a] + step_y[k, a]
            nhc = hc * cw - hs * sw
            hs = hs * cw + hc * sw
            hc = nhc
    return step_x, step_y, sum_x, sum_y


@numba.njit(cache=True)
def roll_all(
    x0: float,
    y0: float,
    psi0: float,
    vs: np.ndarray,
    ws: np.ndarray,
    accs: np.ndarray,
    v_top: float,
    drift_dx: float,
    drift_dy: float,
    dt: float,
    n_steps: int,
    goal_x: float,
    goal_y: float,
    goal_r2: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every sample's positions, step-major ``(n_steps + 1, n)`` [m], and per sample
    the first step inside the goal disc (``n_steps + 1``: none), the speed there and
    the peak speed.

    ``drift_d*`` is the current's displacement per step. Constant-speed samples are
    ``start + v * unit arc + k * drift``, row by row over all samples (contiguous
    writes, vectorised); the few accelerating ones add their growing steps one by one,
    and so do the braking ones (``accs < 0``: the first step at ``vs``, then slower by
    ``|accs| dt`` a step down to rest).
    """
    n = vs.shape[0]
    never = n_steps + 1
    yaw, yaw_of = yaw_groups(ws)
    step_x, step_y, sum_x, sum_y = _unit_arcs(psi0, yaw, dt, n_steps)
    traj_x = np.empty((n_steps + 1, n))
    traj_y = np.empty((n_steps + 1, n))
    k_goal = np.full(n, never)
    for i in range(n):
        traj_x[0, i] = x0
        traj_y[0, i] = y0
    for k in range(1, n_steps + 1):
        row_x, row_y = traj_x[k], traj_y[k]
        arc_x, arc_y = sum_x[k], sum_y[k]
        base_x, base_y = x0 + k * drift_dx, y0 + k * drift_dy
        for i in range(n):
            row_x[i] = base_x + vs[i] * arc_x[yaw_of[i]]
            row_y[i] = base_y + vs[i] * arc_y[yaw_of[i]]
    # the goal disc, when some sample can reach it (no sample goes farther than reach)
    reach = (max(v_top, np.max(vs)) * dt + math.hypot(drift_dx, drift_dy)) * n_steps if n else 0.0
    if goal_r2 > 0.0 and math.hypot(goal_x - x0, goal_y - y0) <= reach + math.sqrt(goal_r2) + 1e-9:
        for k in range(1, n_steps + 1):
            row_x, row_y = traj_x[k], traj_y[k]
            for i in range(n):
                gdx, gdy = row_x[i] - goal_x, row_y[i] - goal_y
                k_goal[i] = min(k_goal[i], k if gdx * gdx + gdy * gdy <= goal_r2 else never)
    v_goal = vs.copy()
    v_peak = vs.copy()
    for i in range(n):
        if accs[i] == 0.0:
            continue
        a_w = yaw_of[i]
        v = vs[i]
        k_goal[i] = never
        for k in range(1, n_steps + 1):
            traj_x[k, i] = traj_x[k - 1, i] + v * step_x[k, a_w] + drift_dx
            traj_y[k, i] = traj_y[k - 1, i] + v * step_y[k, a_w] + drift_dy
            v = min(v_top, v + accs[i] * dt) if accs[i] > 0.0 else max(0.0, v + accs[i] * dt)
            if k_goal[i] == never:
                gdx, gdy = traj_x[k, i] - goal_x, traj_y[k, i] - goal_y
                if gdx * gdx + gdy * gdy <= goal_r2:
                    k_goal[i] = k
                    v_goal[i] = v
        v_peak[i] = max(vs[i], v)  # speeds only grow, or only fall
    return traj_x, traj_y, k_goal, v_goal, v_peak


# -- moving discs against all samples at once ---------------------------------------
@numba.njit(cache=True)
def _scan_disc(
    px: np.ndarray,
    py: np.ndarray,
    ox: np.ndarray,
    oy: np.ndarray,
    k_to: int,
    hit: float,
    caution: float,
    grow: float,
    never: int,
) -> tuple[float, int, int]:
    """One trajectory against one disc, over steps 1..k_to: (least squared centre
    distance, first step closer than ``hit + k grow``, first step closer than
    ``caution + k grow``; ``never`` if none; a non-positive distance: never)."""
    best2 = np.inf
    k_hit = never
    k_caution = never
    for k in range(1, k_to + 1):
        dx = px[k] - ox[k]
        dy = py[k] - oy[k]
        d2 = dx * dx + dy * dy
        best2 = min(best2, d2)
        if d2 < _square_or_off(hit + k * grow) and k_hit == never:
            k_hit = k
        if d2 < _square_or_off(caution + k * grow) and k_caution == never:
            k_caution = k
    return best2, k_hit, k_caution


@numba.njit(cache=True)
def _sweep_disc(
    traj_x: np.ndarray,
    traj_y: np.ndarray,
    ox: np.ndarray,
    oy: np.ndarray,
    k_lim: np.ndarray,
    hit: float,
    caution: float,
    grow: float,
    never: int,
    best2: np.ndarray,
    k_hit: np.ndarray,
    k_caution: np.ndarray,
) -> None:
    """One disc against samples 1.. at once (``traj_*[k, i]``: step-major).

    Per sample ``i``, over steps 1..``k_lim[i]``: the least squared centre distance
    (into ``best2``), and the first steps closer than ``hit`` and
    ``caution`` (each + ``k grow`` at step ``k``; a non-positive distance: never;
    minimised into ``k_hit`` and ``k_caution``). The inner loop
    runs over the samples, branch-free, and vectorises (a loop over the 30-odd steps
    of one sample does not: it is a chain of min operations).
    """
    n = traj_x.shape[1]
    for i in range(n):
        best2[i] = np.inf
    for k in range(1, traj_x.shape[0]):
        oxk = ox[k]
        oyk = oy[k]
        hit2 = _square_or_off(hit + k * grow)
        caution2 = _square_or_off(caution + k * grow) if caution > 0.0 else -1.0
        row_x = traj_x[k]
        row_y = traj_y[k]
        for i in range(1, n):
            dx = row_x[i] - oxk
            dy = row_y[i] - oyk
            d2 = dx * dx + dy * dy if k <= k_lim[i] else np.inf
            best2[i] = min(best2[i], d2)
            k_hit[i] = min(k_hit[i], k if d2 < hit2 else never)
            k_caution[i] = min(k_caution[i], k if d2 < caution2 else never)


@numba.njit(cache=True)
def _swept_box(traj_x: np.ndarray, traj_y: np.ndarray) -> np.ndarray:
    """``(x_lo, x_hi, y_lo, y_hi)`` of every point of samples 1.. (column-wise minima
    first: elementwise, they vectorise)."""
    n = traj_x.shape[1]
    lo_x, hi_x = traj_x[0].copy(), traj_x[0].copy()
    lo_y, hi_y = traj_y[0].copy(), traj_y[0].copy()
    for k in range(1, traj_x.shape[0]):
        for i in range(n):
            lo_x[i] = min(lo_x[i], traj_x[k, i])
            hi_x[i] = max(hi_x[i], traj_x[k, i])
            lo_y[i] = min(lo_y[i], traj_y[k, i])
            hi_y[i] = max(hi_y[i], traj_y[k, i])
    box = np.array([np.inf, -np.inf, np.inf, -np.inf])
    for i in range(1, n):
        box[0] = min(box[0], lo_x[i])
        box[1] = max(box[1], hi_x[i])
        box[2] = min(box[2], lo_y[i])
        box[3] = max(box[3], hi_y[i])
    return box


@numba.njit(cache=True, inline="always")
def _box_gap2(
    ax0: float, ax1: float, ay0: float, ay1: float, bx0: float, bx1: float, by0: float, by1: float
) -> float:
    """Squared distance between two axis-aligned boxes (0 if they overlap)."""
    dx = max(ax0 - bx1, bx0 - ax1, 0.0)
    dy = max(ay0 - by1, by0 - ay1, 0.0)
    return dx * dx + dy * dy


@numba.njit(cache=True, inline="always")
def _square_or_off(r: float) -> float:
    """``r^2`` for ``r > 0``; else -1: no squared distance is below it."""
    return r * r if r > 0.0 else -1.0
