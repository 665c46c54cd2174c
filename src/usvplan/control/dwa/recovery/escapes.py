"""Escape manoeuvres: turn hard onto a new heading, then hold it, over two horizons.

The DWA's samples hold one yaw rate from the dynamic window over the whole horizon,
so from a straight run (``r = 0``) they turn at most ``a_omega_max * control_period``
[rad/s]: a 4 s horizon with ``a_omega_max = 50 deg/s^2`` and a 0.2 s control period
sees turns of at most 40 degrees. A vessel running along a shore with a disc closing
head-on then has no sample that gets out of the disc's way (every end is *trapped*,
:func:`usvplan.control.dwa.recovery.fallbacks.prefer_ways_out`), although turning round would:
it slows down, stops in the disc's path and is hit (Monte Carlo seeds 227 and 741).

:func:`escape_manoeuvre` rolls out manoeuvres the samples cannot express: for each
of ``n_headings`` headings evenly round the compass and a few speeds, the yaw rate
ramps at ``a_omega_max`` (up to ``omega_max``) toward the heading and the surge speed
at ``a_v_max`` toward the speed, both held per control period as the simulator holds
a command (the same acceleration-limited tracking and exact arcs as
:func:`usvplan.vehicle.model.step`). Over ``horizon`` seconds (the DWA gives two of
its horizons) each manoeuvre must keep the hull ``static_margin`` from the map
(no closer than now where it is closer already) and ``safety_margin`` from every
moving disc predicted at constant velocity (radius grown by ``growth * t``; no
closer than now where it is inside already). Among those that do (*clean*), the one
with the largest least gap to the discs (capped at ``gap_cap``) wins, ties within
5 cm going to the previous manoeuvre if it is still clean, then to the end nearest
the look-ahead point. The command is the manoeuvre's first setpoint.

The manoeuvres know no rules of the road; the DWA's critics do. With ``vetoed`` (the
step's critics, :class:`~usvplan.control.dwa.critics.step.StepCritics`) a clean
manoeuvre that some critic vetoes — a turn to port that rules 14, 15 or 17(c)
forbid, own hull entering a ship domain — is left out while a clean one that no
critic vetoes remains. Only when none does is a vetoed one taken (``departed``):
rules 2(b) and 17(b) allow departing from the rules to avoid immediate danger, and
every clean manoeuvre avoids a collision the DWA's samples do not.

Examples
--------
A vessel heading east along the southern shore, a disc closing head-on: the
manoeuvre turns to port (north), away from the shore and the disc's path.

>>> import numpy as np
>>> from usvplan.maps.grid import GridMap
>>> from usvplan.snapshot import ObstacleSnapshot
>>> from usvplan.vehicle.model import State, VehicleParams
>>> grid = GridMap(np.zeros((10, 14), bool))
>>> veh = VehicleParams(robot_radius=0.25, v_max=1.0, omega_max=0.785)
>>> disc = ObstacleSnapshot(np.array([[6.0, 0.6]]), np.array([[-0.4, 0.0]]), np.array([0.5]))
>>> m = escape_manoeuvre(State(2.0, 0.5, 0.0, 0.3), veh, grid, disc, target=np.array([9.0, 1.0]),
...     control_period=0.2, horizon=8.0, static_margin=0.1, safety_margin=0.3)
>>> bool(m.omega > 0.0), m.path.shape
(True, (80, 2))
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from usvplan.control.dwa.generator import Trajectories
from usvplan.control.dwa.params import DWAParams
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

__all__ = ["Escapes", "Manoeuvre", "escape_manoeuvre"]

_SUBSTEP = 0.1  # [s] the physics step the manoeuvres are checked at (at most)
_TIE = 0.05  # [m] gaps closer than this tie


class Manoeuvre(NamedTuple):
    """The chosen manoeuvre: first setpoint ``(surge [m/s], omega [rad/s])``, its heading
    [rad] and speed [m/s], its least hull gap to the discs [m] (at most the cap), the
    setpoints per control period ``commands`` (P, 2) and the positions ``path`` (P n, 2)
    [m] at every substep of ``substep`` [s]; ``departed``: the critics veto it and
    every clean manoeuvre (the rules give way to immediate danger, module docs)."""

    surge: float
    omega: float
    heading: float
    speed: float
    gap: float
    commands: np.ndarray
    path: np.ndarray
    substep: float
    departed: bool = False


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def escape_manoeuvre(
    state: State,
    vehicle: VehicleParams,
    grid: GridMap,
    obstacles: ObstacleSnapshot,
    target: np.ndarray,
    *,
    control_period: float,
    horizon: float,
    static_margin: float,
    safety_margin: float,
    growth: float = 0.0,
    current: tuple[float, float] = (0.0, 0.0),
    previous: tuple[float, float] | None = None,
    n_headings: int = 16,
    speed_fractions: tuple[float, ...] = (1.0, 0.5, 0.25),
    gap_cap: float = 1.0,
    vetoed: Callable[[Trajectories], np.ndarray] | None = None,
) -> Manoeuvre | None:
    """The best escape manoeuvre (module docs), or ``None`` if none is clean.

    Parameters
    ----------
    state : State
        Present pose and speeds (SI units, radians).
    target : (2,) array
        The look-ahead point [m] (ties go to the end nearest it).
    control_period : float
        Seconds [s] each setpoint is held.
    horizon : float
        Seconds [s] every manoeuvre is checked over.
    static_margin, safety_margin : float
        Metres [m] kept between the hull and the map / a moving disc.
    growth : float
        The predicted discs' radii grow by ``growth * t`` [m].
    previous : (heading [rad], speed [m/s]), optional
        The manoeuvre of the last control period (it wins ties).
    vetoed : callable, optional
        ``vetoed(traj) -> (C,) bool`` over manoeuvres as
        :class:`~usvplan.control.dwa.generator.Trajectories` (their states at every
        control period): which the critics veto (module docs).
    """
    heads = state.psi + 2.0 * np.pi * np.arange(n_headings) / n_headings
    speeds = vehicle.v_max * np.asarray(speed_fractions, dtype=float)
    heading = np.repeat(heads, speeds.size)
    speed = np.tile(speeds, n_headings)
    pts, psi, r_cmds, h = _roll_out(state, vehicle, heading, speed, control_period, horizon,
                                    current)  # fmt: skip
    hull = vehicle.robot_radius
    # the map: static_margin (no closer than now) at every substep (the physics step)
    here = float(grid.clearance([state.x, state.y])) - hull
    need_static = min(static_margin, max(here, 0.0)) - 1e-9
    cap = hull + need_static + 1.0
    static = grid.clearance(pts.reshape(-1, 2), cap=cap).reshape(pts.shape[:2]) - hull
    clean = (static >= need_static).all(axis=0)
    gap = np.full(heading.size, gap_cap)
    if len(obstacles):
        moving_clean, gap = _disc_gaps(state, obstacles, pts, h, hull, safety_margin, growth)
        clean &= moving_clean
        gap = np.minimum(gap, gap_cap)
    if not clean.any():
        return None
    departed = False
    if vetoed is not None:
        idx = np.flatnonzero(clean)
        per_period = pts.shape[0] // r_cmds.shape[0]  # substeps a control period
        bad = vetoed(_as_trajectories(state, pts[:, idx], psi[:, idx], per_period, h,
                                      speed[idx], r_cmds[0, idx], gap[idx]))  # fmt: skip
        if bad.all():  # every clean one is vetoed: depart from the rules (rule 2(b))
            departed = True
        else:
            clean[idx[bad]] = False
    pick = _choose(clean, gap, heading, speed, pts[-1], target, previous, n_headings)
    commands = np.column_stack([np.full(r_cmds.shape[0], speed[pick]), r_cmds[:, pick]])
    return Manoeuvre(
        surge=float(speed[pick]),
        omega=float(r_cmds[0, pick]),
        heading=float(_wrap(heading[pick : pick + 1])[0]),
        speed=float(speed[pick]),
        gap=float(gap[pick]),
        commands=commands,
        path=pts[:, pick].copy(),
        substep=h,
        departed=departed,
    )


def _as_trajectories(
    state: State,
    pts: np.ndarray,
    psi: np.ndarray,
    per_period: int,
    h: float,
    speed: np.ndarray,
    omega: np.ndarray,
    gap: np.ndarray,
) -> Trajectories:
    """Manoeuvres (positions ``pts`` (P n, C, 2) [m] and headings ``psi`` (P n, C) [rad]
    at every substep ``h`` [s], ``per_period`` substeps a control period) as the
    critics see samples: their states at the start and at every control period."""
    at = np.arange(per_period - 1, pts.shape[0], per_period)
    c = pts.shape[1]
    xs = np.vstack([np.full(c, state.x), pts[at, :, 0]])
    ys = np.vstack([np.full(c, state.y), pts[at, :, 1]])
    heads = np.vstack([np.full(c, state.psi), psi[at]])
    times = h * np.concatenate([[0.0], at + 1.0])
    end_pose = np.column_stack([xs[-1], ys[-1], heads[-1]])
    return Trajectories(
        v=speed, omega=omega, end_pose=end_pose, gap=gap,
        time_to_caution=np.full(c, times[-1]), xs=xs, ys=ys, times=times,
        psi0=float(state.psi), psi=heads,
    )  # fmt: skip


def _roll_out(
    state: State,
    vehicle: VehicleParams,
    heading: np.ndarray,
    speed: np.ndarray,
    control_period: float,
    horizon: float,
    current: tuple[float, float],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Turn onto each ``heading`` at each ``speed`` (``(C,)`` each) over ``horizon``:
    the positions ``(P n, C, 2)`` [m] and headings ``(P n, C)`` [rad] at every substep,
    the yaw-rate setpoints ``(P, C)`` [rad/s] per control period and the substep [s]."""
    n_sub = max(1, math.ceil(control_period / _SUBSTEP - 1e-9))
    h = control_period / n_sub
    n_periods = max(1, math.ceil(horizon / control_period - 1e-9))
    c = heading.size
    x, y, psi = np.full(c, state.x), np.full(c, state.y), np.full(c, state.psi)
    u, r = np.full(c, state.u), np.full(c, state.r)
    du, dr = vehicle.a_v_max * h, vehicle.a_omega_max * h
    pts = np.empty((n_periods * n_sub, c, 2))
    heads = np.empty((n_periods * n_sub, c))
    r_cmds = np.empty((n_periods, c))
    for p in range(n_periods):
        err = _wrap(heading - psi)
        # ramp down in time to stop on the heading: |r| <= sqrt(2 a |err|), <= |err| / period
        mag = np.minimum(vehicle.omega_max, np.sqrt(2.0 * vehicle.a_omega_max * np.abs(err)))
        r_cmd = np.sign(err) * np.minimum(mag, np.abs(err) / control_period)
        r_cmds[p] = r_cmd
        for s in range(n_sub):
            u = np.clip(u + np.clip(speed - u, -du, du), max(vehicle.v_min, 0.0), vehicle.v_max)
            r = np.clip(r + np.clip(r_cmd - r, -dr, dr), -vehicle.omega_max, vehicle.omega_max)
            k = h * np.sinc(r * h / (2.0 * np.pi))  # numpy's sinc is sin(pi x) / (pi x)
            mid = psi + 0.5 * r * h
            x = x + k * u * np.cos(mid) + current[0] * h
            y = y + k * u * np.sin(mid) + current[1] * h
            psi = psi + r * h
            pts[p * n_sub + s] = np.column_stack([x, y])
            heads[p * n_sub + s] = psi
    return pts, heads, r_cmds, h


def _disc_gaps(
    state: State,
    obstacles: ObstacleSnapshot,
    pts: np.ndarray,
    h: float,
    hull: float,
    safety_margin: float,
    growth: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Per manoeuvre ``(C,)``: whether it keeps ``safety_margin`` (no closer than now)
    from every predicted disc at every substep, and its least hull gap [m]."""
    t = h * np.arange(1, pts.shape[0] + 1)
    centres = obstacles.positions[None] + t[:, None, None] * obstacles.velocities[None]
    radii = obstacles.radii[None, :] + growth * t[:, None]  # (K, m)
    d = (
        np.hypot(
            pts[:, :, None, 0] - centres[:, None, :, 0],
            pts[:, :, None, 1] - centres[:, None, :, 1],
        )
        - radii[:, None, :]
        - hull
    )  # (K, C, m)
    now = np.hypot(*(np.array([state.x, state.y]) - obstacles.positions).T) - obstacles.radii
    need = np.minimum(safety_margin, np.maximum(now - hull, 0.0)) - 1e-9  # (m,)
    return (d >= need[None, None, :]).all(axis=(0, 2)), d.min(axis=(0, 2))


def _choose(
    clean: np.ndarray,
    gap: np.ndarray,
    heading: np.ndarray,
    speed: np.ndarray,
    end: np.ndarray,
    target: np.ndarray,
    previous: tuple[float, float] | None,
    n_headings: int,
) -> int:
    """The clean manoeuvre with the largest gap (within ``_TIE``); of those the previous
    one if it is there, else the one whose ``end`` ``(C, 2)`` is nearest ``target``."""
    to_target = np.hypot(end[:, 0] - target[0], end[:, 1] - target[1])
    best_gap = gap[clean].max()
    tied = clean & (gap >= best_gap - _TIE)
    if previous is not None:
        same = tied & (np.abs(_wrap(heading - previous[0])) < np.pi / n_headings + 1e-9)
        same &= np.abs(speed - previous[1]) < 1e-9
        if same.any():
            return int(np.flatnonzero(same)[0])
    cand = np.flatnonzero(tied)
    return int(cand[np.argmin(to_target[cand])])


# Control steps in a row with every admissible end trapped before an escape manoeuvre:
# a disc at the edge of the trigger traps the ends on single steps, and turning hard
# for those costs a detour (Monte Carlo seed 737 timed out so); a real trap persists.
_TRAPPED_STEPS = 2
_AT_REST = 0.02  # slower than this fraction of v_max counts as at rest
_STALL_TIME = 2.0  # [s] at rest, told to stay so, before a manoeuvre gets the USV going


class Escapes:
    """When the DWA turns to an escape manoeuvre, and which one (its state per run).

    Trapped: every admissible end without a way out for ``_TRAPPED_STEPS`` control
    steps in a row. Stalled: at rest (below 2 % of ``v_max``) with the best sample
    keeping it so for 2 s; only for a vessel that cannot back off (``may_stall``).
    ``params`` is the DWA's (``escape_manoeuvres``, ``predict_time``, the margins,
    ``prediction_growth``); manoeuvres are checked over two of its horizons.
    """

    def __init__(
        self,
        vehicle: VehicleParams,
        grid: GridMap,
        params: DWAParams,
        control_period: float,
        current: tuple[float, float],
        may_stall: bool,
    ) -> None:
        self.vehicle, self.grid, self.params = vehicle, grid, params
        self.control_period, self.current, self.may_stall = control_period, current, may_stall
        self._previous: tuple[float, float] | None = None  # last manoeuvre (heading, speed)
        self._trapped_steps = 0
        self._rest_since: float | None = None  # at rest, told to stay so, since [s]

    def reset(self) -> None:
        """Forget the counters and the last manoeuvre (a new path)."""
        self._previous = None
        self._trapped_steps = 0
        self._rest_since = None

    def trapped(self, all_trapped: bool) -> bool:
        """Count this step; whether every end has been trapped long enough to escape."""
        self._trapped_steps = self._trapped_steps + 1 if all_trapped else 0
        return self._trapped_steps >= _TRAPPED_STEPS

    def stalled(self, state: State, surge: float, t: float) -> bool:
        """Whether the USV has been at rest, told by ``surge`` to stay so, for 2 s."""
        rest = _AT_REST * self.vehicle.v_max
        if not self.may_stall or surge > rest or abs(float(state.u)) > rest:
            self._rest_since = None
            return False
        self._rest_since = t if self._rest_since is None else self._rest_since
        return t - self._rest_since >= _STALL_TIME - 1e-9

    def forget(self) -> None:
        """A sample was commanded: the next manoeuvre starts afresh."""
        self._previous = None

    def manoeuvre(
        self,
        state: State,
        obstacles: ObstacleSnapshot,
        target: np.ndarray,
        vetoed: Callable[[Trajectories], np.ndarray] | None = None,
    ) -> Manoeuvre | None:
        """The clean manoeuvre to command now (:func:`escape_manoeuvre`, keeping the
        critics' vetoes ``vetoed`` where one can), or ``None`` (also when
        ``escape_manoeuvres`` is off)."""
        p = self.params
        if not p.escape_manoeuvres:
            return None
        m = escape_manoeuvre(
            state,
            self.vehicle,
            self.grid,
            obstacles,
            target,
            control_period=self.control_period,
            horizon=2.0 * p.predict_time,
            static_margin=p.static_margin,
            safety_margin=p.safety_margin,
            growth=p.prediction_growth,
            current=self.current,
            previous=self._previous,
            vetoed=vetoed,
        )
        self._previous = None if m is None else (m.heading, m.speed)
        return m
