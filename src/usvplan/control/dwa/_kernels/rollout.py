"""Numba kernel: roll out every (v, omega) sample over the horizon at once.

The trajectories come from :func:`usvplan.control.dwa._kernels.motion.roll_all` (exact arcs of
Eq. 15, one per sample, step-major). At every step the kernel measures

* the exact distance from the hull centre to the obstacle squares of the true map
  (:func:`usvplan.maps.kernels.clearance_at`, in cells; a cell whose centre
  clearance already exceeds the cap by more than half a diagonal is skipped), and
* the centre distance minus radius to each active moving obstacle, whose positions
  over the horizon are given (by a predictor, :mod:`usvplan.prediction.predictors`)
  and whose radius grows with time (``obs.growth``).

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

from usvplan.control.dwa._kernels.motion import (
    _box_gap2,
    _scan_disc,
    _square_or_off,
    _sweep_disc,
    _swept_box,
    map_distance,
    roll_all,
    static_clearance,
)
from usvplan.control.dwa._kernels.structs import (
    KernelLimits,
    ObstacleArrays,
    RolloutResult,
    RolloutSetup,
    SampleSet,
)
from usvplan.maps.grid import MapView
from usvplan.vehicle.kernels import sinc_half

__all__ = ["rollout"]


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
    setup: RolloutSetup,
    samples: SampleSet,
    view: MapView,
    limits: KernelLimits,
    obs: ObstacleArrays,
) -> RolloutResult:
    """Roll every sample out; measure the map and the moving obstacles along each.

    Sample ``i`` starts at speed ``vs[i]`` and yaw rate ``ws[i]``; its speed grows
    by ``accs[i]`` [m/s^2] per second up to ``v_top`` (0 = constant speed; below 0,
    a braking sample: it falls after the first step, down to rest); a
    known water current ``(drift_x, drift_y)`` [m/s] drifts every trajectory.
    (Names as in the structures: ``vs, ws, accs`` = ``samples.surge, yaw_rate,
    accel``; ``obs_*`` = ``obs.*``; the rest are fields of ``setup`` and ``limits``.)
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
    Obstacle ``j`` is at ``obs.track[k, j]`` at step ``k`` (the predictor's
    positions) and its radius has grown by ``k dt obs.growth`` (the prediction's
    uncertainty): the hit and caution distances grow by as much.
    """
    x0, y0, psi0, drift_x, drift_y = setup.x0, setup.y0, setup.psi0, setup.drift_x, setup.drift_y
    goal_x, goal_y, goal_tolerance = setup.goal_x, setup.goal_y, setup.goal_tolerance
    dt, n_steps = setup.dt, setup.n_steps
    vs, ws, accs, v_top = samples.surge, samples.yaw_rate, samples.accel, samples.v_top
    left, right, field = view.left, view.right, view.field
    origin_x, origin_y, resolution = view.origin_x, view.origin_y, view.resolution
    gap_cap, clear_cap, va_moving = limits.gap_cap, limits.clear_cap, limits.va_moving
    a_v_max, a_omega_max, hull = limits.a_v_max, limits.a_omega_max, limits.hull
    static_margin, static_present = limits.static_margin, limits.static_present
    obs_radius, obs_speed = obs.radius, obs.speed
    obs_margin, obs_present, obs_caution = obs.margin, obs.present, obs.caution
    obs_active, in_range, trigger_dist = obs.active, obs.in_range, obs.trigger_dist
    obs_track, grow = obs.track, obs.growth * setup.dt  # grow: radius added per step [m]
    n = vs.shape[0]
    m = obs_radius.shape[0]
    triggered = np.empty(m, dtype=np.bool_)
    min_dyn0 = np.empty(m)
    min_static = np.empty(n)
    min_gap = np.empty(n)
    collide_step = np.empty(n, dtype=np.int64)
    static_step = np.empty(n, dtype=np.int64)
    caution_step = np.empty(n, dtype=np.int64)
    end_pose = np.empty((n, 3))
    end_step = np.empty(n, dtype=np.int64)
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
    traj_x, traj_y, k_goals, v_goals, v_peaks = roll_all(
        x0=x0,
        y0=y0,
        psi0=psi0,
        vs=vs,
        ws=ws,
        accs=accs,
        v_top=v_top,
        drift_dx=drift_x * dt,
        drift_dy=drift_y * dt,
        dt=dt,
        n_steps=n_steps,
        goal_x=goal_x,
        goal_y=goal_y,
        goal_r2=goal_r2,
    )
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
            d_g = map_distance(view, px[k_goal], py[k_goal], cap_cells)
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
            # (written out, not map_distance: the hot loop keeps 1 / resolution hoisted)
            d = resolution * static_clearance(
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
        ox_lo, ox_hi, oy_lo, oy_hi = np.inf, -np.inf, np.inf, -np.inf
        for k in range(n_steps + 1):
            ox[k] = obs_track[k, j, 0]
            oy[k] = obs_track[k, j, 1]
            ox_lo, ox_hi = min(ox_lo, ox[k]), max(ox_hi, ox[k])
            oy_lo, oy_hi = min(oy_lo, oy[k]), max(oy_hi, oy[k])
        tj = _threshold(obs_margin[j], obs_present[j], hull, step_top + obs_speed[j] * dt, sag)
        caution = obs_caution[j]
        d_start = math.hypot(x0 - ox[0], y0 - oy[0]) - rad
        b2, k_hit, k_c = _scan_disc(
            px=traj_x[:, 0],
            py=traj_y[:, 0],
            ox=ox,
            oy=oy,
            k_to=k_lim[0],
            hit=tj + rad,
            caution=caution + rad,
            grow=grow,
            never=never,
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
        # relative motion per step, at most (the inflation of the disc counts as motion)
        rate = chord_top + obs_speed[j] * dt + grow
        gap2 = _box_gap2(box_all[0], box_all[1], box_all[2], box_all[3], ox_lo, ox_hi, oy_lo, oy_hi)
        if d_start - rate * n_steps >= floor or gap2 >= _square_or_off(
            floor + rad + grow * n_steps
        ):
            continue
        for i in range(1, n):
            k_caution[i] = 0 if close else never
        _sweep_disc(
            traj_x=traj_x,
            traj_y=traj_y,
            ox=ox,
            oy=oy,
            k_lim=k_lim,
            hit=tj + rad,
            caution=caution + rad if triggered[j] else -1.0,
            grow=grow,
            never=never,
            best2=best2,
            k_hit=collide_step,
            k_caution=k_caution,
        )
        if triggered[j]:
            for i in range(1, n):
                min_gap[i] = min(min_gap[i], math.sqrt(best2[i]) - rad, d_start)
                caution_step[i] = min(caution_step[i], k_caution[i])

    for i in range(n):
        min_gap[i] = min(min_gap[i], gap_cap)
        k_end = k_stop[i] if (i == 0 or collide_step[i] == never) else collide_step[i]
        end_step[i] = k_end
        end_pose[i, 0] = traj_x[k_end, i]
        end_pose[i, 1] = traj_y[k_end, i]
        end_pose[i, 2] = psi0 + ws[i] * dt * k_end

    # -- screening: hull gap, collision-free, V_a (Eq. 18-19), time to caution --------
    # V_a needs the peak speed <= sqrt(2 g a_v_max) and |omega| <= sqrt(2 g a_omega_max)
    # with g the hull gap to the map (va_moving: also to the triggered obstacles).
    horizon = setup.horizon
    gap = np.empty(n)
    feasible = np.empty(n, dtype=np.bool_)
    admissible = np.empty(n, dtype=np.bool_)
    time_to_caution = np.empty(n)
    for i in range(n):
        gap[i] = max(min_gap[i] - hull, 0.0)
        feasible[i] = collide_step[i] > n_steps
        v_peak = vs[i]
        if accs[i] > 0.0:
            v_peak = min(v_top, vs[i] + accs[i] * horizon)
        ga = max((min_gap[i] if va_moving else min_static[i]) - hull, 0.0)
        admissible[i] = (
            feasible[i]
            and v_peak <= math.sqrt(2.0 * ga * a_v_max) + 1e-12
            and abs(ws[i]) <= math.sqrt(2.0 * ga * a_omega_max) + 1e-12
        )
        time_to_caution[i] = min(caution_step[i] * dt, horizon)
    return RolloutResult(
        triggered=triggered,
        min_dyn0=min_dyn0,
        min_static=min_static,
        min_gap=min_gap,
        collide_step=collide_step,
        static_step=static_step,
        caution_step=caution_step,
        end_pose=end_pose,
        end_step=end_step,
        xs=traj_x,
        ys=traj_y,
        gap=gap,
        feasible=feasible,
        admissible=admissible,
        time_to_caution=time_to_caution,
    )
