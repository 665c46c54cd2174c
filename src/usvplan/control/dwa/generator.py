"""The DWA's trajectory generator: sampler + rollouts, whole trajectories as arrays.

One :meth:`TrajectoryGenerator.generate` call samples the dynamic window V_m ∩ V_d
(:mod:`usvplan.control.dwa.sampler`) over the control period, predicts the moving
obstacles over the horizon (a predictor's track, :mod:`usvplan.prediction.predictors`;
constant velocity by default), rolls every sample out at once
(:func:`usvplan.control.dwa._kernels.rollout.rollout`), which also screens it (collision-free,
V_a of Eq. 18-19). The
result, :class:`Rollout`, holds the kernel structures; :meth:`Rollout.trajectories`
is the view the critics score (:class:`Trajectories`).
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING, NamedTuple

import numba
import numpy as np

from usvplan.control.dwa import sampler
from usvplan.control.dwa._kernels.rollout import rollout
from usvplan.control.dwa._kernels.structs import (
    KernelLimits,
    ObstacleArrays,
    RolloutResult,
    RolloutSetup,
    SampleSet,
    Screening,
)
from usvplan.maps.grid import GridMap, MapView
from usvplan.maps.kernels import clearance_at
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

if TYPE_CHECKING:
    from usvplan.control.dwa.params import DWAParams

__all__ = ["Rollout", "Trajectories", "TrajectoryGenerator"]


class Trajectories(NamedTuple):
    """Every sample's trajectory as arrays: what a critic scores (``S`` samples).

    The first five are what the paper's critics read; the rest let a critic compute
    its own per-sample quantities (e.g. distances to the moving obstacles of
    :attr:`CriticContext.obstacles <usvplan.control.dwa.critics.CriticContext>` along
    the way) without a kernel change. ``xs``/``ys`` are step-major ``(T + 1, S)``
    [m] at ``times`` ``(T + 1,)`` [s] from now (row 0 is the start); a trajectory
    ends at ``end_step`` (goal stop or first contact; later rows are where it would
    have gone). Heading at step ``k``: ``psi0 + omega * times[k]`` (yaw rate held),
    or ``psi`` ``(T + 1, S)`` [rad] where given (a manoeuvre whose yaw rate changes:
    :mod:`usvplan.control.dwa.recovery.escapes` has the critics' vetoes check them).
    """

    v: np.ndarray  # (S,) commanded surge speed [m/s] (the sample's start speed)
    omega: np.ndarray  # (S,) commanded yaw rate [rad/s]
    end_pose: np.ndarray  # (S, 3) x, y [m], psi [rad] at the end
    gap: np.ndarray  # (S,) least hull gap to the map or a triggered mover [m], >= 0
    time_to_caution: np.ndarray  # (S,) first time within the caution distance [s], <= horizon
    accel: np.ndarray | None = None  # (S,) [m/s^2]; 0 = constant speed
    xs: np.ndarray | None = None
    ys: np.ndarray | None = None
    times: np.ndarray | None = None
    end_step: np.ndarray | None = None  # (S,) int
    map_distance: np.ndarray | None = None  # (S,) least hull-centre distance to the map [m]
    first_contact: np.ndarray | None = None  # (S,) int step of first contact; T + 1 = none
    psi0: float = 0.0  # heading at the start [rad]
    psi: np.ndarray | None = None  # (T + 1, S) headings [rad], when the yaw rate is not held

    def headings(self) -> np.ndarray:
        """Heading [rad] of every sample at every step, ``(T + 1, S)``."""
        if self.psi is not None:
            return self.psi
        return self.psi0 + self.times[:, None] * self.omega[None, :]


class Rollout(NamedTuple):
    """One control step's samples, what the kernel measured, and the screening."""

    samples: SampleSet
    setup: RolloutSetup
    view: MapView
    limits: KernelLimits
    obstacles: ObstacleArrays
    result: RolloutResult
    screening: Screening

    def trajectories(self) -> Trajectories:
        """The critics' view (no copies)."""
        s, r, setup = self.samples, self.result, self.setup
        times = _times(setup.dt, setup.n_steps)
        return Trajectories(
            v=s.surge,
            omega=s.yaw_rate,
            end_pose=r.end_pose,
            gap=self.screening.gap,
            time_to_caution=self.screening.time_to_caution,
            accel=s.accel,
            xs=r.xs,
            ys=r.ys,
            times=times,
            end_step=r.end_step,
            map_distance=r.min_static,
            first_contact=r.collide_step,
            psi0=setup.psi0,
        )


@functools.lru_cache(maxsize=8)
def _times(dt: float, n_steps: int) -> np.ndarray:
    """``k dt`` for k = 0..n_steps [s] (read-only: shared by every control step)."""
    times = dt * np.arange(n_steps + 1)
    times.setflags(write=False)
    return times


class TrajectoryGenerator:
    """Samples the dynamic window and rolls every sample out against map and movers.

    Thresholds (SPEC section 8): ``robot_radius + static_margin`` against the true
    map, ``robot_radius + safety_margin`` against every moving obstacle within reach;
    an obstacle is *triggered* when inside ``sensing_range`` or predicted to come
    within the safety distance of the USV's present motion inside the horizon.
    """

    def __init__(
        self,
        params: DWAParams,
        vehicle: VehicleParams,
        grid: GridMap,
        control_period: float,
        current: tuple[float, float],
    ) -> None:
        self.params = params
        self.vehicle = vehicle
        self.grid = grid
        self.view = grid.kernel_view
        self.control_period = float(control_period)
        self.current = (float(current[0]), float(current[1]))
        self.n_steps = round(params.predict_time / params.dt)
        # Gaps above this [m, hull centre] change nothing: the clearance critic caps
        # them and V_a (v <= sqrt(2 gap a)) no longer binds.
        self.gap_cap = vehicle.robot_radius + max(
            params.clearance_cap,
            params.static_margin,
            vehicle.v_max**2 / (2.0 * vehicle.a_v_max),
            vehicle.omega_max**2 / (2.0 * vehicle.a_omega_max),
        )

    def generate(
        self,
        state: State,
        v_cap: float,
        obstacles: ObstacleSnapshot,
        goal: np.ndarray,
        track: np.ndarray | None = None,
    ) -> Rollout:
        """Sample (speeds capped at ``v_cap`` [m/s]), roll out and screen one step.

        ``track`` (K + 1, m, 2) [m]: the obstacles' predicted centres at the rollout
        steps (default: constant velocity)."""
        p, veh = self.params, self.vehicle
        vs, ws, accs = sampler.sample_window(
            state.u,
            state.r,
            veh,
            self.control_period,
            p.v_samples,
            p.omega_samples,
            v_cap,
            p.accelerating_samples,
        )
        vs[0], ws[0] = min(max(state.u, veh.v_min), veh.v_max), state.r  # present motion
        samples = SampleSet(vs, ws, accs, float(min(veh.v_max, v_cap)))
        ro = self.roll(state, samples, obstacles, goal, track)
        if p.braking_samples and _horizon_binds(ro):
            ro = self.roll(state, _with_braking(samples, veh.a_v_max), obstacles, goal, track)
        return ro

    def roll(
        self,
        state: State,
        samples: SampleSet,
        obstacles: ObstacleSnapshot,
        goal: np.ndarray,
        track: np.ndarray | None = None,
    ) -> Rollout:
        """Roll given ``samples`` out from ``state`` and screen them (``track``: as
        :meth:`generate`)."""
        p, veh, view = self.params, self.vehicle, self.view
        x, y, psi = float(state.x), float(state.y), float(state.psi)
        m = len(obstacles)
        r_d = veh.robot_radius + p.safety_margin
        res = view.resolution
        c0 = res * clearance_at(
            view.left, view.right, (x - view.origin_x) / res, (y - view.origin_y) / res, 1e300
        )
        pos = np.ascontiguousarray(obstacles.positions, dtype=np.float64).reshape(m, 2)
        vel = np.ascontiguousarray(obstacles.velocities, dtype=np.float64).reshape(m, 2)
        radii = np.ascontiguousarray(obstacles.radii, dtype=np.float64).reshape(m)
        if track is None:
            track = obstacles.predict(p.predict_time, p.dt)
        track = np.ascontiguousarray(track, dtype=np.float64).reshape(self.n_steps + 1, m, 2)
        growth = float(p.prediction_growth)
        speed, d0, active, in_range = _prepare_obstacles(
            x=x,
            y=y,
            pos=pos,
            vel=vel,
            radii=radii,
            track=track,
            grown=growth * p.predict_time,
            reach=veh.v_max * p.predict_time,
            margin=r_d + p.caution_margin + veh.v_max * p.dt,
            sensing=veh.robot_radius + p.sensing_range,
        )
        obs = ObstacleArrays(
            pos=pos,
            vel=vel,
            radius=radii,
            speed=speed,
            margin=np.full(m, r_d),
            present=d0 - 1e-9,
            caution=np.full(m, r_d + p.caution_margin),
            active=active,
            in_range=in_range,
            trigger_dist=float(r_d),
            track=track,
            growth=growth,
        )
        setup = RolloutSetup(
            x0=x,
            y0=y,
            psi0=psi,
            drift_x=self.current[0],
            drift_y=self.current[1],
            goal_x=float(goal[0]),
            goal_y=float(goal[1]),
            goal_tolerance=float(p.goal_tolerance),
            dt=float(p.dt),
            n_steps=self.n_steps,
            horizon=float(p.predict_time),
        )
        limits = KernelLimits(
            float(self.gap_cap),
            float(veh.robot_radius + max(p.clearance_cap, p.static_margin)),
            not p.va_static_only,
            float(veh.a_v_max),
            float(veh.a_omega_max),
            float(veh.robot_radius + p.static_margin),
            float(c0 - 1e-9),
            float(veh.robot_radius),
        )
        result = rollout(setup, samples, view, limits, obs)
        admissible = result.admissible
        if p.va_distance == "stopping" and p.va_static_only:
            admissible = _stops_in_time(result, samples, setup, veh.a_v_max)
        screening = Screening(result.gap, result.feasible, admissible, result.time_to_caution)
        return Rollout(samples, setup, view, limits, obs, result, screening)


@numba.njit(cache=True)
def _prepare_obstacles(
    x: float,
    y: float,
    pos: np.ndarray,
    vel: np.ndarray,
    radii: np.ndarray,
    track: np.ndarray,
    grown: float,
    reach: float,
    margin: float,
    sensing: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Speeds, present gaps to the rims, which obstacles can matter within ``reach``
    (+ ``margin``) along their predicted ``track`` (K + 1, m, 2) with radii grown by at
    most ``grown`` [m], and which are inside the sensing range."""
    m = pos.shape[0]
    n_steps = track.shape[0] - 1
    speed = np.empty(m)
    d0 = np.empty(m)
    active = np.zeros(m, dtype=np.bool_)
    in_range = np.zeros(m, dtype=np.bool_)
    for j in range(m):
        speed[j] = math.hypot(vel[j, 0], vel[j, 1])
        closest2 = np.inf  # squared, at the rollout steps
        for k in range(n_steps + 1):
            ox = track[k, j, 0] - x
            oy = track[k, j, 1] - y
            closest2 = min(closest2, ox * ox + oy * oy)
        step = 0.0
        for k in range(n_steps):  # the longest step of the track
            dx = track[k + 1, j, 0] - track[k, j, 0]
            dy = track[k + 1, j, 1] - track[k, j, 1]
            step = max(step, math.hypot(dx, dy))
        d0[j] = math.hypot(pos[j, 0] - x, pos[j, 1] - y) - radii[j]
        active[j] = math.sqrt(closest2) - radii[j] - grown <= reach + margin + step
        in_range[j] = d0[j] <= sensing
    return speed, d0, active, in_range


def _stops_in_time(
    result: RolloutResult, samples: SampleSet, setup: RolloutSetup, a_v_max: float
) -> np.ndarray:
    """V_a with ``dist`` = the run before the first contact (``va_distance: stopping``).

    A collision-free sample is admissible when its peak speed can be braked to rest
    (at ``a_v_max``) within the distance it runs over the horizon, all of it clear of
    the map; one that ends at the goal was checked for stopping there by the kernel.
    The least gap beside the way (the ``gap`` reading) does not bound the speed: a
    passage a hair wider than the hull is driven at the speed its length allows.
    """
    xs, ys, end = result.xs, result.ys, result.end_step
    steps = np.hypot(np.diff(xs, axis=0), np.diff(ys, axis=0))  # (T, S) [m]
    run = np.cumsum(steps, axis=0)[-1]
    v_peak = np.where(
        samples.accel > 0.0,
        np.minimum(samples.v_top, samples.surge + samples.accel * setup.horizon),
        samples.surge,
    )
    at_goal = end < setup.n_steps
    stops = v_peak * v_peak <= 2.0 * a_v_max * run + 1e-12
    return result.feasible & (stops | at_goal)


def _horizon_binds(ro: Rollout) -> bool:
    """No moving obstacle can matter, and every sample at the window's top speed (above
    rest) meets the map within the horizon: the constant-speed samples' horizon, not
    the vessel's ability to stop, limits the speed (a bend in a narrow passage)."""
    s = ro.samples
    if ro.obstacles.active.any() or s.surge.size < 4:
        return False
    top = s.surge[3:].max()
    at_top = (s.surge == top) & (s.accel == 0.0)
    return bool(top > 0.0 and not np.any(ro.screening.feasible & at_top))


def _with_braking(samples: SampleSet, a_v_max: float) -> SampleSet:
    """``samples`` and a braking copy of each constant-speed one under way (its first
    step at its speed, then slowing at ``a_v_max`` to rest, yaw rate held): the
    dynamic window of Fox et al. (1997), where a command is admissible when the vessel
    can still stop on its arc before the first contact."""
    moving = np.flatnonzero((samples.accel == 0.0) & (samples.surge > 0.0))
    moving = moving[moving >= 3]  # (0-2: the present motion and the two brakes)
    return SampleSet(
        np.concatenate([samples.surge, samples.surge[moving]]),
        np.concatenate([samples.yaw_rate, samples.yaw_rate[moving]]),
        np.concatenate([samples.accel, np.full(moving.size, -a_v_max)]),
        samples.v_top,
    )
