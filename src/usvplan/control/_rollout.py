"""Numba kernel: roll out every (v, omega) sample over the horizon at once.

Each sample holds its yaw rate for the whole horizon and its speed too, or (the
"accelerating" samples) lets the speed grow at a given rate up to a top speed,
step by step; the pose advances by the exact arc of Eq. 15 for each step (chord
``v dt sinc(omega dt / 2)`` at the mid-step heading), computed with a rotation
recurrence instead of a sin/cos per step. At every step the kernel measures

* the exact distance from the hull centre to the obstacle squares of the true map
  (:func:`usvplan.maps._distance.clearance_at`, in cells; a cell whose centre
  clearance already exceeds the cap by more than half a diagonal is skipped), and
* the centre distance minus radius to each active moving obstacle, whose positions
  over the horizon are given (constant-velocity prediction).

Both distances are 1-Lipschitz along the trajectory (relative to an obstacle
they change by at most the two step lengths), so after each exact evaluation the
kernel skips the points whose distance cannot fall below what still matters (the
sample's minimum so far, the cap, the collision or caution threshold); obstacles
that cannot come near enough are culled per sample. The results are those of
evaluating every point; open water costs almost nothing.

A checked point "collides" when a distance is below the margin enlarged by the
chord term ``sqrt(T^2 + (L/2)^2) + sagitta`` (``L`` = distance moved relative to
the obstacle in one step), so that nothing is missed between the checked points.
If the USV is already inside a margin the threshold is its present distance
instead ("no closer than now"), but never less than the (enlarged) hull. The
present position (step 0) is never a collision. Rolling stops at the first one,
except for sample 0 (the present motion), whose minimum distances over the whole
horizon decide the trigger.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from usvplan.maps._distance import clearance_at
from usvplan.vehicle._kinematics import sinc_half

__all__ = ["rollout"]

_HALF_DIAGONAL = 0.7072  # cells; > sqrt(2) / 2


@numba.njit(cache=True)
def _static_clearance(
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
def _threshold(margin: float, present: float, hull: float, step: float, sag: float) -> float:
    """Distance below which a checked point collides.

    ``margin`` and ``hull`` are enlarged by the chord term; ``present`` (the distance
    at the start, used when already inside the margin: "no closer than now") is not,
    because the USV reaches the checked points themselves at the control instants.
    """
    pad = 0.25 * step * step
    t_margin = math.sqrt(margin * margin + pad) + sag
    t_hull = math.sqrt(hull * hull + pad) + sag
    return max(min(t_margin, present), t_hull)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _jump(d: float, need: float, rate: float, k_lim: int) -> int:
    """Steps to the next point that may come below ``need``, moving ``rate`` per step."""
    if d < need:
        return 1
    if rate <= 0.0:
        return k_lim + 1  # nothing moves relative to it: it stays at d
    return min(int((d - need) / rate), k_lim) + 1


@numba.njit(cache=True, error_model="numpy")
def rollout(
    x0: float,
    y0: float,
    psi0: float,
    vs: np.ndarray,
    ws: np.ndarray,
    accs: np.ndarray,
    v_top: float,
    drift_x: float,
    drift_y: float,
    goal_x: float,
    goal_y: float,
    goal_tolerance: float,
    dt: float,
    n_steps: int,
    left: np.ndarray,
    right: np.ndarray,
    field: np.ndarray,
    origin_x: float,
    origin_y: float,
    resolution: float,
    gap_cap: float,
    clear_cap: float,
    a_v_max: float,
    a_omega_max: float,
    static_margin: float,
    static_present: float,
    hull: float,
    obs_pos: np.ndarray,
    obs_vel: np.ndarray,
    obs_radius: np.ndarray,
    obs_speed: np.ndarray,
    obs_margin: np.ndarray,
    obs_present: np.ndarray,
    obs_caution: np.ndarray,
    obs_active: np.ndarray,
    order: np.ndarray,
    in_range: np.ndarray,
    trigger_dist: float,
    triggered: np.ndarray,
    min_dyn0: np.ndarray,
    min_static: np.ndarray,
    min_gap: np.ndarray,
    collide_step: np.ndarray,
    static_step: np.ndarray,
    caution_step: np.ndarray,
    end_pose: np.ndarray,
) -> None:
    """Roll every sample out and fill the output arrays in place.

    Sample ``i`` starts at speed ``vs[i]`` and yaw rate ``ws[i]``; its speed grows
    by ``accs[i]`` [m/s^2] per second up to ``v_top`` (0 = constant speed); a
    known water current ``(drift_x, drift_y)`` [m/s] drifts every trajectory.
    A trajectory ends at its first point within ``goal_tolerance`` of
    ``(goal_x, goal_y)`` (the run ends there) if its speed there can be braked to
    rest inside the free disc around that point (``v^2 / (2 a_v_max)`` within the
    map's gap beyond the threshold): a goal just before a wall stays reachable.
    ``goal_tolerance <= 0`` turns that off.
    Distances in metres, from the hull centre to the map / to a disc's rim.

    Sample 0 is the present motion. It is scanned over the whole horizon with
    every active obstacle; ``min_dyn0[j]`` is its closest approach to obstacle
    ``j`` and decides ``triggered[j] = in_range[j] or min_dyn0[j] < trigger_dist``.
    Then, per sample: ``min_static`` (map only), ``min_gap`` (map and triggered
    obstacles; both exact below ``gap_cap``, else some value above it),
    ``collide_step`` (first step whose point is inside a threshold of the map or of
    any active obstacle), ``static_step`` (first step inside the map's threshold:
    the map is scanned before the moving obstacles, so this is exact even when a
    moving obstacle is hit first), ``caution_step`` (first step within the caution distance
    of a triggered obstacle); step ``n_steps + 1`` means "never".
    Obstacle ``j`` is at ``obs_pos[j] + k dt obs_vel[j]`` at step ``k`` (constant
    velocity); ``order`` lists the obstacles nearest first; ``clear_cap`` is the
    clearance critic's cap plus the hull radius.
    """
    n = vs.shape[0]
    m = obs_radius.shape[0]
    never = n_steps + 1
    # A step is a short arc: between two checked points the distance to a convex
    # obstacle can dip below the smaller end value by at most the half-chord term
    # and the arc's sagitta, so the points are checked against an enlarged threshold
    # (exact for a chord passing a point obstacle symmetrically).
    inv_res = 1.0 / resolution
    cap_cells = gap_cap * inv_res
    px = np.empty(n_steps + 1)
    py = np.empty(n_steps + 1)
    # Every sample starts at the same point: distances there are shared. (The
    # loops below are ``for`` loops that skip to ``next_k``: numba compiles them
    # several times faster than ``while`` loops with a jumping index.)
    d_start = np.empty(m)
    caution0 = np.empty(m, dtype=np.int64)
    for j in range(m):
        d_start[j] = math.hypot(x0 - obs_pos[j, 0], y0 - obs_pos[j, 1]) - obs_radius[j]
        triggered[j] = False
        min_dyn0[j] = np.inf
    # Thresholds are enlarged for the largest step of any sample (at most v_top dt,
    # sagitta at the largest yaw rate), computed once: a hair more conservative
    # for slow samples, and no per-sample square roots.
    drift = math.hypot(drift_x, drift_y) * dt  # water current, per step
    step_top = (max(v_top, np.max(vs)) * dt if n else 0.0) + drift
    sag = step_top * (np.max(np.abs(ws)) if n else 0.0) * dt / 8.0
    ts = _threshold(static_margin, static_present, hull, step_top, sag)
    n_act = 0
    act = np.empty(m, dtype=np.int64)
    thr = np.empty(m)
    for jj in range(m):
        j = order[jj]  # nearest first: the sample's minimum drops early
        if obs_active[j]:
            act[n_act] = j
            n_act += 1
            rel = step_top + obs_speed[j] * dt
            thr[j] = _threshold(obs_margin[j], obs_present[j], hull, rel, sag)
    for i in range(n):
        w = ws[i]
        sinc = dt * sinc_half(w, dt)
        cw = math.cos(w * dt)
        sw = math.sin(w * dt)
        # heading vector at the middle of the first step, rotated by w dt per step
        hc = math.cos(psi0 + 0.5 * w * dt)
        hs = math.sin(psi0 + 0.5 * w * dt)
        v = vs[i]
        px[0] = x0
        py[0] = y0
        v_peak = v
        k_goal = never
        v_goal = v
        goal_r2 = goal_tolerance * goal_tolerance if goal_tolerance > 0.0 else -1.0
        for k in range(1, n_steps + 1):
            chord = v * sinc
            px[k] = px[k - 1] + chord * hc + drift_x * dt
            py[k] = py[k - 1] + chord * hs + drift_y * dt
            nhc = hc * cw - hs * sw
            hs = hs * cw + hc * sw
            hc = nhc
            if accs[i] > 0.0:
                v = min(v_top, v + accs[i] * dt)
                v_peak = max(v_peak, v)
            gdx, gdy = px[k] - goal_x, py[k] - goal_y
            if k_goal == never and gdx * gdx + gdy * gdy <= goal_r2:
                k_goal = k
                v_goal = v
        chord_max = v_peak * sinc + drift  # longest step over ground
        # Gaps above cap_i change nothing for this sample: the clearance critic caps
        # them at clear_cap and V_a (Eq. 18) binds only below v^2 / (2 a).
        cap_i = min(
            gap_cap,
            max(
                clear_cap,
                hull + v_peak * v_peak / (2.0 * a_v_max),
                hull + w * w / (2.0 * a_omega_max),
            ),
        )
        # Sample 0 is scanned over the whole horizon; the others stop at a collision.
        k_lim = n_steps
        if k_goal < never:
            # The goal is reached at step k_goal: the run ends there, and the rest of
            # the rollout (which may head on into a wall behind the goal) is replaced
            # by a stop — allowed when the stopping distance fits in the free disc
            # around the arrival point. Else the rollout goes on as usual.
            d_g = resolution * _static_clearance(
                left,
                right,
                field,
                (px[k_goal] - origin_x) * inv_res,
                (py[k_goal] - origin_y) * inv_res,
                cap_cells,
            )
            if d_g - ts >= v_goal * v_goal / (2.0 * a_v_max):
                k_lim = k_goal
        k_stop = k_lim  # last point of the trajectory that happens
        collide_at = never

        # -- the map ---------------------------------------------------------------
        # Distances are 1-Lipschitz along the trajectory (at most chord_max per step),
        # so after each exact evaluation the points that cannot fall below what
        # still matters (the minimum so far, the cap, the threshold) are skipped.
        best_s = np.inf
        next_k = 0
        for k in range(k_lim + 1):
            if k < next_k:
                continue
            d = resolution * _static_clearance(
                left,
                right,
                field,
                (px[k] - origin_x) * inv_res,
                (py[k] - origin_y) * inv_res,
                cap_cells,
            )
            if d < best_s:
                best_s = d
            if k > 0 and d < ts:
                collide_at = min(collide_at, k)  # the first one (sample 0 scans on)
                if i > 0:
                    k_lim = k
                    break
            next_k = k + _jump(d, max(min(best_s, cap_i), ts), chord_max, k_lim)
        min_static[i] = min(best_s, gap_cap)
        static_step[i] = collide_at
        best_all = best_s
        caution_all = never

        # -- the moving obstacles -----------------------------------------------------
        for jj in range(n_act):
            j = act[jj]
            rate = chord_max + obs_speed[j] * dt  # relative motion per step, at most
            tj = thr[j]
            caution = obs_caution[j]
            first = i == 0
            counts = first or triggered[j]  # enters the gap and the time to caution
            floor = max(gap_cap if first else cap_i, tj, caution) if counts else tj
            # Cull: even moving straight at each other the gap stays above all that matters.
            if d_start[j] - rate * k_lim >= floor:
                if first:
                    caution0[j] = never
                continue
            ox, oy, rad = obs_pos[j, 0], obs_pos[j, 1], obs_radius[j]
            vx, vy = obs_vel[j, 0] * dt, obs_vel[j, 1] * dt
            best = np.inf
            caution_at = never
            next_k = 0
            for k in range(k_lim + 1):
                if k < next_k:
                    continue
                dx = px[k] - (ox + k * vx)  # constant-velocity prediction
                dy = py[k] - (oy + k * vy)
                dd = math.sqrt(dx * dx + dy * dy) - rad
                if dd < best:
                    best = dd
                if dd < caution and k < caution_at:
                    caution_at = k
                if k > 0 and dd < tj:
                    if k < collide_at:
                        collide_at = k
                    if not first:
                        k_lim = k
                        break
                need = tj
                if counts:
                    # the minimum that still matters: this obstacle's own (sample 0),
                    # else the sample's overall one; and the caution distance until
                    # an earlier caution step is known
                    level = best if first else min(best, best_all)
                    need = max(need, min(level, gap_cap if first else cap_i))
                    if k + 1 < (caution_at if first else min(caution_at, caution_all)):
                        need = max(need, caution)
                next_k = k + _jump(dd, need, rate, k_lim)
            if first:
                min_dyn0[j] = best
                caution0[j] = caution_at
            elif counts:
                best_all = min(best_all, best)
                caution_all = min(caution_all, caution_at)
        if i == 0:
            # Trigger, then the gap and the caution step of sample 0 itself.
            for j in range(m):
                if obs_active[j] and (in_range[j] or min_dyn0[j] < trigger_dist):
                    triggered[j] = True
                    best_all = min(best_all, min_dyn0[j])
                    caution_all = min(caution_all, caution0[j])
        min_gap[i] = min(best_all, gap_cap)
        collide_step[i] = collide_at
        caution_step[i] = caution_all
        k_end = k_stop if (i == 0 or collide_at == never) else collide_at
        end_pose[i, 0] = px[k_end]
        end_pose[i, 1] = py[k_end]
        end_pose[i, 2] = psi0 + w * dt * k_end


@numba.njit(cache=True)
def screen(
    vs: np.ndarray,
    ws: np.ndarray,
    accs: np.ndarray,
    v_top: float,
    horizon: float,
    dt: float,
    robot_radius: float,
    a_v_max: float,
    a_omega_max: float,
    n_steps: int,
    min_gap: np.ndarray,
    va_gap: np.ndarray,
    collide_step: np.ndarray,
    caution_step: np.ndarray,
    gap: np.ndarray,
    feasible: np.ndarray,
    admissible: np.ndarray,
    ttc: np.ndarray,
) -> None:
    """Per sample: hull gap, feasibility, V_a admissibility (Eq. 18-19), time to caution.

    ``gap`` is the smallest distance between the hull and the map or a triggered
    moving obstacle along the trajectory (>= 0); ``admissible`` needs the peak speed
    ``<= sqrt(2 g a_v_max)`` and ``|omega| <= sqrt(2 g a_omega_max)`` with ``g`` the
    hull gap from ``va_gap`` (centre distances, like ``min_gap``); ``ttc`` [s]
    is the first time within the caution distance of a triggered obstacle, capped
    at the horizon.
    """
    for i in range(vs.shape[0]):
        g = max(min_gap[i] - robot_radius, 0.0)
        gap[i] = g
        feasible[i] = collide_step[i] > n_steps
        v_peak = vs[i]
        if accs[i] > 0.0:
            v_peak = min(v_top, vs[i] + accs[i] * horizon)
        ga = max(va_gap[i] - robot_radius, 0.0)
        admissible[i] = (
            feasible[i]
            and v_peak <= math.sqrt(2.0 * ga * a_v_max) + 1e-12
            and abs(ws[i]) <= math.sqrt(2.0 * ga * a_omega_max) + 1e-12
        )
        ttc[i] = min(caution_step[i] * dt, horizon)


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
    i: int,
) -> bool:
    """Whether stopping at sample ``i``'s end keeps ``need`` from every triggered rim
    over one more horizon (squared distances: no square root)."""
    ex, ey = end_pose[i, 0], end_pose[i, 1]
    for j in range(obs_radius.shape[0]):
        if not triggered[j]:
            continue
        qx, qy = _closest_offset(ex, ey, obs_pos[j], obs_vel[j], drift_x, drift_y, horizon)
        lim = obs_radius[j] + need
        if qx * qx + qy * qy < lim * lim:
            return False
    return True


@numba.njit(cache=True, error_model="numpy")
def escape_margin(
    vs: np.ndarray,
    accs: np.ndarray,
    v_top: float,
    end_pose: np.ndarray,
    obs_pos: np.ndarray,
    obs_vel: np.ndarray,
    obs_radius: np.ndarray,
    triggered: np.ndarray,
    horizon: float,
    drift_x: float,
    drift_y: float,
    need: float,
    left: np.ndarray,
    right: np.ndarray,
    field: np.ndarray,
    origin_x: float,
    origin_y: float,
    resolution: float,
    hull: float,
    wanted: np.ndarray,
    out: np.ndarray,
) -> None:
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
    ``wanted`` get ``-inf``.
    """
    inv_res = 1.0 / resolution
    cap = hull * inv_res + 1.0
    for i in range(vs.shape[0]):
        out[i] = -np.inf
        if not wanted[i]:
            continue
        if _stop_clear(
            end_pose, obs_pos, obs_vel, obs_radius, triggered, horizon, drift_x, drift_y, need, i
        ):
            out[i] = 0.0
            continue
        v_end = min(v_top, vs[i] + accs[i] * horizon) if accs[i] > 0.0 else vs[i]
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
                    d = resolution * _static_clearance(
                        left,
                        right,
                        field,
                        (ex + s * ux - origin_x) * inv_res,
                        (ey + s * uy - origin_y) * inv_res,
                        cap,
                    )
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
