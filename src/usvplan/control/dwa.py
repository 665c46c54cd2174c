"""The Dynamic Window Approach with moving obstacles (paper 3.2, SPEC section 8).

One :meth:`DWA.compute` call:

1. finds the look-ahead point: the path point ``max(lookahead, 1.5 v_max
   predict_time)`` metres (arc length) beyond the path point nearest to the USV
   (searched forward from the last one, so progress along the path is monotonic);
   the floor keeps every trajectory's end short of it, so that the heading and
   progress critics never reward stopping short of an overshoot. Where the path
   turns round a wall that point lies across it, and steering at it drives the
   USV into the pocket in front of the wall: with ``lookahead_visible`` (default)
   it is pulled back along the path to the farthest point the hull can drive to
   in a straight line, keeping what the rollouts keep (``robot_radius +
   static_margin``, or as much as the ends of the line keep); if there is none,
   the far point stays;
2. samples the dynamic window V_m ∩ V_d (:mod:`usvplan.control.sampler`) over the
   control period, with the speed capped by ``sqrt(2 a_v_max d_goal)`` so that the
   USV can stop at the goal, and — once the look-ahead point is the goal — by
   ``d_goal / predict_time``, so that no trajectory overshoots it (else the heading
   critic turns around past the goal and the USV orbits it);
3. predicts the moving obstacles at constant velocity over the horizon and rolls
   every sample out at once (:mod:`usvplan.control._rollout`);
4. discards every sample whose hull disc (``robot_radius + static_margin`` against
   the true map, ``robot_radius + safety_margin`` against every moving obstacle
   within reach) is touched at a checked point of the horizon, the thresholds being
   enlarged so that nothing is missed between points. If the USV is already closer
   than a margin, the threshold becomes its present distance (it may not get
   closer), never less than the hull itself;
5. decides which moving obstacles are *triggered*: inside ``sensing_range``, or
   predicted to come within the safety distance of the USV's present motion inside
   the horizon. Only triggered obstacles enter the clearance and time critics;
   V_a (Eq. 18-19: ``v <= sqrt(2 dist a_v_max)``, ``|omega| <= sqrt(2 dist
   a_omega_max)``) takes ``dist`` from the map only (``va_static_only``, default;
   braking is no defence against a disc that closes in, and slowing down for a
   disc coming from behind lets it catch up), or from the map and the triggered
   obstacles as in the paper;
6. prefers the samples whose *end* has a way out: a sample can be collision-free
   over the horizon and still leave the USV (slow, or stopped) in a closing disc's
   way just beyond it. Over one more horizon the USV stops or holds course, the
   triggered discs go on; if one of the two keeps ``robot_radius + safety_margin``
   (and holding course stays clear of the map) the end has a way out. When no
   admissible sample has one, the samples within 5 cm of the largest margin are
   kept (an early evasion);
7. scores the admissible samples with the normalised critics of Eq. 22 and returns
   the best; ties go to the lowest sample index (sample 0 is the current motion).

A trajectory that enters the goal disc (``goal_tolerance``) ends there when its
speed can be braked to rest inside the free disc around that point: the run ends
at the goal, and the rest of a constant-speed rollout, which may run on into a
wall just behind the goal, never happens.

If V_a rejects every collision-free sample (it can, when a moving obstacle closes
in and only a fast escape is free), V_a is relaxed for that step
(``info["va_relaxed"]``): stopping in the obstacle's way would be worse. When no
sample is collision-free it brakes, ``v -> v_min`` at full deceleration, reported
as ``status="braking"``; the yaw rate is that of the hardest-braking sample whose
collision comes latest (dodging a moving obstacle), or, if that makes no
difference and the USV is at rest, a turn in place (a disc turning in place cannot
hit anything) toward an escape across the nearest closing obstacle's course, or
toward the look-ahead point when nothing is closing.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import Any

import numba
import numpy as np

from usvplan.control import sampler
from usvplan.control._rollout import escape_margin, rollout, rollout_outputs, screen
from usvplan.control.critics import CRITICS, Critic, CriticContext, Rollouts
from usvplan.maps._distance import clearance_at
from usvplan.maps.grid import GridMap
from usvplan.params import Params, param
from usvplan.sim.obstacles import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams, wrap_angle

__all__ = ["DWA", "Command", "DWAParams"]


@dataclasses.dataclass(frozen=True)
class DWAParams(Params):
    """Parameters of the DWA controller (SI units)."""

    dt: float = param(0.1, unit="s", low=0.0, low_open=True, doc="rollout step (paper T)")
    predict_time: float = param(3.0, unit="s", low=0.0, low_open=True, doc="horizon")
    v_samples: int = param(20, low=1, high=200, doc="speed samples across the window")
    omega_samples: int = param(
        18, low=1, high=200, doc="yaw-rate samples across the window (+ 0 and the present one)"
    )
    alpha: float = param(1.0, low=0.0, doc="weight of the heading critic")
    beta: float = param(0.3, low=0.0, doc="weight of the clearance critic")
    gamma: float = param(0.4, low=0.0, doc="weight of the velocity critic")
    delta: float = param(0.3, low=0.0, doc="weight of the time (to collision) critic")
    progress_weight: float = param(0.5, low=0.0, doc="weight of the progress critic")
    smoothness_weight: float = param(0.2, low=0.0, doc="weight of the smoothness critic")
    clearance_cap: float = param(1.0, unit="m", low=0.0, low_open=True, doc="clearance cap")
    sensing_range: float = param(5.0, unit="m", low=0.0, doc="moving obstacles trigger range")
    safety_margin: float = param(
        0.4, unit="m", low=0.0, doc="kept between hull and moving obstacles (paper safe radius)"
    )
    static_margin: float = param(0.1, unit="m", low=0.0, doc="kept between hull and the map")
    caution_margin: float = param(
        0.5, unit="m", low=0.0, doc="beyond the margins: distance that counts for the time critic"
    )
    lookahead: float = param(2.0, unit="m", low=0.0, low_open=True, doc="look-ahead distance")
    lookahead_visible: bool = param(
        True, doc="pull the look-ahead point back until the hull can drive straight to it"
    )
    goal_tolerance: float = param(0.3, unit="m", low=0.0, low_open=True, doc="goal reached")
    va_static_only: bool = param(
        True,
        doc="V_a (Eq. 18-19) counts the map only: braking is no defence from a moving disc",
    )
    accelerating_samples: bool = param(
        True, doc="add samples whose rollouts keep accelerating to the top speed"
    )
    stuck_time: float = param(
        30.0, unit="s", low=0.0, low_open=True, doc="no progress for this long = stuck"
    )
    stuck_progress: float = param(
        0.1,
        unit="m",
        low=0.0,
        low_open=True,
        doc="progress along the path, or approach to the goal, that resets the stuck timer",
    )

    def _check(self) -> None:
        from usvplan.errors import ParameterError

        steps = self.predict_time / self.dt
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise ParameterError(
                f"predict_time: must be a whole multiple of dt ({self.dt}), got {self.predict_time}"
            )


@dataclasses.dataclass(frozen=True)
class Command:
    """The controller's output: commanded surge ``v`` [m/s] and yaw rate ``omega`` [rad/s].

    ``status`` is ``"ok"``, ``"evading"`` (no collision-free sample: the one that
    keeps out of a moving obstacle's way longest), ``"braking"`` (nothing better
    than braking) or ``"goal"``.
    """

    v: float
    omega: float
    status: str
    info: dict[str, Any] = dataclasses.field(default_factory=dict)


def _densify(path: np.ndarray, spacing: float) -> np.ndarray:
    """Insert points so that consecutive path points are at most ``spacing`` apart."""
    if len(path) < 2:
        return path.copy()
    out = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
        out.append(a + (b - a) * (np.arange(1, n + 1)[:, None] / n))
    return np.vstack(out)


@numba.njit(cache=True)
def _prepare_obstacles(
    x: float,
    y: float,
    pos: np.ndarray,
    vel: np.ndarray,
    radii: np.ndarray,
    dt: float,
    n_steps: int,
    reach: float,
    margin: float,
    sensing: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Speeds, present gaps to the rims, which obstacles can matter within ``reach``
    (+ ``margin``) at constant velocity, and which are inside the sensing range."""
    m = pos.shape[0]
    speed = np.empty(m)
    d0 = np.empty(m)
    active = np.zeros(m, dtype=np.bool_)
    in_range = np.zeros(m, dtype=np.bool_)
    for j in range(m):
        speed[j] = math.hypot(vel[j, 0], vel[j, 1])
        closest2 = np.inf  # squared, at the rollout steps
        for k in range(n_steps + 1):
            ox = pos[j, 0] + k * dt * vel[j, 0] - x
            oy = pos[j, 1] + k * dt * vel[j, 1] - y
            closest2 = min(closest2, ox * ox + oy * oy)
        d0[j] = math.hypot(pos[j, 0] - x, pos[j, 1] - y) - radii[j]
        active[j] = math.sqrt(closest2) - radii[j] <= reach + margin + speed[j] * dt
        in_range[j] = d0[j] <= sensing
    return speed, d0, active, in_range


def _trajectories(
    x: float,
    y: float,
    psi: float,
    vs: np.ndarray,
    ws: np.ndarray,
    accs: np.ndarray,
    v_top: float,
    current: tuple[float, float],
    dt: float,
    n_steps: int,
) -> np.ndarray:
    """Positions (n, n_steps, 2) [m] of the samples at steps 1..n_steps, as the kernel rolls them.

    Exact arcs per step (chord ``v dt sinc(w dt / 2)`` at the mid-step heading); the
    accelerating samples' speed grows by ``acc dt`` per step up to ``v_top``.
    """
    k = np.arange(n_steps)[None, :]
    speed = np.where(
        accs[:, None] > 0.0, np.minimum(v_top, vs[:, None] + accs[:, None] * k * dt), vs[:, None]
    )
    sinc = dt * np.sinc(ws * dt / (2.0 * np.pi))  # numpy's sinc is sin(pi x) / (pi x)
    mid = psi + (k + 0.5) * ws[:, None] * dt
    step_x = speed * sinc[:, None] * np.cos(mid) + current[0] * dt
    step_y = speed * sinc[:, None] * np.sin(mid) + current[1] * dt
    return np.stack([x + np.cumsum(step_x, axis=1), y + np.cumsum(step_y, axis=1)], axis=-1)


@numba.njit(cache=True)
def _add_normalised(total: np.ndarray, raw: np.ndarray, weight: float) -> None:
    """``total += weight * raw / sum(raw)`` (Eq. 22's normalisation); nothing if the sum is 0."""
    s = 0.0
    for i in range(raw.shape[0]):
        s += raw[i]
    if s > 0.0:
        f = weight / s
        for i in range(raw.shape[0]):
            total[i] += f * raw[i]


@numba.njit(cache=True)
def _gather(
    keep: np.ndarray,
    vs: np.ndarray,
    ws: np.ndarray,
    end_pose: np.ndarray,
    gap: np.ndarray,
    ttc: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(indices, vs, ws, end_pose, gap, ttc)`` of the ``keep`` samples, in one pass
    (half the time of five fancy indexings, every control step)."""
    n = 0
    for i in range(keep.shape[0]):
        n += keep[i]
    idx = np.empty(n, dtype=np.int64)
    out_v, out_w, out_g, out_t = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    out_e = np.empty((n, 3))
    k = 0
    for i in range(keep.shape[0]):
        if keep[i]:
            idx[k] = i
            out_v[k], out_w[k], out_g[k], out_t[k] = vs[i], ws[i], gap[i], ttc[i]
            out_e[k, 0], out_e[k, 1], out_e[k, 2] = end_pose[i, 0], end_pose[i, 1], end_pose[i, 2]
            k += 1
    return idx, out_v, out_w, out_e, out_g, out_t


@numba.njit(cache=True)
def _lookahead(
    path: np.ndarray, arc: np.ndarray, index: int, window: int, x: float, y: float, ahead: float
) -> tuple[int, int]:
    """(nearest path index in ``[index, index + window)``, index ``ahead`` m further on)."""
    best, best_d = index, np.inf
    for k in range(index, min(path.shape[0], index + window)):
        d = (path[k, 0] - x) ** 2 + (path[k, 1] - y) ** 2
        if d < best_d:  # first minimum wins ties
            best, best_d = k, d
    j = int(np.searchsorted(arc, arc[best] + ahead))
    return best, min(j, path.shape[0] - 1)


@numba.njit(cache=True)
def _visible(
    left: np.ndarray,
    right: np.ndarray,
    gx0: float,
    gy0: float,
    gx1: float,
    gy1: float,
    need: float,
) -> bool:
    """Whether every point of the segment (grid units) keeps ``need`` cells from the map
    (checked every quarter cell), or as much as its ends keep if that is less (a path
    may end closer to the shore than the hull radius)."""
    need = min(
        need, clearance_at(left, right, gx0, gy0, need), clearance_at(left, right, gx1, gy1, need)
    )
    need *= 1.0 - 1e-9
    n = max(1, math.ceil(4.0 * math.hypot(gx1 - gx0, gy1 - gy0)))
    for q in range(1, n + 1):
        f = q / n
        if clearance_at(left, right, gx0 + f * (gx1 - gx0), gy0 + f * (gy1 - gy0), need) < need:
            return False
    return True


@numba.njit(cache=True)
def _visible_target(
    path: np.ndarray,
    nearest: int,
    target: int,
    x: float,
    y: float,
    left: np.ndarray,
    right: np.ndarray,
    origin_x: float,
    origin_y: float,
    resolution: float,
    need: float,
    stride: int,
) -> int:
    """The farthest path index in ``(nearest, target]`` whose straight line from (x, y)
    keeps ``need`` [m] from the map (:func:`_visible`), or ``target`` if there is none.

    Searched back from ``target`` ``stride`` points at a time, then point by point
    over the last stride beyond the hit (the first visible point may lie just past a
    corner). With nothing in sight (the USV hugs a wall) the far target gives the
    path's direction, better than a point under the USV's own hull.
    """
    gx, gy = (x - origin_x) / resolution, (y - origin_y) / resolution
    need_cells = need / resolution

    def sees(j: int) -> bool:
        px = (path[j, 0] - origin_x) / resolution
        py = (path[j, 1] - origin_y) / resolution
        return _visible(left, right, gx, gy, px, py, need_cells)

    hit = nearest
    j = target
    while j > nearest:
        if sees(j):
            hit = j
            break
        j -= stride
    if hit == target:
        return target
    for k in range(min(target, hit + stride - 1), hit, -1):  # farthest first
        if sees(k):
            return k
    return hit if hit > nearest else target


class DWA:
    """DWA controller for one vehicle on one map.

    Parameters
    ----------
    params : DWAParams
    vehicle : VehicleParams
    grid : GridMap
        The *true* map (not inflated): collisions are checked against it.
    control_period : float, optional
        Time [s] a command is held; the window of Eq. 17 spans it. Default ``params.dt``.
    current : (float, float)
        Known uniform water current [m/s] (world frame); the rollouts drift with it.

    Examples
    --------
    >>> import numpy as np
    >>> from usvplan.maps.grid import GridMap
    >>> grid = GridMap(np.zeros((10, 10), bool))
    >>> dwa = DWA(DWAParams(), VehicleParams(v_max=1.0), grid, control_period=0.5)
    >>> dwa.reset(np.array([[1.0, 5.0], [9.0, 5.0]]))
    >>> cmd = dwa.compute(State(1.0, 5.0, 0.0), ObstacleSnapshot.empty(), 0.0)
    >>> cmd.status, round(cmd.v, 3), round(cmd.omega, 3)
    ('ok', 0.25, 0.0)
    """

    def __init__(
        self,
        params: DWAParams,
        vehicle: VehicleParams,
        grid: GridMap,
        control_period: float | None = None,
        current: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        self.params = params
        self.current = (float(current[0]), float(current[1]))
        self.vehicle = vehicle
        self.grid = grid
        self.control_period = float(control_period or params.dt)
        self.n_steps = round(params.predict_time / params.dt)
        # Gaps above this [m, hull centre] change nothing: the clearance critic caps
        # them and V_a (v <= sqrt(2 gap a)) no longer binds.
        self.gap_cap = vehicle.robot_radius + max(
            params.clearance_cap,
            params.static_margin,
            vehicle.v_max**2 / (2.0 * vehicle.a_v_max),
            vehicle.omega_max**2 / (2.0 * vehicle.a_omega_max),
        )
        left, right = grid._row_tables
        self._left, self._right = left, right
        self._field = np.ascontiguousarray(grid.clearance_field / grid.resolution)
        p = params
        self.critics: list[Critic] = [
            CRITICS.make({"type": "heading", "weight": p.alpha}),
            CRITICS.make({"type": "clearance", "weight": p.beta, "cap": p.clearance_cap}),
            CRITICS.make({"type": "velocity", "weight": p.gamma}),
            CRITICS.make({"type": "time", "weight": p.delta}),
            CRITICS.make({"type": "progress", "weight": p.progress_weight}),
            CRITICS.make({"type": "smoothness", "weight": p.smoothness_weight}),
        ]
        self.path = np.zeros((0, 2))
        self._index = 0
        self._index_target = 0

    # -- path -------------------------------------------------------------------
    def reset(self, path: np.ndarray) -> None:
        """Follow a new global ``path`` ((N, 2) world metres, start -> goal)."""
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(path) == 0:
            raise ValueError("path must contain at least one point")
        self.path = _densify(path, 0.25 * self.grid.resolution)
        seg = np.hypot(*np.diff(self.path, axis=0).T) if len(self.path) > 1 else np.zeros(0)
        self._arc = np.concatenate([[0.0], np.cumsum(seg)])
        self._index = 0

    @property
    def goal(self) -> np.ndarray:
        """Last point of the path [m]."""
        return self.path[-1]

    @property
    def remaining(self) -> float:
        """Arc length [m] of the path from the progress index to the goal.

        It only shrinks as the USV advances along the path (the index moves forward
        only), also along a detour that leads away from the goal for a while.
        """
        return float(self._arc[-1] - self._arc[self._index])

    def lookahead_point(self, x: float, y: float) -> np.ndarray:
        """Advance the progress index to the nearest path point; return the look-ahead point."""
        window = max(8, int(4 * self.params.lookahead / (0.25 * self.grid.resolution)))
        reach = self.vehicle.v_max * self.params.predict_time
        self._index, j = _lookahead(
            self.path, self._arc, self._index, window, x, y, max(self.params.lookahead, 1.5 * reach)
        )
        if self.params.lookahead_visible:
            # A point far along a path that turns round a wall lies across the wall:
            # steering at it drives into the pocket in front of it.
            grid = self.grid
            j = _visible_target(
                self.path,
                self._index,
                j,
                x,
                y,
                self._left,
                self._right,
                grid.origin[0],
                grid.origin[1],
                grid.resolution,
                self.vehicle.robot_radius + self.params.static_margin,
                4,  # path points every quarter cell (reset): back one cell at a time
            )
        self._index_target = j
        return self.path[j]

    # -- control ------------------------------------------------------------------
    def compute(self, state: State, obstacles: ObstacleSnapshot, t: float = 0.0) -> Command:
        """Command for the next control period at time ``t`` [s] (see module docs)."""
        p, veh = self.params, self.vehicle
        x, y, psi = float(state.x), float(state.y), float(state.psi)
        d_goal = math.hypot(self.goal[0] - x, self.goal[1] - y)
        target = self.lookahead_point(x, y)
        if d_goal <= p.goal_tolerance:
            return Command(veh.v_min, 0.0, "goal", {"target": target, "t": t})
        v_cap = math.sqrt(2.0 * veh.a_v_max * d_goal)
        if self._index_target >= len(self.path) - 1:
            # The look-ahead point is the goal: do not overshoot it within the horizon
            # (trajectories ending past the goal turn the heading critic around and a
            # DWA orbits the goal).
            # (plus the current's speed: it is a cap on the speed through the water)
            # Trajectories may end up to goal_tolerance past it (they pass through the
            # goal disc first): with a cap of d_goal / T alone the approach decays
            # exponentially (time constant T) and a 4 s horizon needs ~10 s for the last 3 m.
            v_cap = min(
                v_cap, (d_goal + p.goal_tolerance) / p.predict_time + math.hypot(*self.current)
            )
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
        ro = self._roll(x, y, psi, vs, ws, accs, min(veh.v_max, v_cap), obstacles)
        v_top = min(veh.v_max, v_cap)
        n = vs.size
        gap, ttc = np.empty(n), np.empty(n)
        feasible, admissible = np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.bool_)
        triggered = ro["triggered"]
        screen(
            vs,
            ws,
            accs,
            v_top,
            p.predict_time,
            p.dt,
            veh.robot_radius,
            veh.a_v_max,
            veh.a_omega_max,
            self.n_steps,
            ro["min_gap"],
            ro["min_static"] if p.va_static_only else ro["min_gap"],
            ro["collide_step"],
            ro["caution_step"],
            gap,
            feasible,
            admissible,
            ttc,
        )
        n_feasible, n_admissible = (
            int(np.count_nonzero(feasible)),
            int(np.count_nonzero(admissible)),
        )
        info: dict[str, Any] = {
            "t": t,
            "target": target,
            "n_samples": n,
            "n_feasible": n_feasible,
            "n_admissible": n_admissible,
            "triggered": np.flatnonzero(triggered),
        }
        # V_a (a braking-distance rule) can reject every collision-free sample when a
        # moving obstacle closes in; stopping in its way is worse, so it is then relaxed.
        info["va_relaxed"] = n_feasible > 0 and n_admissible == 0
        if info["va_relaxed"]:
            admissible = feasible
        # Prefer samples that end with a way out: a sample may be collision-free over
        # the horizon and still leave the USV (slow, or stopped) in a closing disc's
        # way just beyond it — the DWA's horizon myopia that ends in a head-on hit.
        if n_feasible and triggered.any():
            margin = self._escape_at_end(vs, accs, v_top, ro, admissible)
            escape = margin >= 0.0
            info["trapped"] = int(np.count_nonzero(admissible & ~escape))
            if (admissible & escape).any():
                admissible = admissible & escape
            elif admissible.any():
                # no way out anywhere: evade early, among the ends that come least close
                best = margin[admissible].max()
                admissible = admissible & (margin >= best - 0.05)
        if n_feasible == 0:
            k = self._evasion(state, vs, ws, accs, v_top, ro, obstacles)
            if k >= 0:
                info.update(sample=k, acc=float(accs[k]), v_top=v_top)
                return Command(float(vs[k]), float(ws[k]), "evading", info)
            omega = self._brake_yaw(state, target, vs, ws, ro, obstacles)
            return Command(veh.v_min, omega, "braking", info)
        idx, *columns = _gather(admissible, vs, ws, ro["end_pose"], gap, ttc)
        rolls = Rollouts(*columns)
        ctx = CriticContext(
            x,
            y,
            psi,
            target,
            veh.v_max,
            p.predict_time,
            veh.robot_radius,
            veh.v_max * p.predict_time,
            float(state.r),
            veh.omega_max,
            p.goal_tolerance if self._index_target >= len(self.path) - 1 else 0.0,
        )
        total = np.zeros(idx.size)
        for critic in self.critics:
            if critic.weight == 0.0:
                continue
            critic.prepare(ctx)
            _add_normalised(
                total, np.asarray(critic.score(ctx, rolls), dtype=np.float64), critic.weight
            )
        best = int(np.argmax(total))
        k = int(idx[best])
        info.update(score=float(total[best]), sample=k, gap=float(gap[k]), ttc=float(ttc[k]))
        info.update(acc=float(accs[k]), v_top=v_top)
        return Command(float(vs[k]), float(ws[k]), "ok", info)

    def _evasion(
        self,
        state: State,
        vs: np.ndarray,
        ws: np.ndarray,
        accs: np.ndarray,
        v_top: float,
        ro: dict[str, np.ndarray],
        obstacles: ObstacleSnapshot,
    ) -> int:
        """Sample that keeps farthest from the moving obstacles, or -1 to brake.

        With no collision-free sample, standing still (or braking) in a closing
        obstacle's way only waits for the hit. Candidates are the samples clear of
        the map over the whole horizon that can still stop within their gap to it
        (V_a of Eq. 18 on the map alone), so the map stays as safe as when braking;
        each is rolled out again over the whole horizon (the kernel stops at the
        first contact) and the one with the largest predicted minimum distance to
        the moving obstacles wins (ties: the lower index). -1 when there is no
        candidate or the winner is a braking sample.
        """
        veh, p, never = self.vehicle, self.params, self.n_steps + 1
        v_peak = np.where(accs > 0.0, np.minimum(v_top, vs + accs * p.predict_time), vs)
        static_gap = np.maximum(ro["min_static"] - veh.robot_radius, 0.0)
        clear = (ro["static_step"] == never) & (
            v_peak <= np.sqrt(2.0 * static_gap * veh.a_v_max) + 1e-12
        )
        if not clear.any() or len(obstacles) == 0:
            return -1
        idx = np.flatnonzero(clear)
        xy = _trajectories(
            state.x,
            state.y,
            state.psi,
            vs[idx],
            ws[idx],
            accs[idx],
            v_top,
            self.current,
            p.dt,
            self.n_steps,
        )  # (n, K, 2), steps 1..K
        k = np.arange(1, self.n_steps + 1)[:, None] * p.dt
        obs = obstacles.positions[None, :, :] + k[:, :, None] * obstacles.velocities[None, :, :]
        rel = xy[:, :, None, :] - obs[None, :, :, :]  # (n, K, m, 2)
        dist = np.hypot(rel[..., 0], rel[..., 1]) - obstacles.radii
        best = int(idx[np.argmax(dist.min(axis=(1, 2)))])  # first maximum: lowest index
        return -1 if vs[best] <= vs[1] + 1e-12 else best

    def _escape_at_end(
        self,
        vs: np.ndarray,
        accs: np.ndarray,
        v_top: float,
        ro: dict[str, np.ndarray],
        wanted: np.ndarray,
    ) -> np.ndarray:
        """Per ``wanted`` sample (else ``-inf``): how far [m] its end stays out of the way.

        "The way" is that of the triggered obstacles; ``ro`` is :meth:`_roll`'s result.

        Over one more horizon after the trajectory's end, the USV either holds its
        end speed and heading or stops (drifting with the current); the triggered
        obstacles go on at constant velocity. The result is the better of the two
        of the smallest hull-rim distance minus ``robot_radius + safety_margin``
        (closed-form closest approach of two linear motions); holding course into
        the map scores ``-inf``. ``>= 0``: the end has a way out (then the value
        may be that of stopping only; :func:`usvplan.control._rollout.escape_margin`).
        """
        p, veh, grid = self.params, self.vehicle, self.grid
        out = np.empty(vs.size)
        escape_margin(
            vs,
            accs,
            v_top,
            ro["end_pose"],
            ro["obs_pos"],
            ro["obs_vel"],
            ro["obs_radius"],
            ro["triggered"],
            p.predict_time,
            self.current[0],
            self.current[1],
            veh.robot_radius + p.safety_margin - 1e-9,
            self._left,
            self._right,
            self._field,
            grid.origin[0],
            grid.origin[1],
            grid.resolution,
            veh.robot_radius + p.static_margin,
            wanted,
            out,
        )
        return out

    def _brake_yaw(
        self,
        state: State,
        target: np.ndarray,
        vs: np.ndarray,
        ws: np.ndarray,
        ro: dict[str, np.ndarray],
        obstacles: ObstacleSnapshot,
    ) -> float:
        """Yaw rate while braking.

        Among the hardest-braking samples, the one whose collision comes latest (a
        moving obstacle may be dodged). If that does not discriminate and the USV is
        at rest (turning in place cannot hit anything), it turns toward an escape:
        across the course of the nearest closing obstacle, on the side away from its
        track — or, with no such threat, toward the look-ahead point.
        """
        veh = self.vehicle
        brake = np.flatnonzero(vs <= vs[1] + 1e-12)
        steps = ro["collide_step"][brake]
        if steps.max() > steps.min():
            best = brake[steps == steps.max()]
            return float(ws[best[np.argmax(ro["min_static"][best])]])
        if state.u > veh.v_min + 1e-9 or veh.v_min != 0.0:
            return 0.0
        heading = math.atan2(target[1] - state.y, target[0] - state.x)
        if len(obstacles):
            rel = np.array([state.x, state.y]) - obstacles.positions
            closing = (rel * obstacles.velocities).sum(axis=1) > 0.0
            if closing.any():
                gaps = np.hypot(rel[:, 0], rel[:, 1]) - obstacles.radii
                j = int(np.flatnonzero(closing)[np.argmin(gaps[closing])])
                vx, vy = obstacles.velocities[j]
                side = 1.0 if vx * rel[j, 1] - vy * rel[j, 0] >= 0.0 else -1.0
                heading = math.atan2(vx, -vy) if side > 0 else math.atan2(-vx, vy)
        err = wrap_angle(heading - state.psi)
        return float(np.clip(err / self.control_period, -veh.omega_max, veh.omega_max))

    def _roll(
        self,
        x: float,
        y: float,
        psi: float,
        vs: np.ndarray,
        ws: np.ndarray,
        accs: np.ndarray,
        v_top: float,
        obstacles: ObstacleSnapshot,
    ) -> dict[str, np.ndarray]:
        """Run the kernel; thresholds and the trigger are decided here.

        Returns the kernel's outputs (:func:`~usvplan.control._rollout.rollout_outputs`)
        and the obstacle arrays it was given (``obs_pos``, ``obs_vel``, ``obs_radius``),
        for the escape rule to reuse.
        """
        p, veh, grid = self.params, self.vehicle, self.grid
        n, m = vs.size, len(obstacles)
        r_s = veh.robot_radius + p.static_margin
        r_d = veh.robot_radius + p.safety_margin
        res = grid.resolution
        c0 = res * clearance_at(
            self._left,
            self._right,
            (x - grid.origin[0]) / res,
            (y - grid.origin[1]) / res,
            1e300,
        )
        pos = np.ascontiguousarray(obstacles.positions, dtype=np.float64).reshape(m, 2)
        vel = np.ascontiguousarray(obstacles.velocities, dtype=np.float64).reshape(m, 2)
        radii = np.ascontiguousarray(obstacles.radii, dtype=np.float64).reshape(m)
        speed, d0, active, in_range = _prepare_obstacles(
            x,
            y,
            pos,
            vel,
            radii,
            p.dt,
            self.n_steps,
            veh.v_max * p.predict_time,
            r_d + p.caution_margin + veh.v_max * p.dt,
            veh.robot_radius + p.sensing_range,
        )
        out = rollout_outputs(n, m)
        rollout(
            x,
            y,
            psi,
            vs,
            ws,
            accs,
            v_top,
            self.current[0],
            self.current[1],
            float(self.goal[0]),
            float(self.goal[1]),
            p.goal_tolerance,
            p.dt,
            self.n_steps,
            self._left,
            self._right,
            self._field,
            grid.origin[0],
            grid.origin[1],
            grid.resolution,
            self.gap_cap,
            veh.robot_radius + max(p.clearance_cap, p.static_margin),
            not p.va_static_only,
            veh.a_v_max,
            veh.a_omega_max,
            r_s,
            c0 - 1e-9,
            veh.robot_radius,
            pos,
            vel,
            radii,
            speed,
            np.full(m, r_d),
            d0 - 1e-9,
            np.full(m, r_d + p.caution_margin),
            active,
            in_range,
            r_d,
            *out.values(),
        )
        out.update(obs_pos=pos, obs_vel=vel, obs_radius=radii)
        return out
