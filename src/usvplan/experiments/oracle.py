"""The SIPP oracle: whether a scenario can be solved at all, knowing the movers' futures.

An upper bound for the benchmarks (``benchmarks/dynamic.py``, ``benchmarks/sipp.py``):
it is told the true tracks, which no controller is. Here, above :mod:`usvplan.sim`
and :mod:`usvplan.planning`, because it reads a scenario and plans with SIPP.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from usvplan.planning.base import Budget, PlanStatus
from usvplan.planning.sipp import SIPPParams, TimedPlan, movers_from_obstacles, plan_timed
from usvplan.sim.scenario import load_scenario

__all__ = ["oracle"]


def oracle(
    scenario: Any, params: SIPPParams | None = None, budget: Budget | None = None
) -> TimedPlan:
    """Whether a scenario can be solved at the vessel's top speed, knowing the futures.

    SIPP with the true tracks, for a point that moves at ``vehicle.v_max`` or waits
    (no acceleration or turn limits: an upper bound on what the USV can do, on the
    grid), on the map inflated by the hull plus half a cell diagonal (so straight
    moves between free cell centres keep the hull off the map), until
    ``time_limit``. A found plan ends in the goal's cell, which is within
    ``goal_tolerance`` when the tolerance is at least half a cell diagonal.
    """
    sc = load_scenario(scenario)
    g = sc.grid
    hull = sc.vehicle.robot_radius
    inflated = g.inflate(hull + g.resolution * math.sqrt(0.5))
    p = params or SIPPParams(speed=sc.vehicle.v_max, horizon=sc.settings.time_limit)
    movers = movers_from_obstacles(sc.obstacles, hull, sc.settings.time_limit + 1.0)
    start = tuple(int(v) for v in g.world_to_cell(sc.start[:2]))
    goal = tuple(int(v) for v in g.world_to_cell(sc.goal))
    for cell, what in ((start, "start"), (goal, "goal")):
        if not inflated.is_free(cell):
            empty = np.zeros((0, 2))
            reason = f"{what} too close to the map"
            return TimedPlan(
                PlanStatus.NO_PATH, empty, np.zeros(0), empty.astype(int), 0, 0.0, reason
            )
    return plan_timed(inflated, start, goal, movers, p, budget)
