"""Numba kernel: roll out every (v, omega) sample over the horizon at once.

Each sample holds its yaw rate for the whole horizon and its speed too, or (the
"accelerating" samples) lets the speed grow at a given rate up to a top speed,
step by step; the pose advances by the exact arc of Eq. 15 for each step (chord
``v dt sinc(omega dt / 2)`` at the mid-step heading). The samples share a few
yaw rates (the sampler's grid), so the unit-speed arc of each distinct yaw rate
is computed once (a rotation recurrence, no sin/cos per step) and scaled by the
speed. At every step the kernel measures

* the exact distance from the hull centre to the obstacle squares of the true map
  (:func:`usvplan.maps._distance.clearance_at`, in cells; a cell whose centre
  clearance already exceeds the cap by more than half a diagonal is skipped), and
* the centre distance minus radius to each active moving obstacle, whose positions
  over the horizon are given (constant-velocity prediction).

The map distance is 1-Lipschitz along a trajectory, so after each exact
evaluation the kernel skips the points whose distance cannot fall below what
still matters (the sample's minimum so far, the cap, the threshold): open water
costs almost nothing. The moving obstacles are swept over all samples at once,
one obstacle and one step at a time with the samples in the inner loop: that
loop is branch-free and vectorises, which beats skipping points one sample at a
time (the per-sample loop over 30-odd steps is a chain of dependent min
operations). Obstacles that no sample can come near enough to matter are culled.
The results are those of evaluating every point.

A checked point "collides" when a distance is below the margin enlarged by the
chord term ``sqrt(T^2 + (L/2)^2) + sagitta`` (``L`` = distance moved relative to
the obstacle in one step), so that nothing is missed between the checked points.
If the USV is already inside a margin the threshold is its present distance
instead ("no closer than now"), but never less than the (enlarged) hull. The
present position (step 0) is never a collision. Rolling stops at the first map
collision, except for sample 0 (the present motion), whose minimum distances over
the whole horizon decide the trigger.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from usvplan.maps._distance import clearance_at
from usvplan.vehicle._kinematics import sinc_half

__all__ = ["escape_margin", "rollout", "rollout_outputs", "screen"]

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


@numba.njit(cache=True)
def _yaw_groups(ws: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
def _roll_all(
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
    writes, vectorised); the few accelerating ones add their growing steps one by one.
    """
    n = vs.shape[0]
    never = n_steps + 1
    yaw, yaw_of = _yaw_groups(ws)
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
        if accs[i] <= 0.0:
            continue
        a_w = yaw_of[i]
        v = vs[i]
        k_goal[i] = never
        for k in range(1, n_steps + 1):
            traj_x[k, i] = traj_x[k - 1, i] + v * step_x[k, a_w] + drift_dx
            traj_y[k, i] = traj_y[k - 1, i] + v * step_y[k, a_w] + drift_dy
            v = min(v_top, v + accs[i] * dt)
            if k_goal[i] == never:
                gdx, gdy = traj_x[k, i] - goal_x, traj_y[k, i] - goal_y
                if gdx * gdx + gdy * gdy <= goal_r2:
                    k_goal[i] = k
                    v_goal[i] = v
        v_peak[i] = max(vs[i], v)  # speeds only grow
    return traj_x, traj_y, k_goal, v_goal, v_peak


@numba.njit(cache=True)
def _scan_disc(
    px: np.ndarray,
    py: np.ndarray,
    ox: np.ndarray,
    oy: np.ndarray,
    k_to: int,
    hit2: float,
    caution2: float,
    never: int,
) -> tuple[float, int, int]:
    """One trajectory against one disc, over steps 1..k_to: (least squared centre
    distance, first step closer than ``sqrt(hit2)``, first step closer than
    ``sqrt(caution2)``; ``never`` if none)."""
    best2 = np.inf
    k_hit = never
    k_caution = never
    for k in range(1, k_to + 1):
        dx = px[k] - ox[k]
        dy = py[k] - oy[k]
        d2 = dx * dx + dy * dy
        best2 = min(best2, d2)
        if d2 < hit2 and k_hit == never:
            k_hit = k
        if d2 < caution2 and k_caution == never:
            k_caution = k
    return best2, k_hit, k_caution


@numba.njit(cache=True)
def _sweep_disc(
    traj_x: np.ndarray,
    traj_y: np.ndarray,
    ox: np.ndarray,
    oy: np.ndarray,
    k_lim: np.ndarray,
    hit2: float,
    caution2: float,
    never: int,
    best2: np.ndarray,
    k_hit: np.ndarray,
    k_caution: np.ndarray,
) -> None:
    """One disc against samples 1.. at once (``traj_*[k, i]``: step-major).

    Per sample ``i``, over steps 1..``k_lim[i]``: the least squared centre distance
    (into ``best2``), and the first steps closer than ``sqrt(hit2)`` and
    ``sqrt(caution2)`` (minimised into ``k_hit`` and ``k_caution``). The inner loop
    runs over the samples, branch-free, and vectorises (a loop over the 30-odd steps
    of one sample does not: it is a chain of min operations).
    """
    n = traj_x.shape[1]
    for i in range(n):
        best2[i] = np.inf
    for k in range(1, traj_x.shape[0]):
        oxk = ox[k]
        oyk = oy[k]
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


def rollout_outputs(n: int, m: int) -> dict[str, np.ndarray]:
    """The arrays :func:`rollout` fills, for ``n`` samples and ``m`` obstacles, in its
    argument order (after ``trigger_dist``)."""
    return {
        "triggered": np.empty(m, dtype=np.bool_),
        "min_dyn0": np.empty(m),
        "min_static": np.empty(n),
        "min_gap": np.empty(n),
        "collide_step": np.empty(n, dtype=np.int64),
        "static_step": np.empty(n, dtype=np.int64),
        "caution_step": np.empty(n, dtype=np.int64),
        "end_pose": np.empty((n, 3)),
    }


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
    va_moving: bool,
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
    Then, per sample:

    * ``static_step``: first step inside the map's threshold;
    * ``collide_step``: first step inside a threshold of the map or of any active
      obstacle;
    * ``min_static``: least distance to the map up to ``static_step``, exact below
      the sample's cap ``min(gap_cap, max(clear_cap, hull + v_peak^2 / (2
      a_v_max), hull + omega^2 / (2 a_omega_max)))`` (above it, some value above
      the cap: V_a of Eq. 18 no longer binds there and the clearance critic is
      capped at ``clear_cap``, its cap plus the hull radius);
    * ``min_gap``: the same over the map and the triggered obstacles, exact below
      the sample's cap if ``va_moving`` (V_a counts the moving obstacles), else
      below ``clear_cap`` (only the clearance critic reads it);
    * ``caution_step``: first step within the caution distance of a triggered
      obstacle;

    step ``n_steps + 1`` means "never". For sample 0, ``min_gap`` is exact below
    its cap. For a colliding sample other than 0, ``min_gap`` and
    ``caution_step`` cover the steps up to its map collision (or the horizon) and
    are not used by the controller.
    Obstacle ``j`` is at ``obs_pos[j] + k dt obs_vel[j]`` at step ``k`` (constant
    velocity).
    """
    n = vs.shape[0]
    m = obs_radius.shape[0]
    never = n_steps + 1
    inv_res = 1.0 / resolution
    cap_cells = gap_cap * inv_res
    k_lim = np.empty(n, dtype=np.int64)  # last step rolled: goal stop or map collision
    k_stop = np.empty(n, dtype=np.int64)  # last step that happens (goal stop)
    need_dyn = np.empty(n)  # moving-obstacle gaps above this change nothing
    for j in range(m):
        triggered[j] = False
        min_dyn0[j] = np.inf
    # Thresholds are enlarged for the largest step of any sample (at most v_top dt,
    # sagitta at the largest yaw rate), computed once: a hair more conservative
    # for slow samples, and no per-sample square roots.
    drift = math.hypot(drift_x, drift_y) * dt  # water current, per step
    step_top = (max(v_top, np.max(vs)) * dt if n else 0.0) + drift
    sag = step_top * (np.max(np.abs(ws)) if n else 0.0) * dt / 8.0
    ts = _threshold(static_margin, static_present, hull, step_top, sag)
    goal_r2 = goal_tolerance * goal_tolerance if goal_tolerance > 0.0 else -1.0
    # Trajectories step-major (traj_x[k, i]): the moving obstacles are swept over all
    # samples at once (see _sweep_disc).
    traj_x, traj_y, k_goals, v_goals, v_peaks = _roll_all(
        x0, y0, psi0, vs, ws, accs, v_top, drift_x * dt, drift_y * dt, dt, n_steps,
        goal_x, goal_y, goal_r2,
    )  # fmt: skip
    chord_top = 0.0  # longest step over ground of samples 1..
    need_top = 0.0
    for i in range(n):
        w = ws[i]
        px = traj_x[:, i]
        py = traj_y[:, i]
        k_goal, v_goal, v_peak = k_goals[i], v_goals[i], v_peaks[i]
        chord_max = v_peak * dt * sinc_half(w, dt) + drift  # longest step over ground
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
        need_dyn[i] = cap_i if va_moving else min(cap_i, clear_cap)
        lim = n_steps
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
                lim = k_goal
        k_stop[i] = lim

        # -- the map ---------------------------------------------------------------
        # Distances are 1-Lipschitz along the trajectory (at most chord_max per step),
        # so after each exact evaluation the points that cannot fall below what
        # still matters (the minimum so far, the cap, the threshold) are skipped.
        # (The loops are ``for`` loops that skip to ``next_k``: numba compiles them
        # several times faster than ``while`` loops with a jumping index.)
        best_s = np.inf
        hit_at = never
        next_k = 0
        for k in range(lim + 1):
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
                hit_at = min(hit_at, k)  # the first one (sample 0 scans on)
                if i > 0:
                    lim = k
                    break
            next_k = k + _jump(d, max(min(best_s, cap_i), ts), chord_max, lim)
        k_lim[i] = lim
        min_static[i] = min(best_s, gap_cap)
        min_gap[i] = best_s  # the moving obstacles come in below
        static_step[i] = hit_at
        collide_step[i] = hit_at
        caution_step[i] = never
        if i > 0:
            chord_top = max(chord_top, chord_max)
            need_top = max(need_top, need_dyn[i])
    box_all = _swept_box(traj_x, traj_y)

    # -- the moving obstacles ---------------------------------------------------------
    # Sample 0 first, over the whole horizon: it decides which obstacles are
    # triggered (they count in the gap and the time to caution of every sample).
    ox = np.empty(n_steps + 1)
    oy = np.empty(n_steps + 1)
    best2 = np.empty(n)
    k_caution = np.empty(n, dtype=np.int64)
    for j in range(m if n else 0):
        if not obs_active[j]:
            continue
        rad = obs_radius[j]
        for k in range(n_steps + 1):
            ox[k] = obs_pos[j, 0] + k * dt * obs_vel[j, 0]
            oy[k] = obs_pos[j, 1] + k * dt * obs_vel[j, 1]
        tj = _threshold(obs_margin[j], obs_present[j], hull, step_top + obs_speed[j] * dt, sag)
        hit2 = _square_or_off(tj + rad)
        caution = obs_caution[j]
        caution2 = _square_or_off(caution + rad)
        d_start = math.hypot(x0 - ox[0], y0 - oy[0]) - rad
        b2, k_hit, k_c = _scan_disc(
            traj_x[:, 0], traj_y[:, 0], ox, oy, k_lim[0], hit2, caution2, never
        )
        min_dyn0[j] = min(math.sqrt(b2) - rad, d_start)
        collide_step[0] = min(collide_step[0], k_hit)
        triggered[j] = in_range[j] or min_dyn0[j] < trigger_dist
        close = d_start < caution  # already within the caution distance
        if triggered[j]:
            min_gap[0] = min(min_gap[0], min_dyn0[j])
            caution_step[0] = min(caution_step[0], 0 if close else k_c)
        if n < 2:
            continue
        # Cull: even moving straight at each other, or anywhere in the boxes swept
        # over the horizon, no sample comes near enough to matter.
        floor = max(need_top, tj, caution) if triggered[j] else tj
        rate = chord_top + obs_speed[j] * dt  # relative motion per step, at most
        gap2 = _box_gap2(
            box_all[0],
            box_all[1],
            box_all[2],
            box_all[3],
            min(ox[0], ox[n_steps]),
            max(ox[0], ox[n_steps]),
            min(oy[0], oy[n_steps]),
            max(oy[0], oy[n_steps]),
        )
        if d_start - rate * n_steps >= floor or gap2 >= _square_or_off(floor + rad):
            continue
        for i in range(1, n):
            k_caution[i] = 0 if close else never
        _sweep_disc(
            traj_x,
            traj_y,
            ox,
            oy,
            k_lim,
            hit2,
            caution2 if triggered[j] else -1.0,
            never,
            best2,
            collide_step,
            k_caution,
        )
        if triggered[j]:
            for i in range(1, n):
                min_gap[i] = min(min_gap[i], math.sqrt(best2[i]) - rad, d_start)
                caution_step[i] = min(caution_step[i], k_caution[i])

    for i in range(n):
        min_gap[i] = min(min_gap[i], gap_cap)
        k_end = k_stop[i] if (i == 0 or collide_step[i] == never) else collide_step[i]
        end_pose[i, 0] = traj_x[k_end, i]
        end_pose[i, 1] = traj_y[k_end, i]
        end_pose[i, 2] = psi0 + ws[i] * dt * k_end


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
    stop_clear = np.empty(vs.shape[0], dtype=np.bool_)
    _stop_clear(
        end_pose,
        obs_pos,
        obs_vel,
        obs_radius,
        triggered,
        horizon,
        drift_x,
        drift_y,
        need,
        stop_clear,
    )
    for i in range(vs.shape[0]):
        out[i] = -np.inf
        if not wanted[i]:
            continue
        if stop_clear[i]:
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
