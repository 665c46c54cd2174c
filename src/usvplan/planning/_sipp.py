"""numba kernels of SIPP's search: the open list and the search over safe intervals.

The geometry (the views of the map and the movers, safe intervals, exact motion
checks) is in :mod:`usvplan.planning._sipp_geometry`; its names are re-exported here,
so this module is the one kernel namespace :mod:`usvplan.planning.sipp` reads.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from usvplan.planning._sipp_geometry import (
    GridView,
    Intervals,
    MoverView,
    motion_clear,
    safe_intervals,
    span_bound,
    unsafe_spans,
)

__all__ = [
    "GridView",
    "Intervals",
    "MoverView",
    "SearchArrays",
    "heap_push",
    "heuristic",
    "motion_clear",
    "safe_intervals",
    "search",
    "span_bound",
    "unsafe_spans",
]

# 8 moves: dx, dy; straight first (deterministic order)
DX = np.array([1, 0, -1, 0, 1, -1, -1, 1], dtype=np.int64)
DY = np.array([0, 1, 0, -1, 1, 1, -1, -1], dtype=np.int64)
FOUND, EXHAUSTED, MORE, GROW = 0, 1, 2, 3


class SearchArrays(NamedTuple):
    """Search state per safe interval and the open list (a binary heap on ``(f, -g)``)."""

    g: np.ndarray  # earliest arrival [s]
    parent: np.ndarray  # interval index of the predecessor, -1 at the start
    depart: np.ndarray  # departure time from the predecessor [s]
    closed: np.ndarray  # bool
    hf: np.ndarray  # heap keys f
    hg: np.ndarray  # heap keys g (larger first on equal f)
    hs: np.ndarray  # heap entries: interval index
    size: np.ndarray  # (1,) heap size


@numba.njit(cache=True)
def _less(hf: np.ndarray, hg: np.ndarray, i: int, j: int) -> bool:
    return hf[i] < hf[j] or (hf[i] == hf[j] and hg[i] > hg[j])


@numba.njit(cache=True)
def _swap(sa: SearchArrays, i: int, j: int) -> None:
    sa.hf[i], sa.hf[j] = sa.hf[j], sa.hf[i]
    sa.hg[i], sa.hg[j] = sa.hg[j], sa.hg[i]
    sa.hs[i], sa.hs[j] = sa.hs[j], sa.hs[i]


@numba.njit(cache=True)
def heap_push(sa: SearchArrays, f: float, g: float, s: int) -> bool:
    """Push interval ``s`` with key ``(f, -g)``; returns False when the heap is full."""
    n = sa.size[0]
    if n == sa.hf.shape[0]:
        return False
    sa.hf[n], sa.hg[n], sa.hs[n] = f, g, s
    sa.size[0] = n + 1
    while n > 0:
        p = (n - 1) // 2
        if not _less(sa.hf, sa.hg, n, p):
            break
        _swap(sa, n, p)
        n = p
    return True


@numba.njit(cache=True)
def _heap_pop(sa: SearchArrays) -> int:
    top = sa.hs[0]
    n = sa.size[0] - 1
    sa.size[0] = n
    if n > 0:
        sa.hf[0], sa.hg[0], sa.hs[0] = sa.hf[n], sa.hg[n], sa.hs[n]
        i = 0
        while True:
            left, best = 2 * i + 1, i
            if left < n and _less(sa.hf, sa.hg, left, best):
                best = left
            if left + 1 < n and _less(sa.hf, sa.hg, left + 1, best):
                best = left + 1
            if best == i:
                break
            _swap(sa, i, best)
            i = best
    return top


@numba.njit(cache=True)
def _cell_of(iv: Intervals, s: int) -> int:
    return np.searchsorted(iv.first, s, side="right") - 1


@numba.njit(cache=True)
def heuristic(grid: GridView, goal_x: int, goal_y: int, x: int, y: int, speed: float) -> float:
    """Octile distance [m] over ``speed``: a consistent lower bound of the time to go."""
    dx, dy = abs(goal_x - x), abs(goal_y - y)
    return (max(dx, dy) + (math.sqrt(2.0) - 1.0) * min(dx, dy)) * grid.res / speed


@numba.njit(cache=True)
def search(
    grid: GridView,
    mv: MoverView,
    iv: Intervals,
    sa: SearchArrays,
    goal_x: int,
    goal_y: int,
    speed: float,
    step: float,
    horizon: float,
    quota: int,
    room: int,
) -> tuple[int, int, int]:
    """Run up to ``quota`` expansions; return ``(code, expansions, goal interval)``.

    ``room`` is the most pushes one expansion can make (8 x the most safe intervals
    of a cell): with less free space on the heap the kernel returns ``GROW`` before
    expanding, and the caller enlarges the heap and calls again.
    """
    h, w = grid.free.shape
    done = 0
    while sa.size[0] > 0:
        if done >= quota:
            return MORE, done, -1
        if sa.size[0] + room > sa.hf.shape[0]:
            return GROW, done, -1
        s = _heap_pop(sa)
        if sa.closed[s]:
            continue
        sa.closed[s] = True
        done += 1
        c = _cell_of(iv, s)
        x, y = c % w, c // w
        if x == goal_x and y == goal_y:
            return FOUND, done, s
        g = sa.g[s]
        a_hi = iv.hi[s]
        ax = grid.ox + (x + 0.5) * grid.res
        ay = grid.oy + (y + 0.5) * grid.res
        for d in range(8):
            nx, ny = x + DX[d], y + DY[d]
            if nx < 0 or ny < 0 or nx >= w or ny >= h or not grid.free[ny, nx]:
                continue
            if d >= 4 and not (grid.free[y, nx] and grid.free[ny, x]):
                continue  # no corner cutting
            tau = (math.sqrt(2.0) if d >= 4 else 1.0) * grid.res / speed
            bx = grid.ox + (nx + 0.5) * grid.res
            by = grid.oy + (ny + 0.5) * grid.res
            nc = ny * w + nx
            for j in range(iv.first[nc], iv.first[nc + 1]):
                if sa.closed[j]:
                    continue
                hi = min(iv.hi[j], a_hi + tau, horizon)
                if max(iv.lo[j], g + tau) > hi:
                    if iv.lo[j] > a_hi + tau:
                        break
                    continue
                # departure times: the earliest that arrives within the interval, then
                # every ``step`` (kept exact: no wait is ever made of round-off)
                t_dep = max(g, iv.lo[j] - tau)
                while t_dep + tau <= hi:
                    if motion_clear(mv, ax, ay, bx, by, t_dep, t_dep + tau):
                        break
                    t_dep += step
                t_arr = t_dep + tau
                if t_arr > hi or t_arr >= sa.g[j]:
                    continue
                sa.g[j] = t_arr
                sa.parent[j] = s
                sa.depart[j] = t_dep
                f = t_arr + heuristic(grid, goal_x, goal_y, nx, ny, speed)
                heap_push(sa, f, t_arr, j)  # room was checked before the expansion
    return EXHAUSTED, done, -1
