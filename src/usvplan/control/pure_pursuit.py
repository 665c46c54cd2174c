"""Pure pursuit with braking: a second local controller, through the same protocol as the DWA.

Each control period:

1. the look-ahead point is found on the global path exactly as the DWA finds it
   (:class:`~usvplan.control.tracking.PathTracker`: progress index, ``lookahead``
   metres of arc beyond it, pulled back until the hull can drive straight to it);
2. the yaw rate is pure pursuit's: the arc through the look-ahead point tangent to
   the present heading has curvature ``kappa = 2 sin(alpha) / L`` (``alpha`` the
   bearing of the point off the bow, ``L`` its distance), so ``omega = u kappa``,
   clipped to the vehicle's ``omega_max``, with ``u`` at least ``turn_speed`` of the
   cruise speed (slow or at rest it still turns toward the point: a disc turning in
   place sweeps nothing); a point abaft the beam (``|alpha| > pi / 2``) turns at
   ``omega_max`` toward it at ``turn_speed`` of the cruise speed;
3. the speed is the cruise speed ``cruise * v_max``, slowed in turns by
   ``cos(alpha)``, capped so that the vessel can stop at the goal
   (``sqrt(2 a_v_max d_goal)``) and by a timed path's pace (``planner: sipp``);
4. braking for obstacles: the arc of ``(speed, omega)`` is rolled out over
   ``horizon`` seconds (unicycle, every ``dt``) at each of ``speed_levels`` speeds
   from the chosen one down to 0 (with the yaw rate of step 2 at that speed); the
   fastest whose arc keeps ``robot_radius + static_margin`` from the map and
   ``robot_radius + safety_margin`` from every predicted moving disc (``predictor`` of
   :data:`~usvplan.prediction.predictors.PREDICTORS`) is commanded. If none does (not even
   stopping where it is), the command is ``v_min`` at the pursuit's yaw rate, status
   ``braking``.

It has no critics, no escape manoeuvres and no COLREGs: it is the plain baseline a
planner's route is driven by, and the proof that the simulator fits any
controller. Capabilities: ``timed_path``, ``margins``, ``predictor``.

Examples
--------
>>> import numpy as np
>>> from usvplan.maps.grid import GridMap
>>> from usvplan.snapshot import ObstacleSnapshot
>>> from usvplan.vehicle.model import State, VehicleParams
>>> grid = GridMap(np.zeros((10, 10), bool))
>>> pp = PurePursuit(PurePursuit.Params(), VehicleParams(v_max=1.0), grid)
>>> pp.reset(np.array([[1.0, 5.0], [9.0, 5.0]]))
>>> cmd = pp.compute(State(1.0, 5.0, 0.0), ObstacleSnapshot.empty(), 0.0)
>>> str(cmd.status), round(cmd.surge, 3), round(cmd.omega, 3)
('ok', 1.0, 0.0)
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from usvplan.control.base import Capability, Command, CommandStatus, ControllerBase
from usvplan.control.tracking import PathTracker, TimedTracker
from usvplan.errors import ParameterError
from usvplan.params import Params, param
from usvplan.prediction.predictors import PREDICTORS, Predictor
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State

__all__ = ["PurePursuit", "PurePursuitParams"]


@dataclasses.dataclass(frozen=True)
class PurePursuitParams(Params):
    """Parameters of :class:`PurePursuit` (SI units)."""

    lookahead: float = param(2.0, unit="m", low=0.0, low_open=True, doc="look-ahead distance")
    cruise: float = param(
        1.0, low=0.0, low_open=True, high=1.0, doc="cruise speed as a share of v_max"
    )
    turn_speed: float = param(
        0.3, low=0.0, high=1.0, doc="share of the cruise speed while turning toward a point abaft"
    )
    horizon: float = param(
        3.0, unit="s", low=0.0, low_open=True, high=600.0, doc="braking check horizon"
    )
    dt: float = param(0.1, unit="s", low=0.0, low_open=True, high=60.0, doc="braking check step")
    speed_levels: int = param(
        6, low=2, high=50, doc="speeds tried from the pursuit's down to 0 (both included)"
    )
    static_margin: float = param(0.1, unit="m", low=0.0, doc="kept between hull and the map")
    safety_margin: float = param(
        0.4, unit="m", low=0.0, doc="kept between hull and the moving obstacles"
    )
    predictor: str = param(
        "constant_velocity",
        doc="how the moving obstacles are predicted: a name in control.predictors.PREDICTORS",
    )
    goal_tolerance: float = param(0.3, unit="m", low=0.0, low_open=True, doc="goal reached")

    def _check(self) -> None:
        if self.predictor not in PREDICTORS.names():
            raise ParameterError(
                f"predictor: unknown {self.predictor!r} (known: {', '.join(PREDICTORS.names())})"
            )
        if self.horizon / self.dt > 10_000:
            raise ParameterError(
                f"horizon: at most 10000 steps of dt ({self.dt} s), got {self.horizon} s"
            )


class PurePursuit(ControllerBase):
    """Pure-pursuit path tracker that brakes for obstacles (see the module docs).

    Parameters
    ----------
    params : PurePursuitParams
    vehicle : VehicleParams
    grid : GridMap
        The *true* map (braking checks against it).
    control_period : float, optional
        Time [s] a command is held (unused: the check runs over ``horizon``).
    current : (float, float)
        Known uniform water current [m/s] (world frame); the check drifts with it.
    """

    name: ClassVar[str] = "pure_pursuit"
    Params: ClassVar[type] = PurePursuitParams
    capabilities: ClassVar[frozenset[Capability]] = frozenset(
        {Capability.TIMED_PATH, Capability.MARGINS, Capability.PREDICTOR, Capability.PROGRESS}
    )

    def setup(self) -> None:
        """The path tracker and the predictor (called by the constructor)."""
        p, veh = self.params, self.vehicle
        self.tracker = PathTracker(
            self.grid,
            ahead=p.lookahead,
            visible=True,
            need=veh.robot_radius + p.static_margin,
            window=max(8, int(4 * p.lookahead / (0.25 * self.grid.resolution))),
        )
        self.predictor: Predictor = PREDICTORS.make(p.predictor, where="controller.predictor")
        self.n_steps = max(1, math.ceil(p.horizon / p.dt - 1e-9))

    # -- the Controller protocol ----------------------------------------------------
    def reset(self, path: np.ndarray) -> None:
        """Follow a new global ``path`` ((N, 2) world metres, start -> goal); forget the
        predictor's history."""
        self.tracker.reset(path)
        self.predictor.reset()

    @property
    def remaining(self) -> float:
        """Arc length [m] still to go along the path (only shrinks)."""
        return self.tracker.remaining

    def compute(self, state: State, obstacles: ObstacleSnapshot, t: float = 0.0) -> Command:
        """The command for the next control period at time ``t`` [s]."""
        p, veh = self.params, self.vehicle
        x, y, psi = float(state.x), float(state.y), float(state.psi)
        goal = self.tracker.goal
        d_goal = math.hypot(goal[0] - x, goal[1] - y)
        target = self.tracker.lookahead_point(x, y, t)
        self.predictor.observe(obstacles)
        info: dict[str, Any] = {"t": t, "target": target}
        if d_goal <= p.goal_tolerance:
            return Command(veh.v_min, 0.0, CommandStatus.GOAL, info)
        alpha = _wrap(math.atan2(target[1] - y, target[0] - x) - psi)
        reach = math.hypot(target[0] - x, target[1] - y)
        turn = p.turn_speed * p.cruise * veh.v_max  # the pace of a turn toward the point
        if abs(alpha) > 0.5 * math.pi:  # the point is abaft the beam: turn hard toward it
            speed = turn
            kappa = math.copysign(veh.omega_max / max(turn, 1e-9), alpha)
        else:
            speed = p.cruise * veh.v_max * max(math.cos(alpha), p.turn_speed)
            kappa = 2.0 * math.sin(alpha) / max(reach, 1e-9)
        speed = min(speed, math.sqrt(2.0 * veh.a_v_max * d_goal), self.tracker.speed_cap(x, y, t))
        speeds = np.linspace(max(speed, 0.0), 0.0, p.speed_levels)
        # the arc through the point at each speed; slow or at rest it still turns toward it
        # at the turning pace (a disc turning in place sweeps nothing)
        rates = np.clip(kappa * np.maximum(speeds, turn), -veh.omega_max, veh.omega_max)
        free = self._clear(state, speeds, rates, obstacles)
        info["n_clear"] = int(np.count_nonzero(free))
        if not free.any():
            return Command(veh.v_min, float(rates[-1]), CommandStatus.BRAKING, info)
        k = int(np.argmax(free))  # the fastest clear speed
        return Command(float(speeds[k]), float(rates[k]), CommandStatus.OK, info)

    # -- capabilities (usvplan.control.base.Capability) ----------------------------
    def observe(self, state: State, t: float) -> None:
        """A command from outside is held at ``t`` [s]: advance the progress along the path."""
        self.tracker.lookahead_point(state.x, state.y, t)

    @property
    def static_margin(self) -> float:
        """Distance [m] kept between the hull and the map."""
        return self.params.static_margin

    def relax_static_margin(self, margin: float) -> None:
        """Keep ``margin`` [m] from the map instead (a route whose passage leaves less)."""
        self.params = dataclasses.replace(self.params, static_margin=float(margin))
        self.tracker.need = self.vehicle.robot_radius + self.params.static_margin

    def enable_timed_paths(self, lead_time: float, track_weight: float) -> None:
        """Follow timed paths from now on (the pace of :class:`TimedTracker`, ``lead_time``
        [s]); ``track_weight`` is a critic's weight, which pure pursuit has no use for."""
        old = self.tracker
        self.tracker = TimedTracker(
            old.grid, old.ahead, old.visible, old.need, lead_time, old.window
        )

    def follow_timed_path(self, path: np.ndarray, times: np.ndarray) -> None:
        """Follow ``path`` (N, 2) [m] at ``times`` (N,) [s] (after :meth:`enable_timed_paths`)."""
        if not isinstance(self.tracker, TimedTracker):
            raise RuntimeError("follow_timed_path: call enable_timed_paths first")
        self.tracker.reset_timed(path, times)

    def make_predictor(self) -> Predictor:
        """A fresh predictor of the kind this controller uses."""
        return PREDICTORS.make(self.params.predictor, where="controller.predictor")

    def set_predictor(self, predictor: Predictor) -> None:
        """Predict the moving obstacles with ``predictor`` from now on."""
        self.predictor = predictor

    # -- braking check ------------------------------------------------------------
    def _clear(
        self, state: State, speeds: np.ndarray, w: np.ndarray, obstacles: ObstacleSnapshot
    ) -> np.ndarray:
        """(K,) bool: whether the arc at each speed and yaw rate keeps the margins over the
        horizon (where the hull is already closer, it may not get closer)."""
        p, veh = self.params, self.vehicle
        times = p.dt * np.arange(self.n_steps + 1)  # (T + 1,)
        psi = state.psi + w[:, None] * times[None, :]  # (K, T + 1)
        # exact unicycle arcs (straight where w = 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            turning = np.abs(w) > 1e-9
            ws = np.where(turning, w, 1.0)[:, None]
            arc_x = np.where(
                turning[:, None],
                (np.sin(psi) - math.sin(state.psi)) / ws,
                math.cos(state.psi) * times[None, :],
            )
            arc_y = np.where(
                turning[:, None],
                (math.cos(state.psi) - np.cos(psi)) / ws,
                math.sin(state.psi) * times[None, :],
            )
        xs = state.x + speeds[:, None] * arc_x + self.current[0] * times[None, :]
        ys = state.y + speeds[:, None] * arc_y + self.current[1] * times[None, :]
        here = float(self.grid.clearance(np.array([state.x, state.y])))
        need = min(veh.robot_radius + p.static_margin, here) * (1.0 - 1e-9)
        gap = self.grid.clearance(np.column_stack([xs.ravel(), ys.ravel()])).reshape(xs.shape)
        clear = (gap >= need).all(axis=1)
        if len(obstacles):
            track = self.predictor.predict(obstacles, p.dt, self.n_steps)  # (T + 1, m, 2)
            dx = xs[:, :, None] - track[None, :, :, 0]
            dy = ys[:, :, None] - track[None, :, :, 1]
            dist = np.hypot(dx, dy) - obstacles.radii[None, None, :]  # (K, T + 1, m)
            now = dist[0, 0, :] - veh.robot_radius
            keep = np.minimum(p.safety_margin, np.maximum(now, 0.0)) + veh.robot_radius
            clear &= (dist >= keep[None, None, :] * (1.0 - 1e-9)).all(axis=(1, 2))
        return clear


def _wrap(a: float) -> float:
    """``a`` [rad] wrapped into ``[-pi, pi)``."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi
