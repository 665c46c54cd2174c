"""The timed route of ``planner: {type: sipp}``: SIPP in the closed loop.

The simulator's planner stage plans a *timed* path (positions with times) from
the vessel's present cell with :func:`usvplan.planning.sipp.plan_timed` against
the movers' futures, and the controller follows it in time (capability
``timed_path``; the DWA through :class:`usvplan.control.tracking.TimedTracker`); the
controller's own space-time admissibility stays the safety layer. What the planner
is told about the movers (``planner.futures``):

* ``predicted`` (default): the controller's view. A fresh predictor of the
  controller's kind (``make_predictor``; constant velocity for a controller that has
  none), fed every control step with the same snapshots as the controller,
  predicts each mover over ``prediction_horizon`` seconds; each disc grows with
  the prediction's age ``t``, by ``growth_base + growth t + growth_accel t^2 / 2``
  up to ``growth_cap`` (a cap: a constant-turn prediction of a mover on a curve is off by
  metres after a few seconds, a disc that covered that would close the map); SIPP
  keeps the timed path off the grown disc at every instant, exactly. Past the
  horizon the mover is taken off the plan (the next replan, at least every
  ``predicted_period``, sees it again).
* ``known``: the movers' tracks as the scenario gives them (sampled trajectories,
  waypoints, AIS tracks known ahead): the right view for scheduled traffic. It is
  still the controller's plan, not the oracle (:func:`usvplan.experiments.oracle.oracle`):
  the discs are grown by ``margin`` and the vessel's dynamics, tracking error and
  the DWA's safety layer are all in the loop.

Every disc is grown by the hull radius plus ``margin``; when no plan keeps that
much (a mover already close), the margin is halved, then dropped (the hull and a
predicted disc's growth stay). The plan's speed is
``cruise * v_max`` (room to catch up) and its horizon the time left. It replans
every ``replan_period`` (``predicted_period`` with predicted movers), when the
vessel is ``replan_offset`` off the plan's point for the present time (it fell
behind or ran ahead), when a predicted mover has left its predicted disc (it is
farther from the predicted centre than the disc's growth at that age, and at least
``replan_drift``), and when the plan has run out short of the goal. A failed replan
keeps the last plan and is tried again a ``replan_period`` later
(``retry_period`` with predicted movers).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from usvplan.errors import ScenarioError
from usvplan.maps.grid import GridMap
from usvplan.planning.sipp import Movers, SIPPParams, TimedPlan, movers_from_obstacles, plan_timed
from usvplan.prediction.predictors import Predictor
from usvplan.registry import spec_params, spec_type
from usvplan.snapshot import ObstacleSnapshot

__all__ = ["KnownTracks", "TimedRoute", "make_route", "sipp_static"]


class KnownTracks(Predictor):
    """The movers' known tracks as a DWA predictor (``futures: known``): positions at
    ``snapshot.t + k dt`` from the scenario's tracks (sampled, waypoints, AIS)."""

    name = "known"

    def __init__(self, obstacles: Any) -> None:
        super().__init__()
        self.obstacles = tuple(obstacles)

    def predict(self, snapshot: ObstacleSnapshot, dt: float, n_steps: int) -> np.ndarray:
        times = snapshot.t + dt * np.arange(n_steps + 1)
        if not self.obstacles:
            return np.zeros((n_steps + 1, 0, 2))
        return np.stack([ob.position(times) for ob in self.obstacles], axis=1)


def _sipp_spec(sc: Any) -> dict[str, Any] | None:
    spec = sc.planner_spec
    if spec_type(spec) != "sipp":
        return None
    return {"type": "sipp", **spec_params(spec)}


def sipp_static(sc: Any) -> Any:
    """The static ``sipp`` planner of a scenario (None for any other planner): at the
    vessel's ``v_max`` with the run's ``time_limit`` as horizon, unless the spec says."""
    from usvplan.planning.registry import PLANNERS

    spec = _sipp_spec(sc)
    if spec is None:
        return None
    spec.setdefault("speed", sc.vehicle.v_max)
    spec.setdefault("horizon", sc.settings.time_limit)
    return PLANNERS.make(spec, where="planner")


def make_route(sc: Any, grid: GridMap, controller: Any) -> TimedRoute | None:
    """The timed route of a scenario whose planner is ``sipp`` (None for any other); the
    controller is asked to follow timed paths (capability ``timed_path``) and, with
    ``futures: known``, to predict the movers by their known tracks (``predictor``).

    Raises
    ------
    ScenarioError
        The controller follows no timed path.
    """
    from usvplan.control.base import Capability, capabilities_of
    from usvplan.planning.registry import PLANNERS
    from usvplan.prediction.predictors import PREDICTORS

    spec = _sipp_spec(sc)
    if spec is None:
        return None
    can = capabilities_of(controller)
    if Capability.TIMED_PATH not in can:
        raise ScenarioError(
            f"planner: sipp needs a controller that follows a timed path (capability "
            f"timed_path), got {controller.name!r}"
        )
    params = PLANNERS.make(spec, where="planner").params
    controller.enable_timed_paths(params.lead_time, params.track_weight)
    predictor = None
    if params.futures == "predicted":
        predictor = (
            controller.make_predictor()
            if Capability.PREDICTOR in can
            else PREDICTORS.make("constant_velocity")
        )
    elif Capability.PREDICTOR in can:  # the controller's safety layer reads the known tracks too
        controller.set_predictor(KnownTracks(sc.obstacles))
    veh = sc.vehicle
    return TimedRoute(
        params, grid, sc.obstacles, veh.robot_radius, veh.v_max, sc.settings.time_limit,
        predictor,
    )  # fmt: skip


class TimedRoute:
    """Plans and replans the timed path of one run (see the module docs).

    Parameters
    ----------
    params : SIPPParams
    grid : GridMap
        The map the route is planned on (inflated by the hull, as every grid plan).
    obstacles : sequence of MovingObstacle
        The movers' true tracks (read only with ``futures: known``).
    hull : float
        Vessel radius [m]; ``v_max`` [m/s] its top speed; ``time_limit`` [s].
    predictor : Predictor or None
        The DWA's predictor kind, a fresh instance (``futures: predicted``).
    """

    def __init__(
        self,
        params: SIPPParams,
        grid: GridMap,
        obstacles: Any,
        hull: float,
        v_max: float,
        time_limit: float,
        predictor: Any = None,
    ) -> None:
        self.p = params
        self.grid = grid
        self.obstacles = tuple(obstacles)
        self.hull = float(hull)
        self.speed = params.cruise * v_max
        self.time_limit = float(time_limit)
        self.predictor = predictor
        self.plan: TimedPlan | None = None  # absolute times
        self.planned_at = -math.inf
        self.failed_at = -math.inf
        self.expected: Movers | None = None  # the predicted movers of the last plan
        self.planning_s: list[float] = []
        predicted = params.futures == "predicted" and predictor is not None
        self.period = params.predicted_period if predicted else params.replan_period
        self.retry = params.retry_period if predicted else params.replan_period

    def step(
        self, t: float, xy: np.ndarray, goal: np.ndarray, snap: ObstacleSnapshot, controller: Any
    ) -> tuple[TimedPlan | None, str, str]:
        """One control step: observe, replan if due and hand a new plan to ``controller``
        (:meth:`follow_timed_path`, capability ``timed_path``).

        Returns the new plan (or None) and an event ``(kind, detail)`` ("" for none):
        ``replanned`` or ``replan_failed``.
        """
        if self.predictor is not None:
            self.predictor.observe(snap)
        why = self.due(t, xy, snap)
        if not why:
            return None, "", ""
        plan, note = self.replan(t, xy, goal, snap)
        if plan is None:
            if self.plan is None:
                controller.reset(np.vstack([xy, goal]))  # nothing timed yet: head for the goal
            return None, "replan_failed", f"timed ({why}): {note}"
        controller.follow_timed_path(plan.path, plan.times)
        extra = f", {note}" if note else ""
        return plan, "replanned", f"timed ({why}): {len(plan.path)} points{extra}"

    # -- when -----------------------------------------------------------------------
    def due(self, t: float, xy: np.ndarray, snap: ObstacleSnapshot) -> str:
        """Why the route should be replanned now ("" if it need not)."""
        if t - self.failed_at < self.retry:
            return ""
        if self.plan is None:
            return "no timed path yet"
        if t - self.planned_at >= self.period:
            return "period"
        if t > self.plan.times[-1]:
            return "the timed path ran out"
        here = _at(self.plan, t)
        off = math.hypot(xy[0] - here[0], xy[1] - here[1])
        if off > self.p.replan_offset:
            return f"{off:.2f} m off the timed path"
        if self.expected is not None and len(snap):
            age = t - self.planned_at
            drift = _drift(self.expected, age, snap.positions)
            if drift > max(self.p.replan_drift, self.grown(age)):
                return f"a mover {drift:.2f} m off its prediction"
        return ""

    # -- what -----------------------------------------------------------------------
    def replan(
        self, t: float, xy: np.ndarray, goal: np.ndarray, snap: ObstacleSnapshot
    ) -> tuple[TimedPlan | None, str]:
        """A new timed path from ``xy`` at ``t`` (absolute times), or None; and a note."""
        left = self.time_limit - t
        if left <= 0.0:
            return None, "no time left"
        start = _free_cell(self.grid, xy)
        end = _free_cell(self.grid, goal)
        if start is None or end is None:
            self.failed_at = t
            return None, "no free cell near the " + ("vessel" if start is None else "goal")
        p = SIPPParams(speed=self.speed, departure_step=self.p.departure_step, horizon=left)
        note = ""
        # a predicted disc keeps its growth (the prediction's error is no margin to give up)
        movers = self._movers(t, snap, left)
        for share in (1.0, 0.5, 0.0):
            margin = share * self.p.margin
            grown = movers._replace(hull_radius=self.hull + margin)
            res = plan_timed(self.grid, start, end, grown, p)
            self.planning_s.append(res.planning_time_s)
            if res.found:
                note = "" if share == 1.0 else f"margin {margin:.2f} m"
                break
        else:
            self.failed_at = t
            return None, res.reason
        # from the vessel itself, and on to the goal point beyond the goal's cell centre
        path = np.vstack([xy[None, :], res.path[1:]])
        times = t + res.times
        # (from the path built: a plan inside the goal's cell is the vessel's point alone)
        last = float(np.hypot(*(goal - path[-1])))
        if last > 1e-9:
            path = np.vstack([path, goal[None, :]])
            times = np.append(times, times[-1] + last / self.speed)
        self.plan = TimedPlan(
            res.status, path, times, res.cells, res.expansions, res.planning_time_s
        )
        self.planned_at = t
        return self.plan, note

    def grown(self, age: np.ndarray | float) -> np.ndarray | float:
        """How much a predicted disc is grown at prediction age ``age`` [s] (m)."""
        p = self.p
        grown = p.growth_base + p.growth * age + 0.5 * p.growth_accel * age**2
        return np.minimum(grown, max(p.growth_cap, p.growth_base))

    def _movers(self, t: float, snap: ObstacleSnapshot, left: float) -> Movers:
        """The movers' futures from ``t`` on (times from 0), as the planner sees them."""
        if self.p.futures == "known" or self.predictor is None:
            mv = movers_from_obstacles(self.obstacles, 0.0, left + 1.0, t0=t)
            self.expected = None  # the tracks are known: nothing to drift from
            return mv._replace(times=mv.times - t)
        dt = 0.25
        n = max(1, math.ceil(min(self.p.prediction_horizon, left) / dt))
        n_long = max(n, math.ceil(min(self.p.pattern_horizon, left) / dt))
        track = self.predictor.predict(snap, dt, n_long)  # (n_long + 1, m, 2)
        times = dt * np.arange(n_long + 1)
        pos = np.ascontiguousarray(np.moveaxis(track, 0, 1))  # (m, n_long + 1, 2)
        own = np.asarray(snap.radii, dtype=float)[:, None]
        radii = own + self.grown(times)
        bound = self.predictor.error_bound(times)  # (m, n_long + 1) or None
        vouched = np.zeros(len(snap), dtype=bool)
        if bound is not None:  # the predictor's own error where it states one
            vouched = np.isfinite(bound).all(axis=1)
            radii = np.where(np.isfinite(bound), own + bound, radii)
        if not vouched.any():
            times, pos, radii = times[: n + 1], pos[:, : n + 1], radii[:, : n + 1]
        self.expected = Movers(times, pos, radii)
        # past its horizon a disc leaves the map (straight down, in a millisecond): the
        # plan beyond it is the next replan's business; a disc whose prediction the
        # predictor vouches for (a replayed pattern) is planned to `pattern_horizon`
        gone = pos[:, -1:, :].copy()
        gone[:, 0, 1] = self.grid.origin[1] - 2.0 * radii.max(initial=0.0) - 1.0
        if vouched.any() and n < n_long:
            cut = n + 1  # the others leave right after the short horizon
            pos = np.concatenate([pos[:, :cut], pos[:, n : n + 1], pos[:, cut:]], axis=1)
            pos[~vouched, cut:] = gone[~vouched]
            radii = np.concatenate([radii[:, :cut], radii[:, n : n + 1], radii[:, cut:]], axis=1)
            times = np.concatenate([times[:cut], [times[n] + 1e-3], times[cut:]])
        return Movers(
            np.concatenate([times, [times[-1] + 1e-3]]),
            np.concatenate([pos, gone], axis=1),
            np.concatenate([radii, radii[:, -1:]], axis=1),
        )


def _at(plan: TimedPlan, t: float) -> np.ndarray:
    """The timed path's point at absolute time ``t`` [m]."""
    return np.array(
        [np.interp(t, plan.times, plan.path[:, 0]), np.interp(t, plan.times, plan.path[:, 1])]
    )


def _drift(expected: Movers, dt: float, positions: np.ndarray) -> float:
    """Largest distance [m] between the movers now and where the last plan put them."""
    pos = expected.positions
    if pos.shape[0] != len(positions):
        return math.inf
    x = np.array([np.interp(dt, expected.times, pos[m, :, 0]) for m in range(pos.shape[0])])
    y = np.array([np.interp(dt, expected.times, pos[m, :, 1]) for m in range(pos.shape[0])])
    return float(np.max(np.hypot(x - positions[:, 0], y - positions[:, 1]), initial=0.0))


def _free_cell(grid: GridMap, point: np.ndarray) -> tuple[int, int] | None:
    """The cell of ``point``, or the free cell whose centre is nearest to it."""
    cell = grid.world_to_cell(point)
    if grid.in_bounds(cell) and grid.is_free(cell):
        return int(cell[0]), int(cell[1])
    free = np.argwhere(~grid.occupancy)
    if free.size == 0:
        return None
    centres = grid.cell_to_world(free[:, ::-1])
    k = int(np.argmin(np.hypot(centres[:, 0] - point[0], centres[:, 1] - point[1])))
    return int(free[k, 1]), int(free[k, 0])
