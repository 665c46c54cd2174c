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
from typing import Any

import numpy as np

from usvplan.control.base import Capability, capabilities_of
from usvplan.errors import ScenarioError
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
    sc = scenario
    st = sc.settings
    dwa = sc.make_controller(control_period=st.control_dt, current=st.current)
    margins = Capability.MARGINS in capabilities_of(dwa)  # what it keeps from the map
    want = dwa.static_margin if margins else 0.0
    _check_pose(sc, want)
    rng = np.random.default_rng(st.seed if seed is None else seed)
    veh = sc.vehicle
    obstacles = ObstacleSet(sc.obstacles)
    perception = make_perception(sc, obstacles, rng)  # sensing: what the controller is told
    events: list[Event] = []
    start = np.array(sc.start[:2], dtype=float)
    goal = np.array(sc.goal, dtype=float)
    planner = RoutePlanner(sc)
    path = planner.plan(start, goal, 0.0, events)
    n_ratio = round(st.control_dt / st.physics_dt)
    n_physics = math.ceil(st.time_limit / st.physics_dt - 1e-9)
    cols: dict[str, list[float]] = {c: [] for c in TRACE_COLUMNS}
    tracks: list[np.ndarray] = []
    state = State(float(start[0]), float(start[1]), float(sc.start[2]), u=st.start_speed)
    paths: list[np.ndarray] = []

    def record(t: float, s: State, cmd_v: float, cmd_w: float) -> tuple[float, float]:
        obs_pos = obstacles.positions(t)
        d_static = float(sc.grid.clearance([s.x, s.y])) - veh.robot_radius
        if len(obstacles):
            d_move = float(
                (np.hypot(obs_pos[:, 0] - s.x, obs_pos[:, 1] - s.y) - obstacles.radii).min()
                - veh.robot_radius
            )
        else:
            d_move = math.inf
        for name, val in zip(
            TRACE_COLUMNS,
            (t, s.x, s.y, s.psi, s.u, s.v, s.r, cmd_v, cmd_w, d_static, d_move),
            strict=True,
        ):
            cols[name].append(val)
        tracks.append(obs_pos)
        return d_static, d_move

    outcome = ""
    if path is None:
        events.append(
            Event(0.0, "no_path", f"no global path on the inflated map ({planner.failure})")
        )
        outcome = "no_path"
        record(0.0, state, 0.0, 0.0)
    else:
        paths.append(path)
        # the controller's margin is given up only where the route's was (a passage only
        # the hull fits); on a coarse map a route that keeps the margin can still pass land
        # squares closely between its nodes, and the controller then keeps the margin itself
        margin = margin_for(sc, path, want) if planner.hull_only else want
        if margin < want:
            events.append(
                Event(
                    0.0,
                    "margin_relaxed",
                    f"{dwa.name}.static_margin {want:g} m -> {margin:.3g} m: the "
                    "route's narrowest passage leaves less",
                )
            )
            dwa.relax_static_margin(margin)
        dwa.reset(path)
        route = make_route(sc, planner.inflated, dwa)  # planner: sipp, a timed path
        cmd_v = cmd_w = 0.0
        episode = ""
        best_goal_dist = math.hypot(goal[0] - state.x, goal[1] - state.y)
        best_remaining = dwa.remaining
        last_progress_t = 0.0
        replans = 0
        for k in range(n_physics + 1):
            t = k * st.physics_dt
            d_static, d_move = record(t, state, cmd_v, cmd_w)
            if d_static < 0.0 or d_move < 0.0:
                what = "map" if d_static < 0.0 else "moving obstacle"
                events.append(Event(t, "collision", f"hull overlaps a {what}"))
                outcome = "collision"
                break
            d_goal = math.hypot(goal[0] - state.x, goal[1] - state.y)
            if d_goal <= st.goal_tolerance:
                events.append(Event(t, "reached", f"{d_goal:.3f} m from the goal"))
                outcome = "reached"
                break
            if k == n_physics:
                events.append(Event(t, "timeout", f"{d_goal:.3f} m from the goal"))
                outcome = "timeout"
                break
            if k % n_ratio == 0:
                # Progress: along the path (a detour may lead away from the goal for
                # a while) or straight toward the goal.
                if (
                    d_goal < best_goal_dist - st.stuck_progress
                    or dwa.remaining < best_remaining - st.stuck_progress
                ):
                    best_goal_dist = min(best_goal_dist, d_goal)
                    best_remaining = min(best_remaining, dwa.remaining)
                    last_progress_t = t
                if t - last_progress_t >= st.stuck_time:
                    events.append(Event(t, "stuck", f"no progress for {st.stuck_time:g} s"))
                    replans += 1
                    if replans > st.max_replans:
                        events.append(Event(t, "gave_up", f"stuck after {st.max_replans} replans"))
                        outcome = "gave_up"
                        break
                    else:
                        here = np.array([state.x, state.y])
                        stamp = None
                        if st.stamp_obstacles and len(obstacles):
                            stamp = (obstacles.positions(t), obstacles.radii)
                        new = planner.plan(here, goal, t, events, stamp)
                        if new is None and stamp is not None:
                            new = planner.plan(here, goal, t, events)
                        if new is None:
                            events.append(
                                Event(t, "replan_failed", f"no path from here ({planner.failure})")
                            )
                        else:
                            events.append(Event(t, "replanned", f"{len(new)} points"))
                            paths.append(new)
                            dwa.reset(new)
                    last_progress_t = t
                    best_goal_dist = d_goal
                    best_remaining = dwa.remaining
                snap = perception.snapshot(t, state)
                if route is not None:
                    last_progress_t = t  # the timed route replans itself: a wait is no stall
                    xy = np.array([state.x, state.y])
                    timed, kind, detail = route.step(t, xy, goal, snap, dwa)
                    if kind:
                        events.append(Event(t, kind, detail))
                    if timed is not None:
                        paths.append(timed.path)
                cmd = yield Decision(t, state, snap, dwa)
                if cmd is None:
                    cmd = dwa.compute(state, snap, t)
                else:  # a command from outside: the controller still tracks the progress
                    dwa.tracker.lookahead_point(state.x, state.y, t)
                cmd_v, cmd_w = cmd.surge, cmd.omega
                if cmd.status in EPISODES and cmd.status != episode:
                    events.append(Event(t, cmd.status, EPISODES[cmd.status]))
                episode = cmd.status
            state = step(state, cmd_v, cmd_w, st.physics_dt, veh, st.current)
    trace = {c: np.asarray(v, dtype=float) for c, v in cols.items()}
    track_arr = np.asarray(tracks, dtype=float).reshape(len(tracks), len(obstacles), 2)
    return SimResult(
        trace=trace,
        events=events,
        path=paths[0] if paths else np.zeros((0, 2)),
        paths=paths,
        obstacle_tracks=track_arr,
        obstacle_radii=obstacles.radii.copy(),
        outcome=outcome,
        wall_time_s=time.perf_counter() - wall0,
        scenario=sc,
    )
