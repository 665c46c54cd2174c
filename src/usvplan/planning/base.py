"""The planner contract: query as argument, status in the result, misuse raises.

A planner is built from one frozen parameter dataclass and answers any number
of queries: ``planner.plan(grid, start, goal, budget=...)``. Expected failures
(no path, budget spent) are :class:`PlanStatus` values of the returned
:class:`PlanResult`; a blocked or out-of-map start or goal raises
:class:`~usvplan.errors.InvalidStart` / :class:`~usvplan.errors.InvalidGoal`.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from usvplan.errors import (
    GoalOccupied,
    GoalOutOfBounds,
    InvalidGoal,
    InvalidStart,
    ParameterError,
    StartOccupied,
    StartOutOfBounds,
)
from usvplan.maps.grid import GridMap, as_gridmap
from usvplan.params import Params, from_mapping, param

__all__ = ["Budget", "PlanResult", "PlanStatus", "Planner", "check_query", "parse_cell"]


class PlanStatus(enum.StrEnum):
    """Outcome of a planning query."""

    FOUND = "found"
    NO_PATH = "no_path"
    BUDGET_SPENT = "budget_spent"


@dataclasses.dataclass(frozen=True)
class Budget(Params):
    """Limits of one query; ``None`` means unlimited."""

    max_expansions: int | None = param(
        None, low=1, doc="node expansions (grid planners) or iterations (RRT)"
    )
    max_seconds: float | None = param(None, low=0.0, low_open=True, unit="s", doc="wall time")

    @classmethod
    def coerce(cls, value: Any, where: str = "budget") -> Budget | None:
        """A :class:`Budget` from itself, ``None`` (unlimited) or a mapping of its fields.

        A plain number is refused: it could mean expansions or seconds.

        Examples
        --------
        >>> Budget.coerce({"max_seconds": 2})
        Budget(max_expansions=None, max_seconds=2.0)
        >>> Budget.coerce(5)
        Traceback (most recent call last):
        ...
        usvplan.errors.ParameterError: budget: expected a Budget or a mapping of its fields, got 5
        """
        if value is None or isinstance(value, Budget):
            return value
        if isinstance(value, Mapping):
            return from_mapping(cls, value, where)
        raise ParameterError(
            f"{where}: expected a Budget or a mapping of its fields, got {value!r}"
        )


@dataclasses.dataclass(frozen=True, eq=False)
class PlanResult:
    """What a planner returns.

    Attributes
    ----------
    status : PlanStatus
    planner : str
        Registry name of the planner that produced it.
    path : numpy.ndarray
        ``(N, 2)`` world coordinates [m] from start to goal; ``(0, 2)`` when not found.
    cells : numpy.ndarray or None
        ``(M, 2)`` int cells ``(x, y)`` of the grid path the result was built from
        (grid planners); ``None`` for planners that do not work on cells.
    length : float
        Length of ``path`` [m] (arc length for curves); ``inf`` when not found.
    turning_points : int
        Interior nodes where the direction changes (SPEC section 6).
    expansions : int
        Nodes expanded (grid search) or iterations (sampling).
    planning_time_s : float
        Wall time of the query [s].
    info : Mapping
        Planner-specific extras (stage results, curvature, ...).
    """

    status: PlanStatus
    planner: str
    path: np.ndarray
    cells: np.ndarray | None
    length: float
    turning_points: int
    expansions: int
    planning_time_s: float
    info: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def found(self) -> bool:
        """Whether a path was found."""
        return self.status is PlanStatus.FOUND

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict with the keys of ``usvplan plan --json``."""
        return {
            "status": str(self.status),
            "planner": self.planner,
            "path": np.asarray(self.path, dtype=float).tolist(),
            "cells": None if self.cells is None else np.asarray(self.cells).tolist(),
            "length": float(self.length) if np.isfinite(self.length) else None,
            "turning_points": int(self.turning_points),
            "expansions": int(self.expansions),
            "planning_time_s": float(self.planning_time_s),
        }


@runtime_checkable
class Planner(Protocol):
    """Protocol every registered planner follows.

    ``optimal``: returns a shortest path of its graph whenever one exists (the
    conformance suite compares its length with Dijkstra's); ``any_angle``: paths
    are not restricted to grid steps (the suite checks sight lines, not steps).
    """

    name: ClassVar[str]
    optimal: ClassVar[bool]
    any_angle: ClassVar[bool]
    params: Params

    def plan(
        self,
        grid: GridMap | np.ndarray,
        start: Sequence[int],
        goal: Sequence[int],
        *,
        budget: Budget | None = None,
    ) -> PlanResult:
        """Plan from cell ``start`` to cell ``goal``."""
        ...


def parse_cell(value: Sequence[int] | np.ndarray, what: str) -> tuple[int, int]:
    """Validate a cell given as two integers ``(x, y)``.

    Examples
    --------
    >>> parse_cell((3, 4.0), "start")
    (3, 4)
    >>> parse_cell("12", "goal")
    Traceback (most recent call last):
    ...
    usvplan.errors.InvalidGoal: goal must be two integers (x, y), got '12'
    """
    error = InvalidStart if what == "start" else InvalidGoal
    message = f"{what} must be two integers (x, y), got {value!r}"
    if isinstance(value, str | bytes):
        raise error(message)
    try:
        items = list(value)
        if len(items) != 2:
            raise error(message)
        out = []
        for item in items:
            if isinstance(item, bool | str | bytes) or not float(item).is_integer():
                raise error(message)
            out.append(int(item))
    except (TypeError, ValueError, OverflowError):
        raise error(message) from None
    return out[0], out[1]


def check_query(
    grid: GridMap | np.ndarray, start: Sequence[int], goal: Sequence[int]
) -> tuple[GridMap, tuple[int, int], tuple[int, int]]:
    """Validate a query; return the map and the cells as int tuples.

    Raises
    ------
    StartOutOfBounds, GoalOutOfBounds, StartOccupied, GoalOccupied

    Examples
    --------
    >>> import numpy as np
    >>> check_query(np.zeros((2, 3), bool), (0, 0), (2, 1))[1:]
    ((0, 0), (2, 1))
    >>> check_query(np.zeros((2, 3), bool), (0, 0), (3, 1))
    Traceback (most recent call last):
    ...
    usvplan.errors.GoalOutOfBounds: goal (3, 1) is outside the 3x2 map
    """
    g = as_gridmap(grid)
    s = parse_cell(start, "start")
    t = parse_cell(goal, "goal")
    for cell, what, outside, occupied in (
        (s, "start", StartOutOfBounds, StartOccupied),
        (t, "goal", GoalOutOfBounds, GoalOccupied),
    ):
        if not (0 <= cell[0] < g.width and 0 <= cell[1] < g.height):  # ints: no numpy
            raise outside(f"{what} {cell} is outside the {g.width}x{g.height} map")
        if not g.is_free(cell):
            raise occupied(f"{what} {cell} is an obstacle cell")
    return g, s, t
