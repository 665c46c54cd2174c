"""Backing off: a vessel that can go astern (``v_min < 0``) reverses out of where it is stuck.

The DWA samples forward speeds only (``[max(v_min, 0), v_max]``): going astern is
a manoeuvre, not a choice among the samples. A vessel stuck facing an obstacle —
at rest, the DWA offering no forward motion (turning on the spot or stopping
only), and the straight run ahead shorter than two hull radii and than the run
astern, for ``after`` seconds — gets a reverse manoeuvre instead (status
``backing_off``): astern, the stern steered at the look-ahead point (the path
leads out the way the vessel came, or round), at a speed that drops with the
clearance astern (``sqrt(2 a_v_max d)``, ``d`` the straight free run astern beyond
the hull) and never above ``|v_min|``. It ends when the vessel has backed
``distance`` metres, or earlier once it has backed a hull radius and the DWA offers
forward motion again with the look-ahead point ahead of the beam, or when the way
astern closes; then it stops, and the DWA
takes over (it realigns on the spot where it must) and may plan from where the
vessel is (the simulator's replanning). Each reverse command is checked over
``check_time`` seconds of the arc it commands (or as long as the straight run astern
lasts at that speed): the hull keeps its radius from the
map (the DWA's margin is a preference, and the place may be narrower than hull plus
margin) and ``safety_margin`` from the moving discs (constant velocity); if neither
the steered arc nor straight astern is clear, backing ends.

Examples
--------
>>> import numpy as np
>>> from usvplan.control.base import Command, CommandStatus
>>> from usvplan.maps.grid import GridMap
>>> from usvplan.snapshot import ObstacleSnapshot
>>> from usvplan.vehicle.model import State, VehicleParams
>>> occ = np.zeros((10, 20), bool); occ[:, 15:] = True  # a wall east of x = 7.5 m
>>> veh = VehicleParams(robot_radius=0.3, v_min=-0.3, v_max=1.0)
>>> b = BackOff(veh, GridMap(occ, resolution=0.5), after=1.0, distance=2.0)
>>> none = Command(0.0, 0.2, CommandStatus.OK)  # the DWA offers turning on the spot only
>>> here = State(7.0, 2.5, 0.0)
>>> b.step(here, none, np.array([1.0, 2.5]), ObstacleSnapshot.empty(), 0.0) is None
True
>>> cmd = b.step(here, none, np.array([1.0, 2.5]), ObstacleSnapshot.empty(), 1.0)
>>> str(cmd.status), round(cmd.surge, 3), round(cmd.omega, 3)
('backing_off', -0.3, 0.0)
"""

from __future__ import annotations

import math

import numpy as np

from usvplan.control.base import Command, CommandStatus
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.kernels import arc_advance
from usvplan.vehicle.model import State, VehicleParams, wrap_angle

__all__ = ["BackOff"]

_AT_REST = 0.02  # [m/s] slower than this counts as at rest
_STEER_TIME = 1.0  # [s] the stern turns toward the look-ahead point over about this


class BackOff:
    """The reverse manoeuvre of a stuck vessel (see the module docs).

    Parameters
    ----------
    vehicle : VehicleParams
        The true limits (``v_min < 0``; with ``v_min >= 0`` :meth:`step` never acts).
    grid : GridMap
        The true map.
    after : float
        Seconds [s] at rest with no forward motion offered before backing off.
    distance : float
        Most metres [m] backed in one manoeuvre.
    safety_margin : float
        Kept [m] between the hull and a moving disc.
    check_time : float
        Seconds [s] of each reverse command checked for clearance.
    """

    def __init__(
        self,
        vehicle: VehicleParams,
        grid: GridMap,
        after: float,
        distance: float,
        safety_margin: float = 0.0,
        check_time: float = 1.0,
    ) -> None:
        self.vehicle, self.grid = vehicle, grid
        self.after, self.distance = float(after), float(distance)
        self.safety_margin, self.check_time = float(safety_margin), float(check_time)
        self.reset()

    def reset(self) -> None:
        """Forget any manoeuvre (a new path)."""
        self.phase = "idle"  # idle -> backing -> stopping -> idle
        self.since: float | None = None
        self.origin = (0.0, 0.0)

    def step(
        self,
        state: State,
        offered: Command,
        target: np.ndarray,
        obstacles: ObstacleSnapshot,
        t: float,
    ) -> Command | None:
        """The manoeuvre's command at time ``t`` [s], or ``None``: take the DWA's ``offered``."""
        veh = self.vehicle
        if veh.v_min >= 0.0 or offered.status == CommandStatus.GOAL:
            return None
        x, y = float(state.x), float(state.y)
        forward = offered.surge > _AT_REST
        if self.phase == "idle":
            if abs(state.u) > _AT_REST or forward:
                self.since = None
                return None
            ahead = self.free_run(state, ahead=True)
            if ahead >= min(2.0 * veh.robot_radius, self.free_run(state)):
                self.since = None  # not facing an obstacle: turning on the spot will do
                return None
            self.since = t if self.since is None else self.since
            if t - self.since < self.after - 1e-9:
                return None
            self.phase, self.origin = "backing", (x, y)
        info = {"t": t, "target": target, "phase": self.phase}
        if self.phase == "backing":
            backed = math.hypot(x - self.origin[0], y - self.origin[1])
            bearing = math.atan2(target[1] - y, target[0] - x)
            ahead = abs(wrap_angle(bearing - state.psi)) < 0.5 * math.pi
            done = backed >= self.distance or (backed >= veh.robot_radius and forward and ahead)
            cmd = None if done else self._astern(state, target, obstacles)
            if cmd is not None:
                info.update(backed=backed, free_astern=cmd[2])
                return Command(cmd[0], cmd[1], CommandStatus.BACKING_OFF, info)
            self.phase = "stopping"
            info["phase"] = self.phase
        if abs(state.u) > _AT_REST:
            return Command(0.0, 0.0, CommandStatus.BACKING_OFF, info)
        self.phase, self.since = "idle", None
        return None

    def free_run(self, state: State, ahead: bool = False) -> float:
        """Straight run [m] astern (or ``ahead``) before the hull would touch the map,
        capped at two hull radii plus the stopping distance from ``|v_min|``."""
        veh, res = self.vehicle, self.grid.resolution
        cap = veh.v_min**2 / (2.0 * veh.a_v_max) + 2.0 * veh.robot_radius + res
        s = np.arange(1, math.ceil(cap / (0.25 * res)) + 1) * 0.25 * res
        back = float(state.psi) + (0.0 if ahead else math.pi)
        pts = np.column_stack([state.x + s * math.cos(back), state.y + s * math.sin(back)])
        near = self.grid.clearance(pts, cap=veh.robot_radius + res) < veh.robot_radius
        hit = np.flatnonzero(near)
        return float(s[hit[0]] - 0.25 * res) if hit.size else float(s[-1])

    def _astern(
        self, state: State, target: np.ndarray, obstacles: ObstacleSnapshot
    ) -> tuple[float, float, float] | None:
        """(surge [m/s], yaw rate [rad/s], free run astern [m]) or ``None``: nothing clear."""
        veh = self.vehicle
        free = self.free_run(state)
        speed = min(-veh.v_min, math.sqrt(2.0 * veh.a_v_max * max(free, 0.0)))
        if speed <= _AT_REST:
            return None
        bearing = math.atan2(target[1] - state.y, target[0] - state.x)
        err = wrap_angle(bearing - (state.psi + math.pi))  # the stern leads
        omega = float(np.clip(err / _STEER_TIME, -veh.omega_max, veh.omega_max))
        horizon = min(self.check_time, free / speed)  # it slows down as the run shortens
        for w in (omega, 0.0):
            if self._clear(state, -speed, w, obstacles, horizon):
                return -speed, w, free
        return None

    def _clear(
        self, state: State, u: float, w: float, obstacles: ObstacleSnapshot, horizon: float
    ) -> bool:
        """Whether ``horizon`` seconds of the arc ``(u, w)`` keep the hull off the map and
        ``safety_margin`` off every moving disc."""
        veh, dt = self.vehicle, 0.1
        x, y, psi = float(state.x), float(state.y), float(state.psi)
        pts = []
        for _ in range(max(1, math.ceil(horizon / dt - 1e-9))):
            x, y, psi = arc_advance(x, y, psi, u, 0.0, w, dt)
            pts.append((x, y))
        pts = np.asarray(pts)
        if (self.grid.clearance(pts, cap=veh.robot_radius + 1.0) < veh.robot_radius).any():
            return False
        if len(obstacles):
            k = dt * np.arange(1, len(pts) + 1)[:, None, None]
            at = obstacles.positions[None] + k * obstacles.velocities[None]  # (K, m, 2)
            gap = np.hypot(*(pts[:, None, :] - at).transpose(2, 0, 1)) - obstacles.radii
            if (gap < veh.robot_radius + self.safety_margin).any():
                return False
        return True
