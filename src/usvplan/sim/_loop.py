"""The parts of the simulator's loop: the trace recorder, the stuck watch and the replan.

Apart from :mod:`usvplan.sim.simulator` so that its loop reads as the run's story
(record, judge, watch for stalls, ask for a command, step the physics).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.maps.kernels import clearance_at
from usvplan.sim._route import RoutePlanner
from usvplan.sim.events import Event
from usvplan.sim.obstacles import ObstacleSet
from usvplan.sim.settings import SimSettings
from usvplan.vehicle.model import State

__all__ = ["Recorder", "StuckWatch", "replan"]


class Recorder:
    """The trace, one row per physics step, and the movers' positions at each.

    A row is kept as one tuple and the columns are made once at the end (:meth:`arrays`);
    the hull's gap to the map is read from the map's row tables for the one point, without
    the array round trip of :meth:`GridMap.clearance` (the same kernel and arithmetic, so
    the same value): the record is a good part of a physics step's time.
    """

    def __init__(self, columns: tuple[str, ...], grid: GridMap, obstacles: ObstacleSet,
                 robot_radius: float) -> None:  # fmt: skip
        self.columns = columns
        self.rows: list[tuple[float, ...]] = []
        self.tracks: list[np.ndarray] = []
        self.grid, self.obstacles, self.robot_radius = grid, obstacles, robot_radius
        self._left, self._right = grid.row_tables
        self._origin = (float(grid.origin[0]), float(grid.origin[1]))
        self._resolution = float(grid.resolution)
        self._none = np.zeros((0, 2))  # every row's track without movers (never written)

    def record(self, t: float, s: State, cmd_v: float, cmd_w: float) -> tuple[float, float]:
        """Add the row of time ``t`` [s]; return the hull's gaps [m] to the map and to the
        nearest moving disc (``inf`` without movers): below 0 is a collision."""
        res = self._resolution
        gx, gy = (s.x - self._origin[0]) / res, (s.y - self._origin[1]) / res
        if not (math.isfinite(gx) and math.isfinite(gy)):  # as GridMap.clearance: 0
            gx = gy = -1.0
        d_static = float(clearance_at(self._left, self._right, gx, gy, 1e300)) * res
        d_static -= self.robot_radius
        d_move = math.inf
        if len(self.obstacles):
            obs_pos = self.obstacles.positions(t)
            rims = np.hypot(obs_pos[:, 0] - s.x, obs_pos[:, 1] - s.y) - self.obstacles.radii
            d_move = float(rims.min() - self.robot_radius)
        else:
            obs_pos = self._none
        self.rows.append((t, s.x, s.y, s.psi, s.u, s.v, s.r, cmd_v, cmd_w, d_static, d_move))
        self.tracks.append(obs_pos)
        return d_static, d_move

    def arrays(self) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """The trace columns and the movers' tracks ``(steps, m, 2)`` [m]."""
        table = np.asarray(self.rows, dtype=float).reshape(-1, len(self.columns))
        trace = {c: table[:, i].copy() for i, c in enumerate(self.columns)}
        n = len(self.tracks)
        return trace, np.asarray(self.tracks, dtype=float).reshape(n, len(self.obstacles), 2)


class StuckWatch:
    """No progress for ``stuck_time`` [s]: along the path (a detour may lead away from the
    goal for a while) or straight toward the goal, by more than ``stuck_progress`` [m]."""

    def __init__(self, settings: SimSettings, d_goal: float, remaining: float) -> None:
        self.st = settings
        self.replans = 0
        self.restart(0.0, d_goal, remaining)

    def restart(self, t: float, d_goal: float, remaining: float) -> None:
        """Count from ``t`` [s] again with these best distances [m]."""
        self.best_goal_dist, self.best_remaining, self.last_progress_t = d_goal, remaining, t

    def hold(self, t: float) -> None:
        """A wait that is not a stall (the timed route replans itself)."""
        self.last_progress_t = t

    def stuck(self, t: float, d_goal: float, remaining: float) -> bool:
        """Whether the vessel has made no progress for ``stuck_time`` at ``t`` [s]."""
        st = self.st
        if d_goal < self.best_goal_dist - st.stuck_progress or (
            remaining < self.best_remaining - st.stuck_progress
        ):
            self.best_goal_dist = min(self.best_goal_dist, d_goal)
            self.best_remaining = min(self.best_remaining, remaining)
            self.last_progress_t = t
        return t - self.last_progress_t >= st.stuck_time


def replan(planner: RoutePlanner, state: State, goal: np.ndarray, t: float,
           obstacles: ObstacleSet, settings: SimSettings, events: list[Event]) -> Any:  # fmt: skip
    """A new global path from where the vessel is at ``t`` [s] (the movers stamped on the
    map first when ``stamp_obstacles``), or ``None``; the attempt is told in ``events``."""
    here = np.array([state.x, state.y])
    stamp = None
    if settings.stamp_obstacles and len(obstacles):
        stamp = (obstacles.positions(t), obstacles.radii)
    new = planner.plan(here, goal, t, events, stamp)
    if new is None and stamp is not None:
        new = planner.plan(here, goal, t, events)
    if new is None:
        events.append(Event(t, "replan_failed", f"no path from here ({planner.failure})"))
    else:
        events.append(Event(t, "replanned", f"{len(new)} points"))
    return new
