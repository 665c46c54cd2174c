"""Closed-loop simulation: global plan on the inflated map, DWA, 3-DOF model, moving discs.

Flow of :func:`run`:

1. The global path is planned on the map inflated by ``robot_radius +
   inflation_margin`` between the cells that contain the start and goal positions.
   If a cell is blocked after inflation (a start close to the shore), the nearest
   cell centre free in the inflated map is used instead — the search is over
   Euclidean distance from the true position, ties to the lower ``(y, x)`` — and a
   ``start_adjusted`` / ``goal_adjusted`` event says so. The driven path begins at
   the true start; the DWA steers onto the plan. A start inside a true obstacle or
   outside the map is a :class:`~usvplan.errors.ScenarioError`.
2. Physics advances every ``physics_dt`` with the acceleration-limited model; the
   controller runs every ``control_dt`` (a whole multiple) and its command is held
   in between (separate rates, as HighwayEnv).
3. Events (``Event(t, kind, detail)``): ``reached`` (within ``goal_tolerance``),
   ``collision`` (hull disc overlaps the true map or a moving disc; ends the run),
   ``braking`` (start of a period with no admissible DWA sample), ``evading``
   (start of a period with no collision-free sample, in which the DWA takes the
   one that keeps out of a closing moving obstacle's way longest), ``stuck`` (no
   progress of ``stuck_progress`` along the path or toward the goal for
   ``stuck_time``, settings of the simulator),
   ``replanned`` / ``replan_failed`` (a new global path from the present pose, with
   the moving obstacles stamped into the grid when ``stamp_obstacles``), ``gave_up``
   (stuck more than ``max_replans`` times; the run ends there), ``no_path`` (no global
   plan at all) and ``timeout``. Every run ends with exactly one of ``reached``,
   ``collision``, ``gave_up``, ``no_path`` or ``timeout`` (its ``outcome``).

The run is deterministic: the only randomness is the optional sensing noise,
drawn from ``numpy.random.default_rng(seed)``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any, NamedTuple

import numpy as np

from usvplan.control.base import Capability, capabilities_of
from usvplan.errors import ScenarioError
from usvplan.sim._loop import Recorder, StuckWatch, replan
from usvplan.sim._route import RoutePlanner, margin_for
from usvplan.sim.events import EPISODES, FINAL_EVENTS, Event  # noqa: F401 (re-exported)
from usvplan.sim.obstacles import ObstacleSet
from usvplan.sim.scenario import Scenario
from usvplan.sim.timed import make_route
from usvplan.tracking.perception import make_perception
from usvplan.vehicle.model import State, step

__all__ = ["TRACE_COLUMNS", "Decision", "Event", "SimResult", "Simulation", "run"]

TRACE_COLUMNS = (
    "t",
    "x",
    "y",
    "psi",
    "u",
    "v",
    "r",
    "cmd_v",
    "cmd_omega",
    "dist_static",
    "dist_moving",
)
"""Trace columns: time [s]; pose [m, m, rad]; surge, sway [m/s]; yaw rate [rad/s];
commanded speed [m/s] and yaw rate [rad/s]; gap between the hull disc and the
nearest map obstacle / moving disc [m] (``inf`` without moving obstacles)."""


@dataclasses.dataclass(frozen=True, eq=False)
class SimResult:
    """Outcome of :func:`run`: trace columns, events, the global path(s)."""

    trace: dict[str, np.ndarray]
    events: list[Event]
    path: np.ndarray  # the first global path [m]
    paths: list[np.ndarray]  # every global path (initial + replans)
    obstacle_tracks: np.ndarray  # (T, n, 2) true obstacle positions at trace times
    obstacle_radii: np.ndarray
    outcome: str
    wall_time_s: float
    scenario: Scenario

    @property
    def reached(self) -> bool:
        """Whether the goal was reached."""
        return self.outcome == "reached"

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary: outcome, times, distances, path lengths, events."""
        tr = self.trace
        xy = np.column_stack([tr["x"], tr["y"]])
        driven = float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0
        plan_len = float(np.hypot(*np.diff(self.path, axis=0).T).sum()) if len(self.path) else 0.0
        moving = tr["dist_moving"]
        finite = moving[np.isfinite(moving)]
        return {
            "scenario": self.scenario.name,
            "outcome": self.outcome,
            "reached": self.reached,
            "collision": any(e.kind == "collision" for e in self.events),
            "time_s": float(tr["t"][-1]) if len(tr["t"]) else 0.0,
            "driven_length_m": driven,
            "global_path_length_m": plan_len,
            "min_dist_static_m": float(tr["dist_static"].min()) if len(tr["t"]) else None,
            "min_dist_moving_m": float(finite.min()) if finite.size else None,
            "t_min_dist_moving_s": float(tr["t"][np.argmin(moving)]) if finite.size else None,
            "replans": sum(e.kind == "replanned" for e in self.events),
            "braking_episodes": sum(e.kind == "braking" for e in self.events),
            "evading_episodes": sum(e.kind == "evading" for e in self.events),
            "wall_time_s": self.wall_time_s,
            "events": [e.to_dict() for e in self.events],
            **_colregs_summary(self),
        }


def _colregs_summary(result: SimResult) -> dict[str, Any]:
    """``encounters``, ``colregs`` (the judge) and ``warnings`` of :mod:`usvplan.colregs.log`."""
    from usvplan.sim._colregs_report import colregs_summary

    return colregs_summary(result)


def _check_pose(sc: Scenario, static_margin: float) -> None:
    grid = sc.grid
    for name, pt in (("start", sc.start[:2]), ("goal", sc.goal)):
        cell = grid.world_to_cell(np.asarray(pt))
        if not grid.in_bounds(cell):
            raise ScenarioError(f"{name}: {list(pt)} is outside the map")
        if grid.clearance(np.asarray(pt)) < sc.vehicle.robot_radius and name == "start":
            raise ScenarioError(f"{name}: the hull at {list(pt)} overlaps an obstacle")
        if not grid.is_free(cell):
            raise ScenarioError(f"{name}: {list(pt)} lies in an obstacle cell")
    # The controller keeps the hull centre robot_radius + static_margin from the map;
    # the map's distance is 1-Lipschitz, so if even the goal is short of that by more
    # than goal_tolerance, no point within the tolerance is reachable: say so now
    # instead of timing out.
    need = sc.vehicle.robot_radius + static_margin
    gap = float(grid.clearance(np.asarray(sc.goal)))
    if gap + sc.goal_tolerance < need:
        raise ScenarioError(
            f"goal: {list(sc.goal)} is {gap:.3f} m from the map, so no point within "
            f"goal_tolerance ({sc.goal_tolerance} m) keeps vehicle.robot_radius + "
            f"{sc.controller_spec['type']}.static_margin ({need:.3f} m) from it"
        )


def run(scenario: Scenario, seed: int | None = None) -> SimResult:
    """Simulate ``scenario``; ``seed`` overrides the scenario's seed.

    Returns
    -------
    SimResult
    """
    sim = Simulation(scenario, seed)
    while not sim.done:
        sim.step()
    return sim.result


@dataclasses.dataclass(frozen=True, eq=False)
class Decision:
    """What the controller is given at a control instant: time [s], own state, the
    obstacle snapshot (with the sensing noise), and the scenario's controller (its
    ``path``, the global path being followed)."""

    t: float
    state: State
    snapshot: Any
    controller: Any


class Simulation:
    """:func:`run` one control period at a time (the same code: ``run`` drives it).

    After construction, :attr:`decision` is the first control instant (``None`` when
    the run ended before it, e.g. ``no_path``). :meth:`step` applies a command for one
    control period — ``None``: the scenario's controller decides, as in :func:`run` —
    and stops at the next decision or at the end (:attr:`done`, then :attr:`result`).

    Examples
    --------
    >>> from usvplan.sim.scenario import load_scenario
    >>> sc = load_scenario({"map": {"rows": ["......"] * 3}, "planner": "astar",
    ...     "start": [0.5, 1.5, 0], "goal": [5.5, 1.5], "vehicle": {"v_max": 0.5},
    ...     "time_limit": 60, "control_dt": 0.2})
    >>> sim = Simulation(sc)
    >>> round(sim.decision.t, 3), sim.done
    (0.0, False)
    >>> while not sim.done:
    ...     _ = sim.step()
    >>> sim.result.outcome == run(sc).outcome == "reached"
    True
    """

    def __init__(self, scenario: Scenario, seed: int | None = None) -> None:
        self._steps = _steps(scenario, seed)
        self.result: SimResult | None = None
        self.decision: Decision | None = None
        self._advance(None, first=True)

    @property
    def done(self) -> bool:
        """Whether the run has ended (:attr:`result` is set)."""
        return self.result is not None

    def _advance(self, command: Any, first: bool = False) -> None:
        try:
            self.decision = next(self._steps) if first else self._steps.send(command)
        except StopIteration as stop:
            self.decision, self.result = None, stop.value

    def step(self, command: Any = None) -> Decision | None:
        """Hold ``command`` (a :class:`~usvplan.control.base.Command`, or ``None`` for the
        scenario's controller) for one control period; return the next decision."""
        if self.done:
            raise RuntimeError("the simulation has ended")
        self._advance(command)
        return self.decision


def _steps(scenario: Scenario, seed: int | None) -> Any:
    """The body of :func:`run` as a generator: yields each :class:`Decision`, is sent the
    command (``None``: the scenario's controller), returns the :class:`SimResult`."""
    wall0 = time.perf_counter()
    sc, st = scenario, scenario.settings
    dwa = sc.make_controller(control_period=st.control_dt, current=st.current)
    can = capabilities_of(dwa)
    want = dwa.static_margin if Capability.MARGINS in can else 0.0  # kept from the map
    _check_pose(sc, want)
    rng = np.random.default_rng(st.seed if seed is None else seed)
    obstacles = ObstacleSet(sc.obstacles)
    perception = make_perception(sc, obstacles, rng)  # sensing: what the controller is told
    events: list[Event] = []
    goal = np.array(sc.goal, dtype=float)
    planner = RoutePlanner(sc)
    path = planner.plan(np.array(sc.start[:2], dtype=float), goal, 0.0, events)
    rec = Recorder(TRACE_COLUMNS, sc.grid, obstacles, sc.vehicle.robot_radius)
    state = State(float(sc.start[0]), float(sc.start[1]), float(sc.start[2]), u=st.start_speed)
    paths: list[np.ndarray] = []
    if path is None:
        detail = f"no global path on the inflated map ({planner.failure})"
        events.append(Event(0.0, "no_path", detail))
        outcome = "no_path"
        rec.record(0.0, state, 0.0, 0.0)
    else:
        paths.append(path)
        _follow(sc, dwa, planner, path, want, events)
        run = _Run(sc, dwa, planner, perception, obstacles, rec, events, paths)
        outcome = yield from _loop(run, state)
    trace, tracks = rec.arrays()
    return SimResult(
        trace=trace,
        events=events,
        path=paths[0] if paths else np.zeros((0, 2)),
        paths=paths,
        obstacle_tracks=tracks,
        obstacle_radii=obstacles.radii.copy(),
        outcome=outcome,
        wall_time_s=time.perf_counter() - wall0,
        scenario=sc,
    )


def _follow(sc: Scenario, dwa: Any, planner: RoutePlanner, path: np.ndarray, want: float,
            events: list[Event]) -> None:  # fmt: skip
    """Set the controller on the first route, its margin relaxed where the route's was."""
    # the controller's margin is given up only where the route's was (a passage only the
    # hull fits); on a coarse map a route that keeps the margin can still pass land
    # squares closely between its nodes, and the controller then keeps the margin itself
    margin = margin_for(sc, path, want) if planner.hull_only else want
    if margin < want:
        detail = (f"{dwa.name}.static_margin {want:g} m -> {margin:.3g} m: the route's "
                  "narrowest passage leaves less")  # fmt: skip
        events.append(Event(0.0, "margin_relaxed", detail))
        dwa.relax_static_margin(margin)
    dwa.reset(path)


class _Run(NamedTuple):
    """What the loop of one run works with (built once by :func:`_steps`)."""

    sc: Scenario
    dwa: Any  # the controller
    planner: RoutePlanner
    perception: Any  # what the controller is told (tracking.perception)
    obstacles: ObstacleSet  # the truth the run is judged against
    rec: Recorder
    events: list[Event]
    paths: list[np.ndarray]


def _loop(run: _Run, state: State) -> Any:
    """The physics steps from ``state`` until an end (a generator returning the outcome):
    record and judge each step; every control period watch for a stall, ask for a command."""
    sc, dwa, planner, events, paths = run.sc, run.dwa, run.planner, run.events, run.paths
    st, veh = sc.settings, sc.vehicle
    goal = np.array(sc.goal, dtype=float)
    observes = Capability.PROGRESS in capabilities_of(dwa)
    route = make_route(sc, planner.inflated, dwa)  # planner: sipp, a timed path
    n_ratio = round(st.control_dt / st.physics_dt)
    n_physics = math.ceil(st.time_limit / st.physics_dt - 1e-9)
    cmd_v = cmd_w = 0.0
    episode = ""
    watch = StuckWatch(st, math.hypot(goal[0] - state.x, goal[1] - state.y), dwa.remaining)
    for k in range(n_physics + 1):
        t = k * st.physics_dt
        d_static, d_move = run.rec.record(t, state, cmd_v, cmd_w)
        d_goal = math.hypot(goal[0] - state.x, goal[1] - state.y)
        ended = _ending(t, d_static, d_move, d_goal, st.goal_tolerance, k == n_physics)
        if ended is not None:
            events.append(ended)
            return str(ended.kind)
        if k % n_ratio == 0:
            if watch.stuck(t, d_goal, dwa.remaining):
                events.append(Event(t, "stuck", f"no progress for {st.stuck_time:g} s"))
                watch.replans += 1
                if watch.replans > st.max_replans:
                    events.append(Event(t, "gave_up", f"stuck after {st.max_replans} replans"))
                    return "gave_up"
                new = replan(planner, state, goal, t, run.obstacles, st, events)
                if new is not None:
                    paths.append(new)
                    dwa.reset(new)
                watch.restart(t, d_goal, dwa.remaining)
            snap = run.perception.snapshot(t, state)
            if route is not None:
                watch.hold(t)  # the timed route replans itself: a wait is no stall
                timed, kind, detail = route.step(t, np.array([state.x, state.y]), goal, snap, dwa)
                if kind:
                    events.append(Event(t, kind, detail))
                if timed is not None:
                    paths.append(timed.path)
            cmd = yield Decision(t, state, snap, dwa)
            if cmd is None:
                cmd = dwa.compute(state, snap, t)
            elif observes:  # a command from outside: the controller still tracks the progress
                dwa.observe(state, t)
            cmd_v, cmd_w = cmd.surge, cmd.omega
            if cmd.status in EPISODES and cmd.status != episode:
                events.append(Event(t, cmd.status, EPISODES[cmd.status]))
            episode = cmd.status
        state = step(state, cmd_v, cmd_w, st.physics_dt, veh, st.current)
    raise AssertionError("unreachable: the last step is a timeout")


def _ending(t: float, d_static: float, d_move: float, d_goal: float, tolerance: float,
            last: bool) -> Event | None:  # fmt: skip
    """The event that ends the run at ``t`` [s], if any: a collision (a gap below 0 [m]),
    the goal within ``tolerance`` [m], or the time limit (the ``last`` step)."""
    if d_static < 0.0 or d_move < 0.0:
        what = "map" if d_static < 0.0 else "moving obstacle"
        return Event(t, "collision", f"hull overlaps a {what}")
    if d_goal <= tolerance:
        return Event(t, "reached", f"{d_goal:.3f} m from the goal")
    if last:
        return Event(t, "timeout", f"{d_goal:.3f} m from the goal")
    return None
