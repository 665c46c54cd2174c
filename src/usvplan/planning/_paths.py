"""Shared plumbing of the grid planners: padded state, budgets, results."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.metrics import polyline_length, turning_points
from usvplan.planning._kernels import GROW, SEEN, HeapArrays, OpenList, SearchNodes
from usvplan.planning.base import Budget, PlanResult, PlanStatus

__all__ = [
    "FIRST_CHUNK",
    "TIME_CHUNK",
    "UNLIMITED",
    "BudgetClock",
    "GridSearch",
    "cells_result",
    "failed_result",
    "padded_state",
    "points_result",
    "run_chunks",
]

#: Expansion quota that stands for "no limit".
UNLIMITED = 1 << 62
#: Largest expansion quota per kernel call when a wall-time budget is set.
TIME_CHUNK = 1 << 16
#: First quota under a wall-time budget. Later quotas double up to the chunk and are
#: cut to what the measured time per expansion fits in the time left, so a search
#: overruns ``max_seconds`` by about one small chunk, whatever an expansion costs
#: (a Theta* expansion with long sight lines costs 10x an A* one).
FIRST_CHUNK = 256


def padded_state(grid: GridMap) -> tuple[np.ndarray, int]:
    """Flat uint8 ``(H + 2) * (W + 2)`` array, 1 = blocked (the ring too); and ``Wp``."""
    h, w = grid.shape
    state = np.ones((h + 2, w + 2), dtype=np.uint8)
    state[1:-1, 1:-1] = grid.occupancy
    return state.reshape(-1), w + 2


class GridSearch:
    """The per-query arrays of the best-first kernels, the start pushed on the open list.

    ``state``/``wp`` as :func:`padded_state`; ``g`` (cost so far [cells], valid where
    ``state`` has the SEEN bit) and ``parent`` per padded node; ``start``/``goal`` are
    padded node indices; ``heap`` the :class:`~usvplan.planning._kernels.OpenList`
    holding the start with key ``first_key``.
    """

    def __init__(
        self,
        grid: GridMap,
        start: tuple[int, int],
        goal: tuple[int, int],
        first_key: float = 0.0,
        capacity: int = 4096,
    ) -> None:
        self.state, self.wp = padded_state(grid)
        size = self.state.shape[0]
        self.g = np.empty(size)
        self.parent = np.empty(size, dtype=np.int32)
        self.start = (start[1] + 1) * self.wp + start[0] + 1
        self.goal = (goal[1] + 1) * self.wp + goal[0] + 1
        self.g[self.start] = 0.0
        self.parent[self.start] = -1
        self.state[self.start] |= SEEN
        self.heap = OpenList(capacity)
        self.heap.push(first_key, 0.0, self.start)

    @property
    def nodes(self) -> SearchNodes:
        """The arrays and indices a kernel reads, as one structure."""
        return SearchNodes(self.state, self.g, self.parent, self.wp, self.start, self.goal)

    def stepper(
        self, kernel: Callable[[HeapArrays, int, int], tuple[int, int, int]]
    ) -> Callable[[int], tuple[int, int]]:
        """``step(quota) -> (code, expansions)`` for :func:`run_chunks`.

        ``kernel(heap, heap_size, quota)`` runs a search kernel and returns ``(code,
        heap_size, expansions)``; a ``GROW`` code enlarges the heap and calls it
        again with the quota left.
        """
        heap = self.heap

        def step(quota: int) -> tuple[int, int]:
            done = 0
            while True:
                arrays = HeapArrays(heap.key, heap.node)
                code, heap.size, part = kernel(arrays, heap.size, quota - done)
                done += part
                if code != GROW:
                    return code, done
                heap.grow()

        return step


class BudgetClock:
    """Splits a :class:`Budget` into kernel quotas.

    ``max_expansions`` is enforced exactly inside the kernels. ``max_seconds`` is
    checked between kernel calls: the first call gets :data:`FIRST_CHUNK`
    expansions, each later one twice the previous (at most ``chunk``, default
    :data:`TIME_CHUNK`) but no more than the time left allows at the rate measured
    so far (setup included, so the estimate errs on the short side).

    Examples
    --------
    >>> clock = BudgetClock(Budget(max_seconds=60.0), time.perf_counter())
    >>> clock.quota(), clock.spend(256), clock.quota() <= 512
    (256, True, True)
    >>> BudgetClock(Budget(max_expansions=10), 0.0).quota()
    10
    """

    def __init__(self, budget: Budget | None, started: float, chunk: int = TIME_CHUNK) -> None:
        self.chunk = max(1, int(chunk))
        budget = Budget.coerce(budget)
        limit = None if budget is None else budget.max_expansions
        seconds = None if budget is None else budget.max_seconds
        self.remaining = UNLIMITED if limit is None else limit
        self.started = started
        self.deadline = None if seconds is None else started + seconds
        self.used = 0
        self._next = min(FIRST_CHUNK, self.chunk)

    def quota(self) -> int:
        """Expansions the next kernel call may do."""
        if self.deadline is None:
            return self.remaining
        quota = self._next
        self._next = min(2 * self._next, self.chunk)
        if self.used > 0:
            now = time.perf_counter()
            per_expansion = (now - self.started) / self.used
            if per_expansion > 0.0:
                fits = (self.deadline - now) / per_expansion
                quota = min(quota, max(16, int(fits) + 1))
        return min(self.remaining, quota)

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
    return _found(name, grid.cell_to_world(through), cells, expansions, started, info)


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
    return _found(name, path, None, expansions, started, info)


def _found(
    name: str,
    path: np.ndarray,
    cells: np.ndarray | None,
    expansions: int,
    started: float,
    info: Mapping[str, Any] | None,
) -> PlanResult:
    """The FOUND result of a world path [m]; length and turns are measured on it.

    Turning points are direction changes, so counting them on the world path or on
    the cells it runs through gives the same number (an affine map keeps them).
    """
    return PlanResult(
        status=PlanStatus.FOUND,
        planner=name,
        path=path,
        cells=cells,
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
