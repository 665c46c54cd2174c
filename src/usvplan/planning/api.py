"""``usvplan.plan``: one call from a map and two cells to a :class:`PlanResult`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.planning.base import Budget, PlanResult
from usvplan.planning.registry import PLANNERS

__all__ = ["plan"]


def plan(
    grid: GridMap | np.ndarray,
    start: Sequence[int],
    goal: Sequence[int],
    planner: str | Mapping[str, Any] = "astar",
    *,
    budget: Budget | None = None,
    **params: Any,
) -> PlanResult:
    """Plan a path from cell ``start`` to cell ``goal``.

    Parameters
    ----------
    grid : GridMap or numpy.ndarray
        The map; a bool array means resolution 1 and origin (0, 0), row = y.
    start, goal : (int, int)
        Cells ``(x, y)``, y up (SPEC section 1).
    planner : str or Mapping
        A registered name (see ``usvplan.planning.PLANNERS.names()``) or
        ``{"type": name, **params}``.
    budget : Budget or Mapping, optional
        Expansion or time limit of the query; a mapping gives its fields
        (``{"max_seconds": 2}``). A plain number is refused (``ParameterError``).
    **params
        Planner parameters, e.g. ``heuristic="octile"``, ``weight=1.5``.

    Returns
    -------
    PlanResult

    Raises
    ------
    InvalidStart, InvalidGoal
        Start or goal outside the map or blocked.
    ParameterError
        Unknown planner or parameter, or a value out of range.
    """
    return PLANNERS.make(planner, **params).plan(grid, start, goal, budget=Budget.coerce(budget))
