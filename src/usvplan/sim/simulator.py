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

from usvplan.errors import ScenarioError
from usvplan.maps.grid import GridMap
from usvplan.sim.events import EPISODES, FINAL_EVENTS, Event  # noqa: F401 (re-exported)
from usvplan.sim.obstacles import ObstacleSet
from usvplan.sim.scenario import Scenario
from usvplan.sim.timed import make_route, sipp_static
from usvplan.vehicle.model import State, step

__all__ = ["TRACE_COLUMNS", "Event", "SimResult", "run"]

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
            "encounters": _encounter_log(self),
        }


def _encounter_log(result: SimResult) -> list[dict[str, Any]]:
    """COLREGs encounters with the run's vessels (:func:`usvplan.colregs.log.encounter_log`)."""
    from usvplan.colregs.log import encounter_log

    return encounter_log(result)


def _nearest_free(grid: GridMap, point: np.ndarray) -> tuple[int, int] | None:
    """Free cell of ``grid`` whose centre is nearest ``point``; ties to lower (y, x)."""
    free = np.argwhere(~grid.occupancy)  # rows (y, x), sorted
    if free.size == 0:
        return None
    centres = grid.cell_to_world(free[:, ::-1])
    d = np.hypot(centres[:, 0] - point[0], centres[:, 1] - point[1])
    k = int(np.argmin(d))
    return int(free[k, 1]), int(free[k, 0])


def _plan_cell(grid: GridMap, point: np.ndarray) -> tuple[tuple[int, int] | None, bool]:
    """Cell to plan from/to for a world point; ``(cell, adjusted)``."""
    cell = grid.world_to_cell(point)
    if grid.is_free(cell):
        return (int(cell[0]), int(cell[1])), False
    return _nearest_free(grid, point), True


def _stamp(grid: GridMap, centres: np.ndarray, radii: np.ndarray, keep: np.ndarray) -> GridMap:
    """Block cells whose centre lies within the given discs (except the cell ``keep``)."""
    occ = grid.occupancy.copy()
    ys, xs = np.mgrid[0 : grid.height, 0 : grid.width]
    cx = grid.origin[0] + (xs + 0.5) * grid.resolution
    cy = grid.origin[1] + (ys + 0.5) * grid.resolution
    for (px, py), rad in zip(centres, radii, strict=True):
        occ |= np.hypot(cx - px, cy - py) < rad
    kx, ky = int(keep[0]), int(keep[1])
    if 0 <= kx < grid.width and 0 <= ky < grid.height:
        occ[ky, kx] = grid.occupancy[ky, kx]
    return grid.with_occupancy(occ)


# Planners whose search applies the paper's safety rules (a)-(c), with the hybrid stages each
# one runs; relaxing the rules means the same stages on plain A* (the hybrid's ``search``).
_RULED_STAGES: dict[str, dict[str, str]] = {
    "hybrid": {},
    "improved_astar": {"pruner": "none", "smoothing": "none"},
    "improved_astar+prune": {"smoothing": "none"},
    "improved_astar+prune+bezier_paper": {"smoothing": "paper"},
}


def _relaxed_spec(spec: Any) -> dict[str, Any] | None:
    """The scenario's planner without rules (a)-(c), or None if it has none to relax."""
    name, params = (spec, {}) if isinstance(spec, str) else (spec["type"], dict(spec))
    if name not in _RULED_STAGES:
        return None
    params.pop("type", None)
    params.pop("endpoints", None)  # a rule of improved A* only
    return {**params, **_RULED_STAGES[name], "type": "hybrid", "search": "astar"}


class _Planner:
    """Global (re)planning on the inflated map, relaxing preferences before refusing.

    The hull (the map inflated by ``robot_radius``) is the hard constraint. The
    inflation margin and the paper's safety rules (a)-(c) are preferences: they
    keep a route away from the map, but on a map already inflated they count the
    margin twice and refuse passages the hull fits through. So when the scenario's
    planner finds no route, the same pipeline is tried on plain A* (rules relaxed),
    then on the map inflated by the hull alone (margin relaxed); each step that
    finds the route is told by a ``margin_relaxed`` event saying what was given up.
    """

    def __init__(self, scenario: Scenario) -> None:
        from usvplan.planning.registry import PLANNERS

        self.sc = scenario
        self.planner = sipp_static(scenario) or scenario.make_planner()
        radius = scenario.vehicle.robot_radius + scenario.settings.inflation_margin
        self.inflated = scenario.grid.inflate(radius)
        self.radius = radius
        relaxed = _relaxed_spec(scenario.planner_spec)
        self.relaxed = self.planner if relaxed is None else PLANNERS.make(relaxed)
        self._hull_map: GridMap | None = None
        self.failure = ""  # why the last plan failed, for the event's detail
        self.hull_only = False  # the last path needed the map inflated by the hull alone

    def _levels(self) -> list[tuple[Any, str, str]]:
        """(planner, which map, what the level gives up), preferred first."""
        margin = self.sc.settings.inflation_margin
        levels = [(self.planner, "inflated", "")]
        if self.relaxed is not self.planner:
            levels.append((self.relaxed, "inflated", "safety rules (a)-(c) relaxed"))
        if margin > 0:
            levels.append(
                (self.relaxed, "hull", f"inflation margin {margin:g} m -> 0 m (hull only)")
            )
        return levels

    def _map(self, which: str) -> GridMap:
        if which == "inflated":
            return self.inflated
        if self._hull_map is None:
            self._hull_map = self.sc.grid.inflate(self.sc.vehicle.robot_radius)
        return self._hull_map

    def plan(
        self, start: np.ndarray, goal: np.ndarray, t: float, events: list[Event], stamp: Any = None
    ) -> np.ndarray | None:
        failures = []
        for planner, which, relaxed in self._levels():
            found = self._plan_on(planner, self._map(which), start, goal, t, events, stamp)
            if isinstance(found, np.ndarray):
                self.hull_only = which == "hull"
                if relaxed:
                    events.append(Event(t, "margin_relaxed", f"{relaxed} ({failures[0]})"))
                return found
            failures.append(f"{relaxed}: {found}" if relaxed else found)
        self.failure = "; ".join(failures)
        return None

    def _plan_on(
        self,
        planner: Any,
        grid: GridMap,
        start: np.ndarray,
        goal: np.ndarray,
        t: float,
        events: list[Event],
        stamp: Any,
    ) -> np.ndarray | str:
        """The path on ``grid`` (start and goal points added), or why there is none."""
        if stamp is not None:
            grid = _stamp(grid, stamp[0], stamp[1] + self.radius, grid.world_to_cell(start))
        s, s_adj = _plan_cell(grid, start)
        g, g_adj = _plan_cell(grid, goal)
        if s is None or g is None:
            return "no free cell near the " + ("start" if s is None else "goal")
        result = planner.plan(grid, s, g)
        if not result.found or len(result.path) == 0:
            why = result.info.get("reason") or f"{result.status.value} from cell {s} to cell {g}"
            return f"{result.planner}: {why}"
        if s_adj:
            events.append(Event(t, "start_adjusted", f"planning from cell {s}"))
        if g_adj:
            events.append(Event(t, "goal_adjusted", f"planning to cell {g}"))
        return np.vstack([start[None, :], np.asarray(result.path, dtype=float), goal[None, :]])


def _margin_for(sc: Scenario, path: np.ndarray) -> float:
    """The map margin the local planner keeps along ``path`` [m].

    Called for a route found only on the map inflated by the hull alone.
    ``dwa.static_margin`` is a preference: where the route's narrowest passage
    leaves the hull less than twice that margin, the local planner keeps half of
    what is left (room to steer on both sides), but never less than a twentieth of
    the hull radius (about one control step's tracking error of the rollouts); the
    hull itself stays the hard constraint. Without this, a DWA
    told to keep 0.1 m stops in front of a passage that the global planner found
    because the hull fits through it.
    """
    want = sc.dwa.static_margin
    steps = np.linspace(0.0, 1.0, 9)[:-1, None]
    legs = path[:-1, None, :] + steps * (path[1:, None, :] - path[:-1, None, :])
    points = np.vstack([legs.reshape(-1, 2), path[-1:]])
    gap = float(np.min(sc.grid.clearance(points))) - sc.vehicle.robot_radius
    if gap >= 2.0 * want:
        return want
    floor = min(want, 0.05 * sc.vehicle.robot_radius)
    return max(floor, min(want, 0.5 * gap))


def _check_pose(sc: Scenario) -> None:
    grid = sc.grid
    for name, pt in (("start", sc.start[:2]), ("goal", sc.goal)):
        cell = grid.world_to_cell(np.asarray(pt))
        if not grid.in_bounds(cell):
            raise ScenarioError(f"{name}: {list(pt)} is outside the map")
        if grid.clearance(np.asarray(pt)) < sc.vehicle.robot_radius and name == "start":
            raise ScenarioError(f"{name}: the hull at {list(pt)} overlaps an obstacle")
        if not grid.is_free(cell):
            raise ScenarioError(f"{name}: {list(pt)} lies in an obstacle cell")
    # The DWA keeps the hull centre robot_radius + static_margin from the map; the
    # map's distance is 1-Lipschitz, so if even the goal is short of that by more
    # than goal_tolerance, no point within the tolerance is reachable: say so now
    # instead of timing out.
    need = sc.vehicle.robot_radius + sc.dwa.static_margin
    gap = float(grid.clearance(np.asarray(sc.goal)))
    if gap + sc.goal_tolerance < need:
        raise ScenarioError(
            f"goal: {list(sc.goal)} is {gap:.3f} m from the map, so no point within "
            f"goal_tolerance ({sc.goal_tolerance} m) keeps vehicle.robot_radius + "
            f"dwa.static_margin ({need:.3f} m) from it"
        )


def run(scenario: Scenario, seed: int | None = None) -> SimResult:
    """Simulate ``scenario``; ``seed`` overrides the scenario's seed.

    Returns
    -------
    SimResult
    """
    wall0 = time.perf_counter()
    sc = scenario
    st = sc.settings
    _check_pose(sc)
    rng = np.random.default_rng(st.seed if seed is None else seed)
    veh = sc.vehicle
    obstacles = ObstacleSet(sc.obstacles)
    events: list[Event] = []
    start = np.array(sc.start[:2], dtype=float)
    goal = np.array(sc.goal, dtype=float)
    planner = _Planner(sc)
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
        # the DWA's margin is given up only where the route's was (a passage only the hull
        # fits); on a coarse map a route that keeps the margin can still pass land squares
        # closely between its nodes, and the DWA then keeps the margin by itself
        margin = _margin_for(sc, path) if planner.hull_only else sc.dwa.static_margin
        if margin < sc.dwa.static_margin:
            events.append(
                Event(
                    0.0,
                    "margin_relaxed",
                    f"dwa.static_margin {sc.dwa.static_margin:g} m -> {margin:.3g} m: the "
                    "route's narrowest passage leaves less",
                )
            )
        dwa = sc.make_controller(
            control_period=st.control_dt, current=st.current, static_margin=margin
        )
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
                snap = obstacles.snapshot(t, rng, st.sensing_noise)
                if route is not None:
                    last_progress_t = t  # the timed route replans itself: a wait is no stall
                    xy = np.array([state.x, state.y])
                    timed, kind, detail = route.step(t, xy, goal, snap, dwa.tracker)
                    if kind:
                        events.append(Event(t, kind, detail))
                    if timed is not None:
                        paths.append(timed.path)
                cmd = dwa.compute(state, snap, t)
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
