"""Numba kernel of the DWA's end-state rule: does a trajectory's end have a way out?

Over one more horizon after a trajectory's end the USV either stops (drifting with
the current) or holds its end speed and heading; the triggered moving obstacles go
on at constant velocity. Closed-form closest approach of two linear motions.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from usvplan.control.dwa._kernels.motion import map_distance
from usvplan.control.dwa._kernels.structs import ObstacleArrays, SampleSet
from usvplan.maps.grid import MapView

__all__ = ["escape_margin"]


@numba.njit(cache=True, inline="always")
def _closest_offset(
    ex: float,
    ey: float,
    obs_pos: np.ndarray,
    obs_vel: np.ndarray,
    ux: float,
    uy: float,
    horizon: float,
) -> tuple[float, float]:
    """Offset from a disc to a point, both moving linearly over one more horizon [m].

    The point starts at ``(ex, ey)`` with velocity ``(ux, uy)``; the disc's centre at its
    position after ``horizon`` (it keeps ``obs_vel``). Returns the offset at the closest
    approach within ``[0, horizon]``.
    """
    rx = ex - (obs_pos[0] + horizon * obs_vel[0])
    ry = ey - (obs_pos[1] + horizon * obs_vel[1])
    dvx, dvy = ux - obs_vel[0], uy - obs_vel[1]
    dv2 = dvx * dvx + dvy * dvy
    s = 0.0
    if dv2 > 1e-18:
        s = min(max(-(rx * dvx + ry * dvy) / dv2, 0.0), horizon)
    return rx + s * dvx, ry + s * dvy


@numba.njit(cache=True, error_model="numpy")
def _stop_clear(
    end_pose: np.ndarray,
    obs_pos: np.ndarray,
    obs_vel: np.ndarray,
    obs_radius: np.ndarray,
    triggered: np.ndarray,
    horizon: float,
    drift_x: float,
    drift_y: float,
    need: float,
    clear: np.ndarray,
) -> None:
    """Per sample: whether stopping at its end keeps ``need`` from every triggered
    rim over one more horizon (:func:`_closest_offset` written out, on squared
    distances; one obstacle at a time with the samples in the inner loop, which
    vectorises)."""
    n = end_pose.shape[0]
    for i in range(n):
        clear[i] = True
    for j in range(obs_radius.shape[0]):
        if not triggered[j]:
            continue
        cx = obs_pos[j, 0] + horizon * obs_vel[j, 0]
        cy = obs_pos[j, 1] + horizon * obs_vel[j, 1]
        dvx, dvy = drift_x - obs_vel[j, 0], drift_y - obs_vel[j, 1]
        dv2 = dvx * dvx + dvy * dvy
        inv = 1.0 / dv2 if dv2 > 1e-18 else 0.0  # no relative motion: s = 0
        lim = obs_radius[j] + need
        lim2 = lim * lim
        for i in range(n):
            rx = end_pose[i, 0] - cx
            ry = end_pose[i, 1] - cy
            t = min(max(-(rx * dvx + ry * dvy) * inv, 0.0), horizon)
            qx = rx + t * dvx
            qy = ry + t * dvy
            clear[i] = clear[i] and qx * qx + qy * qy >= lim2


@numba.njit(cache=True, error_model="numpy")
def escape_margin(
    samples: SampleSet,
    end_pose: np.ndarray,
    obs: ObstacleArrays,
    triggered: np.ndarray,
    horizon: float,
    drift_x: float,
    drift_y: float,
    need: float,
    view: MapView,
    hull: float,
    wanted: np.ndarray,
) -> np.ndarray:
    """How far [m] each sample's end state keeps out of the triggered obstacles' way.

    Over one more ``horizon`` after the end, the USV either stops (drifting with
    the current) or holds its end speed and heading; obstacle ``j`` goes on at
    constant velocity from ``obs_pos[j] + horizon obs_vel[j]``. The margin is the
    better of the two of ``min_j (closest centre distance - radius_j) - need``
    (closed-form closest approach of two linear motions); holding course counts
    as ``-inf`` when one of 4 points along it is closer than ``hull`` to the map.

    Only the signs matter, and the values only when no sample has a way out: a
    sample for which stopping keeps clear (tested first, on squared distances)
    gets ``0``, the other ``wanted`` ones their exact margin. Samples not
    ``wanted`` get ``-inf``. (``vs, accs`` = ``samples.surge, samples.accel``.)
    """
    vs, accs, v_top = samples.surge, samples.accel, samples.v_top
    obs_pos, obs_vel, obs_radius = obs.pos, obs.vel, obs.radius
    resolution = view.resolution
    out = np.empty(vs.shape[0])
    inv_res = 1.0 / resolution
    cap = hull * inv_res + 1.0
    stop_clear = np.empty(vs.shape[0], dtype=np.bool_)
    _stop_clear(
        end_pose=end_pose,
        obs_pos=obs_pos,
        obs_vel=obs_vel,
        obs_radius=obs_radius,
        triggered=triggered,
        horizon=horizon,
        drift_x=drift_x,
        drift_y=drift_y,
        need=need,
        clear=stop_clear,
    )
    for i in range(vs.shape[0]):
        out[i] = -np.inf
        if not wanted[i]:
            continue
        if stop_clear[i]:
            out[i] = 0.0
            continue
        v_end = min(v_top, vs[i] + accs[i] * horizon) if accs[i] > 0.0 else vs[i]
        if accs[i] < 0.0:  # a braking sample
            v_end = max(0.0, vs[i] + accs[i] * horizon)
        ex, ey = end_pose[i, 0], end_pose[i, 1]
        hx, hy = math.cos(end_pose[i, 2]), math.sin(end_pose[i, 2])
        best = -np.inf
        for moving in range(2):
            if moving and best >= 0.0:
                break
            ux = drift_x + (v_end * hx if moving else 0.0)
            uy = drift_y + (v_end * hy if moving else 0.0)
            if moving:
                blocked = False
                for q in range(1, 5):
                    s = 0.25 * q * horizon
                    d = map_distance(view, ex + s * ux, ey + s * uy, cap)
                    if d < hull:
                        blocked = True
                        break
                if blocked:
                    continue
            worst = np.inf
            for j in range(obs_radius.shape[0]):
                if not triggered[j]:
                    continue
                qx, qy = _closest_offset(ex, ey, obs_pos[j], obs_vel[j], ux, uy, horizon)
                d = math.hypot(qx, qy) - obs_radius[j]
                if d < worst:
                    worst = d
                    if worst - need <= best:
                        break  # this option cannot beat the other one
            best = max(best, worst - need)
        out[i] = best
    return out
