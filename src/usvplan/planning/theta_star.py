"""Theta*: any-angle A* with exact line of sight (Nash, Daniel, Koenig, Felner 2007).

Basic Theta*: when the expanded node P generates a grid neighbour n (8-connected,
under the ``corner`` rule), n takes P's parent as its own parent if the segment
between their cell centres is clear, otherwise P. The heuristic is the true
Euclidean distance, which never over-estimates an any-angle path; with it a
Theta* path is never longer than the A* path under the same corner rule (every
grid edge A* could relax, Theta* relaxes too, to a value at most as large).

Line of sight is exact, in integer arithmetic on the cell squares (a
supercover walk of the segment between two cell centres):

* the segment is blocked if it enters the interior of a blocked square;
* where it passes exactly through a grid vertex, ``corner="no-cut"`` (default)
  blocks it if either of the two squares flanking it there is blocked (the
  segment may not even touch an obstacle: the any-angle form of the no-cut
  step), ``corner="cut"`` only if both are (squeezing between two diagonal
  obstacles).

``cells`` holds the path's node cells (its corners), ``path`` their centres.

Examples
--------
>>> import numpy as np
>>> occ = np.zeros((5, 9), dtype=bool); occ[0:3, 4] = True
>>> r = ThetaStar(ThetaStar.Params()).plan(occ, (0, 0), (8, 0))
>>> r.cells.tolist()
[[0, 0], [4, 3], [8, 0]]
>>> bool(line_of_sight(occ, (0, 0), (3, 3))), bool(line_of_sight(occ, (0, 0), (8, 0)))
(True, False)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numba
import numpy as np

from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap, as_gridmap
from usvplan.params import Params, param
from usvplan.planning import _kernels, _rules
from usvplan.planning._kernels import CLOSED, FOUND, MORE, NO_PATH, SEEN
from usvplan.planning._paths import (
    BudgetClock,
    GridSearch,
    cells_result,
    failed_result,
    padded_state,
    run_chunks,
)
from usvplan.planning._planner import GridPlanner, Query
from usvplan.planning.base import PlanResult, PlanStatus

__all__ = ["ThetaStar", "line_of_sight"]


@numba.njit(cache=True)
def _los(state, wp: int, a: int, b: int, no_cut: bool) -> bool:  # noqa: ANN001
    """Exact line of sight between the centres of padded cells ``a`` and ``b``."""
    ay = a // wp
    ax = a - ay * wp
    by = b // wp
    bx = b - by * wp
    dx = bx - ax
    dy = by - ay
    sx = (dx > 0) - (dx < 0)
    sy = (dy > 0) - (dy < 0)
    adx = abs(dx)
    ady = abs(dy)
    step_x = sx
    step_y = sy * wp
    n = a
    i = 0
    j = 0
    while i < adx or j < ady:
        # compare where the next vertical and horizontal grid lines are crossed
        cmp = (2 * i + 1) * ady - (2 * j + 1) * adx
        if cmp < 0:
            n += step_x
            i += 1
        elif cmp > 0:
            n += step_y
            j += 1
        else:  # through a grid vertex
            side1 = state[n + step_x] & 1
            side2 = state[n + step_y] & 1
            if (no_cut and (side1 or side2)) or (side1 and side2):
                return False
            n += step_x + step_y
            i += 1
            j += 1
        if state[n] & 1:
            return False
    return True


def line_of_sight(
    grid: GridMap | np.ndarray, a: Sequence[int], b: Sequence[int], corner: str = "no-cut"
) -> bool:
    """Whether the segment between the centres of cells ``a`` and ``b`` is clear.

    See the module docstring for the exact rule; cells outside the map are blocked.
    """
    if corner not in ("no-cut", "cut"):
        raise ParameterError(f"corner must be 'no-cut' or 'cut', got {corner!r}")
    g = as_gridmap(grid)
    state, wp = padded_state(g)
    for c in (a, b):
        if not g.in_bounds(c):
            return False
    fa = (int(a[1]) + 1) * wp + int(a[0]) + 1
    fb = (int(b[1]) + 1) * wp + int(b[0]) + 1
    if state[fa] & 1 or state[fb] & 1:
        return False
    return bool(_los(state, wp, fa, fb, corner == "no-cut"))


@numba.njit(cache=True)
def theta_search(
    nodes: _kernels.SearchNodes,
    heap: _kernels.HeapArrays,
    size: int,
    table: np.ndarray,
    no_cut: bool,
    quota: int,
) -> tuple[int, int, int]:
    """Theta* for at most ``quota`` expansions; returns ``(code, size, expansions)``."""
    state, g, parent, wp, _, goal = nodes
    hk, hn = heap
    sqrt2 = math.sqrt(2.0)
    offs = np.array([wp - 1, wp, wp + 1, -1, 1, -wp - 1, -wp, -wp + 1], dtype=np.int64)
    cost = np.array([sqrt2, 1.0, sqrt2, 1.0, 1.0, sqrt2, 1.0, sqrt2])
    gy = goal // wp
    gx = goal - gy * wp
    tie = 1.0 - _kernels.TIE_EPS  # heap key = f - eps g: ties to the larger g
    expansions = 0
    while True:
        code, p, size, expansions = _kernels.next_to_expand(
            state, hk, hn, size, expansions, quota, goal
        )
        if code != _kernels.EXPAND:
            return code, size, expansions
        blocked = _kernels.neighbour_mask(state, p, wp)
        allowed = table[blocked]
        q = parent[p]
        if q >= 0:
            qy = q // wp
            qx = q - qy * wp
        for d in range(8):
            if not (allowed >> d) & 1:
                continue
            n = p + offs[d]
            if state[n] & CLOSED:
                continue
            ny = n // wp
            nx = n - ny * wp
            if q >= 0 and _los(state, wp, q, n, no_cut):
                ng = g[q] + math.sqrt(float((nx - qx) ** 2 + (ny - qy) ** 2))
                via = q
            else:
                ng = g[p] + cost[d]
                via = p
            if not state[n] & SEEN or ng < g[n]:
                state[n] |= SEEN
                g[n] = ng
                parent[n] = via
                h = _kernels.heuristic(2, nx - gx, ny - gy)
                size = _kernels.heap_push(hk, hn, size, tie * ng + h, n)


@dataclasses.dataclass(frozen=True)
class ThetaStarParams(Params):
    """Parameters of :class:`ThetaStar`."""

    corner: str = param(
        "no-cut",
        choices=("no-cut", "cut"),
        doc="no-cut: grid steps and sight lines may not touch an obstacle square; "
        "cut: they may touch one corner but not squeeze between two diagonal obstacles",
    )


class ThetaStar(
    GridPlanner, name="theta_star", params=ThetaStarParams, optimal=False, any_angle=True
):
    """Any-angle Theta* with exact line of sight; never longer than A* (same corner rule)."""

    def _plan(self, query: Query) -> PlanResult:
        """Plan from cell ``start`` to cell ``goal`` (``(x, y)``, y up)."""
        grid, s_cell, t_cell, budget, started = query
        run = GridSearch(grid, s_cell, t_cell, capacity=1024)
        table = _TABLES[_rules.RULE_CODES[self.params.corner]]
        no_cut = self.params.corner == "no-cut"
        clock = BudgetClock(budget, started)
        nodes = run.nodes
        step = run.stepper(
            lambda heap, size, quota: theta_search(nodes, heap, size, table, no_cut, quota)
        )
        code = run_chunks(clock, step, MORE)
        if code == FOUND:
            nodes = _kernels.trace_path(run.parent, run.wp, run.goal)
            return cells_result(self.name, grid, nodes, clock.used, started)
        status = PlanStatus.NO_PATH if code == NO_PATH else PlanStatus.BUDGET_SPENT
        return failed_result(self.name, status, clock.used, started)


_TABLES = _rules.successor_tables()
