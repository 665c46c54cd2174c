"""Shared plumbing of the grid planners: padded state, budgets, results."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.metrics import polyline_length, turning_points
from usvplan.planning.base import Budget, PlanResult, PlanStatus

__all__ = [
    "UNLIMITED",
    "BudgetClock",
    "cells_result",
    "failed_result",
    "padded_state",
    "points_result",
    "run_chunks",
]

#: Expansion quota that stands for "no limit".
UNLIMITED = 1 << 62
#: Expansions per kernel call when a wall-time budget is set: about 5-20 ms of search,
#: so ``max_seconds`` is honoured to that granularity.
TIME_CHUNK = 1 << 16


def padded_state(grid: GridMap) -> tuple[np.ndarray, int]:
    """Flat uint8 ``(H + 2) * (W + 2)`` array, 1 = blocked (the ring too); and ``Wp``."""
    h, w = grid.shape
    state = np.ones((h + 2, w + 2), dtype=np.uint8)
    state[1:-1, 1:-1] = grid.occupancy
    return state.reshape(-1), w + 2


class BudgetClock:
    """Splits a :class:`Budget` into kernel quotas.

    ``max_expansions`` is enforced exactly inside the kernels. ``max_seconds`` is
    checked between chunks of ``chunk`` expansions (default :data:`TIME_CHUNK`),
    so a search may run over it by one chunk (a few milliseconds).
    """

    def __init__(self, budget: Budget | None, started: float, chunk: int = TIME_CHUNK) -> None:
        self.chunk = int(chunk)
        limit = None if budget is None else budget.max_expansions
        seconds = None if budget is None else budget.max_seconds
        self.remaining = UNLIMITED if limit is None else limit
        self.deadline = None if seconds is None else started + seconds
        self.used = 0

    def quota(self) -> int:
        """Expansions the next kernel call may do."""
        return self.remaining if self.deadline is None else min(self.remaining, self.chunk)

    def spend(self, expansions: int) -> bool:
        """Record ``expansions``; return whether the budget still allows more."""
        self.used += int(expansions)
        self.remaining -= int(expansions)
        if self.remaining <= 0:
            return False
        return self.deadline is None or time.perf_counter() < self.deadline


def run_chunks(clock: BudgetClock, step: Callable[[int], tuple[int, int]], more: int) -> int:
    """Call ``step(quota) -> (code, expansions)`` until ``code != more`` or the budget ends.

    Returns the last code (``more`` means the budget was spent).
    """
    while True:
        code, done = step(clock.quota())
        if not clock.spend(done) or code != more:
            return code


def cells_result(
    name: str,
    grid: GridMap,
    cells: np.ndarray,
    expansions: int,
    started: float,
    info: Mapping[str, Any] | None = None,
    nodes: np.ndarray | None = None,
) -> PlanResult:
    """A FOUND result whose path runs through the centres of ``nodes`` (default ``cells``)."""
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    through = cells if nodes is None else np.asarray(nodes, dtype=np.int64).reshape(-1, 2)
    path = grid.cell_to_world(through)
    return PlanResult(
        status=PlanStatus.FOUND,
        planner=name,
        path=path,
        cells=cells,
        length=polyline_length(path),
        turning_points=turning_points(through),
        expansions=int(expansions),
        planning_time_s=time.perf_counter() - started,
        info=dict(info or {}),
    )


def points_result(
    name: str,
    grid: GridMap,
    points: np.ndarray,
    expansions: int,
    started: float,
    info: Mapping[str, Any] | None = None,
) -> PlanResult:
    """A FOUND result through continuous grid points [cells]; ``cells`` is ``None``."""
    path = grid.grid_to_world(np.asarray(points, dtype=float).reshape(-1, 2))
    return PlanResult(
        status=PlanStatus.FOUND,
        planner=name,
        path=path,
        cells=None,
        length=polyline_length(path),
        turning_points=turning_points(path),
        expansions=int(expansions),
        planning_time_s=time.perf_counter() - started,
        info=dict(info or {}),
    )


def failed_result(
    name: str,
    status: PlanStatus,
    expansions: int,
    started: float,
    info: Mapping[str, Any] | None = None,
    *,
    with_cells: bool = True,
) -> PlanResult:
    """A NO_PATH or BUDGET_SPENT result: empty path, infinite length."""
    return PlanResult(
        status=status,
        planner=name,
        path=np.zeros((0, 2)),
        cells=np.zeros((0, 2), dtype=np.int64) if with_cells else None,
        length=math.inf,
        turning_points=0,
        expansions=int(expansions),
        planning_time_s=time.perf_counter() - started,
        info=dict(info or {}),
    )
