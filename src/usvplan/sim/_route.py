"""The simulator's global route: planning that relaxes preferences before it refuses.

:class:`RoutePlanner` plans (and replans) the route on the inflated map and, where
the scenario's planner finds none, on plain A* and then on the map inflated by the
hull alone; :func:`margin_for` is the map margin the local planner keeps along a
route that needed the hull-only map. Used by :func:`usvplan.sim.simulator.run`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.registry import spec_params, spec_type
from usvplan.sim.events import Event
from usvplan.sim.scenario import Scenario
from usvplan.sim.timed import sipp_static

__all__ = ["RoutePlanner", "margin_for"]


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
    name, params = spec_type(spec), spec_params(spec)
    if name not in _RULED_STAGES:
        return None
    params.pop("endpoints", None)  # a rule of improved A* only
    return {**params, **_RULED_STAGES[name], "type": "hybrid", "search": "astar"}


class RoutePlanner:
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


def margin_for(sc: Scenario, path: np.ndarray, want: float) -> float:
    """The map margin the local planner keeps along ``path`` [m].

    Called for a route found only on the map inflated by the hull alone. The
    controller's ``static_margin`` (``want`` [m]) is a preference: where the route's
    narrowest passage leaves the hull less than twice that margin, the local planner keeps half of
    what is left (room to steer on both sides), but never less than a twentieth of
    the hull radius (about one control step's tracking error of the rollouts); the
    hull itself stays the hard constraint. Without this, a DWA
    told to keep 0.1 m stops in front of a passage that the global planner found
    because the hull fits through it.
    """
    steps = np.linspace(0.0, 1.0, 9)[:-1, None]
    legs = path[:-1, None, :] + steps * (path[1:, None, :] - path[:-1, None, :])
    points = np.vstack([legs.reshape(-1, 2), path[-1:]])
    # Below the cap the capped distance is the exact one; at or above it only "at least
    # 2 want" matters, and a cell more than that keeps rounding off the decision. The
    # cap spares the distance search its rows far from land (most of a clutter reset).
    cap = sc.vehicle.robot_radius + 2.0 * want + sc.grid.resolution
    gap = float(np.min(sc.grid.clearance(points, cap))) - sc.vehicle.robot_radius
    if gap >= 2.0 * want:
        return want
    floor = min(want, 0.05 * sc.vehicle.robot_radius)
    return max(floor, min(want, 0.5 * gap))
