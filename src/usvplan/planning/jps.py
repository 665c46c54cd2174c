"""Jump Point Search without corner cutting (SPEC section 9).

Harabor & Grastien's JPS (AAAI 2011) in its no-corner-cutting form (the
variant of their 2012/2014 papers and of the Moving AI benchmark): a diagonal
step needs both orthogonal cells free. Pruning rules, for a node ``x`` reached
from its parent by the direction ``(dx, dy)``:

* straight move ``(dx, 0)``: the natural successor ``(dx, 0)``; for each side
  ``s = +-1`` whose cell ``x + (0, s)`` is free while the cell behind it,
  ``x + (-dx, s)``, is blocked, the forced successors ``(0, s)`` and ``(dx, s)``
  (and likewise for vertical moves);
* diagonal move: the natural successors ``(dx, 0)``, ``(0, dy)`` and ``(dx, dy)``;
  without corner cutting a diagonal move has no forced successors.

A straight jump stops at a cell with a forced successor or at the goal; a
diagonal jump stops where one of its two straight jumps finds something.
Straight jumps are O(1): where each one stops depends on the map only, so
:func:`straight_tables` computes it once per map (4 int32 per cell, O(cells),
kept on the immutable :class:`~usvplan.maps.grid.GridMap` instance and reused by
later queries on it); the goal is checked against the jump's span. The
jump points are searched with A* and the octile heuristic, so the length is the
optimal octile length of the no-cut grid, the same as :class:`~usvplan.planning.astar.AStar`.
``cells`` is the full cell-by-cell path (jumps expanded), ``info["jump_points"]``
the jump points; ``expansions`` counts expanded jump points. Ties: as the A*
heap (lower ``f``, then larger ``g``).

Examples
--------
>>> import numpy as np
>>> occ = np.zeros((5, 7), dtype=bool); occ[1:4, 3] = True
>>> r = JPS(JPS.Params()).plan(occ, (0, 2), (6, 2))
>>> round(r.length, 4), r.info["jump_points"].tolist()
(7.6569, [[0, 2], [2, 0], [4, 0], [6, 2]])
>>> len(r.cells)
7
"""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.params import Params
from usvplan.planning import _kernels
from usvplan.planning._kernels import CLOSED, FOUND, MORE, NO_PATH, SEEN
from usvplan.planning._paths import BudgetClock, GridSearch, cells_result, failed_result, run_chunks
from usvplan.planning._planner import GridPlanner, Query
from usvplan.planning.base import PlanResult, PlanStatus

__all__ = ["JPS"]

#: Jump-point expansions per kernel call under a wall-time budget.
TIME_CHUNK = 4096


@numba.njit(cache=True, inline="always")
def _free(state, n):  # noqa: ANN001
    return not state[n] & 1


@numba.njit(cache=True)
def straight_tables(state, wp: int):  # noqa: ANN001
    """Per padded cell and straight direction (E, W, N, S), where a straight jump stops.

    ``t = table[k, n]``: the scan from ``n`` in direction ``k`` meets, ``|t|`` cells
    on, a cell with a forced neighbour (``t > 0``: a jump point) or a blocked cell
    (``t < 0``: the jump fails), the cells between being free and unforced. It
    depends on the map only, so it is computed once per map (O(cells)).
    """
    n_cells = state.shape[0]
    h = n_cells // wp
    table = np.empty((4, n_cells), np.int32)
    table[:, :wp] = 0  # the padding ring is never a jump origin
    table[:, n_cells - wp :] = 0
    for k in range(4):
        step = (1, -1, wp, -wp)[k]
        side = wp if k < 2 else 1
        for i in range(1, h - 1):
            y = h - 1 - i if k == 2 else i  # northward scans need the row above first
            row = y * wp
            table[k, row] = 0
            table[k, row + wp - 1] = 0
            for j in range(1, wp - 1):
                x = wp - 1 - j if k == 0 else j  # eastward scans need the cell east first
                n = row + x
                m = n + step
                if state[m] & 1:
                    t = -1
                elif (_free(state, m + side) and not _free(state, n + side)) or (
                    _free(state, m - side) and not _free(state, n - side)
                ):
                    t = 1
                else:
                    t = table[k, m]
                    t = t + 1 if t > 0 else t - 1
                table[k, n] = t
    return table


@numba.njit(cache=True, inline="always")
def _jump_straight(table, k: int, n: int, nx: int, ny: int, step: int, gx: int, gy: int) -> int:  # noqa: ANN001
    """Jump from ``n`` = (nx, ny) in straight direction ``k`` (flat offset ``step``)."""
    t = table[k, n]
    reach = t if t > 0 else -t - 1  # free, unforced cells ahead before the stop
    if k < 2:
        ahead = (gx - nx) * step if gy == ny else 0
    else:
        ahead = (gy - ny) * (1 if step > 0 else -1) if gx == nx else 0
    if 0 < ahead <= reach:
        return n + ahead * step
    if t > 0:
        return n + t * step
    return -1


@numba.njit(cache=True)
def _jump_diagonal(state, table, n: int, dx: int, dy: int, wp: int, goal: int) -> int:  # noqa: ANN001
    """Jump from ``n`` along the diagonal ``(dx, dy)``."""
    sx = dx
    sy = dy * wp
    kx = 0 if dx > 0 else 1
    ky = 2 if dy > 0 else 3
    gy = goal // wp
    gx = goal - gy * wp
    ny = n // wp
    nx = n - ny * wp
    while True:
        if state[n + sx] & 1 or state[n + sy] & 1 or state[n + sx + sy] & 1:
            return -1
        n = n + sx + sy
        nx += dx
        ny += dy
        if n == goal:
            return n
        if (
            _jump_straight(table, kx, n, nx, ny, sx, gx, gy) >= 0
            or _jump_straight(table, ky, n, nx, ny, sy, gx, gy) >= 0
        ):
            return n


@numba.njit(cache=True)
def _sign(v: int) -> int:
    return (v > 0) - (v < 0)


@numba.njit(cache=True)
def jps_search(
    nodes: _kernels.SearchNodes,
    heap: _kernels.HeapArrays,
    size: int,
    table: np.ndarray,
    quota: int,
) -> tuple[int, int, int]:
    """A* over jump points for at most ``quota`` expansions; see :func:`_kernels.search`.

    Returns ``(code, size, expansions)``.
    """
    state, g, parent, wp, start, goal = nodes
    hk, hn = heap
    sqrt2 = math.sqrt(2.0)
    gy = goal // wp
    gx = goal - gy * wp
    dirs_x = np.empty(8, np.int64)
    dirs_y = np.empty(8, np.int64)
    tie = 1.0 - _kernels.TIE_EPS  # heap key = f - eps g: ties to the larger g
    expansions = 0
    while True:
        code, p, size, expansions = _kernels.next_to_expand(
            state, hk, hn, size, expansions, quota, goal
        )
        if code != _kernels.EXPAND:
            return code, size, expansions
        py = p // wp
        px = p - py * wp
        count = 0
        if p == start:
            for ddx in (-1, 0, 1):
                for ddy in (-1, 0, 1):
                    if ddx != 0 or ddy != 0:
                        dirs_x[count] = ddx
                        dirs_y[count] = ddy
                        count += 1
        else:
            q = parent[p]
            qy = q // wp
            dx = _sign(px - (q - qy * wp))
            dy = _sign(py - qy)
            if dx != 0 and dy != 0:
                for ddx, ddy in ((dx, 0), (0, dy), (dx, dy)):
                    dirs_x[count] = ddx
                    dirs_y[count] = ddy
                    count += 1
            else:
                dirs_x[0] = dx
                dirs_y[0] = dy
                count = 1
                ox = dy  # the two sides of a straight move: (ox, oy) and (-ox, -oy)
                oy = dx
                for s in (1, -1):
                    side = p + s * (ox + oy * wp)
                    behind = side - (dx + dy * wp)
                    if _free(state, side) and not _free(state, behind):
                        dirs_x[count] = s * ox
                        dirs_y[count] = s * oy
                        dirs_x[count + 1] = s * ox + dx
                        dirs_y[count + 1] = s * oy + dy
                        count += 2
        gp = g[p]
        for k in range(count):
            ddx = dirs_x[k]
            ddy = dirs_y[k]
            if ddx != 0 and ddy != 0:
                n = _jump_diagonal(state, table, p, ddx, ddy, wp, goal)
            else:
                k = (0 if ddx > 0 else 1) if ddx != 0 else (2 if ddy > 0 else 3)
                n = _jump_straight(table, k, p, px, py, ddx + ddy * wp, gx, gy)
            if n < 0 or state[n] & CLOSED:
                continue
            ny = n // wp
            nx = n - ny * wp
            steps = max(abs(nx - px), abs(ny - py))
            ng = gp + (steps * sqrt2 if ddx != 0 and ddy != 0 else float(steps))
            if not state[n] & SEEN or ng < g[n]:
                state[n] |= SEEN
                g[n] = ng
                parent[n] = p
                h = _kernels.heuristic(4, nx - gx, ny - gy)
                size = _kernels.heap_push(hk, hn, size, tie * ng + h, n)


@numba.njit(cache=True)
def _expand(jumps):  # noqa: ANN001
    """Cell-by-cell path through consecutive jump points (each pair is on a line)."""
    total = 1
    for i in range(jumps.shape[0] - 1):
        total += max(abs(jumps[i + 1, 0] - jumps[i, 0]), abs(jumps[i + 1, 1] - jumps[i, 1]))
    out = np.empty((total, 2), np.int64)
    out[0] = jumps[0]
    k = 1
    for i in range(jumps.shape[0] - 1):
        dx = jumps[i + 1, 0] - jumps[i, 0]
        dy = jumps[i + 1, 1] - jumps[i, 1]
        steps = max(abs(dx), abs(dy))
        sx = (dx > 0) - (dx < 0)
        sy = (dy > 0) - (dy < 0)
        for j in range(1, steps + 1):
            out[k, 0] = jumps[i, 0] + j * sx
            out[k, 1] = jumps[i, 1] + j * sy
            k += 1
    return out


def _cached_tables(grid: GridMap, state: np.ndarray, wp: int) -> np.ndarray:
    """The map's :func:`straight_tables`, cached with the (immutable) GridMap."""

    def build(_: GridMap) -> np.ndarray:
        table = straight_tables(state, wp)
        table.setflags(write=False)
        return table

    return grid.derived("jps.straight_tables", build)


@dataclasses.dataclass(frozen=True)
class JPSParams(Params):
    """JPS has no parameters: octile heuristic, no corner cutting."""


class JPS(GridPlanner, name="jps", params=JPSParams, optimal=True, any_angle=False):
    """Jump Point Search, no corner cutting; returns A*'s optimal octile length."""

    def _plan(self, query: Query) -> PlanResult:
        """Plan from cell ``start`` to cell ``goal`` (``(x, y)``, y up).

        ``max_seconds`` is checked between kernel calls of at most :data:`TIME_CHUNK`
        jump-point expansions (see :class:`~usvplan.planning._paths.BudgetClock`).
        """
        grid, s_cell, t_cell, budget, started = query
        run = GridSearch(grid, s_cell, t_cell, capacity=1024)
        table = _cached_tables(grid, run.state, run.wp)
        clock = BudgetClock(budget, started, chunk=TIME_CHUNK)
        nodes = run.nodes
        step = run.stepper(lambda heap, size, quota: jps_search(nodes, heap, size, table, quota))
        code = run_chunks(clock, step, MORE)
        if code == FOUND:
            jumps = _kernels.trace_path(run.parent, run.wp, run.goal)
            info = {"jump_points": jumps}
            return cells_result(self.name, grid, _expand(jumps), clock.used, started, info)
        status = PlanStatus.NO_PATH if code == NO_PATH else PlanStatus.BUDGET_SPENT
        return failed_result(self.name, status, clock.used, started)
