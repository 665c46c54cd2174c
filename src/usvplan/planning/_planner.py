"""The one ``plan()`` of the grid planners: validate the query, then the planner's search.

Every registered planner derives from :class:`GridPlanner` and writes only its
``_plan`` (the search on a validated query); the checks and errors of a query
(:func:`~usvplan.planning.base.check_query`) and the clock start are here once.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any, ClassVar, NamedTuple

import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.planning.base import Budget, PlanResult, check_query

__all__ = ["GridPlanner", "Query"]


class Query(NamedTuple):
    """A validated query: the map, start and goal cells, the budget, the clock start [s]."""

    grid: GridMap
    start: tuple[int, int]
    goal: tuple[int, int]
    budget: Budget | None
    started: float


class GridPlanner:
    """Base of the grid planners: ``plan(grid, start, goal, budget=...)`` -> ``_plan``.

    A subclass declares ``name``, ``Params``, ``optimal`` (returns a shortest
    path of its graph) and ``any_angle`` (paths not restricted to grid steps), as
    class attributes or in its class line (``class JPS(GridPlanner, name="jps",
    params=JPSParams, optimal=True)``); the conformance suite reads both.
    """

    name: ClassVar[str]
    Params: ClassVar[type]
    optimal: ClassVar[bool]
    any_angle: ClassVar[bool] = False

    def __init_subclass__(cls, **declared: Any) -> None:
        """``class X(GridPlanner, name=..., params=..., optimal=..., any_angle=...)``."""
        for key in ("name", "params", "optimal", "any_angle"):
            if key in declared:
                setattr(cls, "Params" if key == "params" else key, declared.pop(key))
        super().__init_subclass__(**declared)

    def __init__(self, params: Any = None) -> None:
        self.params = params if params is not None else self.Params()

    def _clock(self) -> float:
        """Wall clock [s] of the query's start."""
        return time.perf_counter()

    def plan(
        self,
        grid: GridMap | np.ndarray,
        start: Sequence[int],
        goal: Sequence[int],
        *,
        budget: Budget | None = None,
    ) -> PlanResult:
        """Plan from cell ``start`` to cell ``goal`` (``(x, y)``, y up).

        Returns a :class:`~usvplan.planning.base.PlanResult` (world coordinates
        [m]); a query the planner cannot answer in ``budget`` is a status, not an
        error.

        Raises
        ------
        StartOutOfBounds, GoalOutOfBounds, StartOccupied, GoalOccupied
        """
        started = self._clock()
        checked, s, t = check_query(grid, start, goal)
        return self._plan(Query(checked, s, t, Budget.coerce(budget), started))

    def _plan(self, query: Query) -> PlanResult:
        """The search on a validated query."""
        raise NotImplementedError
