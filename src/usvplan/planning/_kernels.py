"""Numba kernels of the A* family: 4-ary heap, best-first search, path tracing.

Memory layout (per query, O(cells), nothing else): the map is padded with one
ring of blocked cells so that neighbour look-ups need no bounds checks; a node is
the flat index ``(y + 1) * Wp + (x + 1)`` of the padded ``(H + 2, W + 2)`` grid.

* ``state``  uint8, bit 0 = blocked, bit 1 = closed (expanded), bit 2 = seen;
* ``g``      float64 cost-so-far [cells], valid where bit 2 (``SEEN``) of
  ``state`` is set (so ``g`` needs no O(cells) initialisation);
* ``parent`` int32 predecessor node, ``-1`` at the start;
* the open list: a 4-ary min-heap of ``(key, node)`` (float64, int32) with lazy
  deletion (a node is pushed again when its ``g`` improves; entries of closed
  nodes are skipped when popped), grown by doubling on request (GROW).

Heap key and tie-breaking: ``key = f - TIE_EPS * g`` with ``TIE_EPS = 2**-36``.
Among equal ``f`` the larger ``g`` (the node nearer the goal) comes first; other
ties follow the heap's own order, which depends only on the sequence of pushes,
so a query always gives the same path. One float per entry makes the heap about
1.5x faster than comparing ``(f, g)`` pairs. The price is exactness only in
theory: ordering by ``f - eps g`` is A* with weight ``1 / (1 - eps)``, whose path
is at most ``eps * L`` longer than the shortest, while two grid lengths
``a + b sqrt2`` with at most ``L`` steps that differ, differ by more than
``1 / (2.42 L)``. So the path is exactly optimal whenever ``L < 1.6e5`` cells
(at most ``1.5e-11`` relative off beyond), and ties are broken by ``g`` while
``f < 6e4`` cells (beyond, they fall back to heap order).

The search is resumable: :func:`search` runs at most ``quota`` expansions and
returns, so the caller can check a wall-time budget between chunks.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from usvplan._tiered import tiered

__all__ = [
    "FOUND",
    "GROW",
    "MORE",
    "NO_PATH",
    "TIE_EPS",
    "OpenList",
    "heap_pop",
    "heap_push",
    "heuristic",
    "neighbour_mask",
    "search",
    "trace_path",
]

FOUND, NO_PATH, MORE, GROW = 0, 1, 2, 3
EXPAND = 4  # next_to_expand: a node to expand (never returned by a search)
BLOCKED, CLOSED, SEEN = np.uint8(1), np.uint8(2), np.uint8(4)
#: Tie-breaking weight of ``g`` in the heap key (see the module docstring).
TIE_EPS = 2.0**-36

# heuristic codes
H_ZERO, H_MANHATTAN, H_EUCLIDEAN, H_CHEBYSHEV, H_OCTILE = 0, 1, 2, 3, 4
HEURISTIC_CODES = {
    "zero": H_ZERO,
    "manhattan": H_MANHATTAN,
    "euclidean": H_EUCLIDEAN,
    "chebyshev": H_CHEBYSHEV,
    "octile": H_OCTILE,
}
SQRT2_M1 = math.sqrt(2.0) - 1.0


class SearchNodes(NamedTuple):
    """The per-query arrays of a best-first kernel (see ``GridSearch``): the padded
    ``state`` bits, cost so far ``g`` [cells] and ``parent`` per padded node, the
    padded width ``wp`` and the padded ``start``/``goal`` indices."""

    state: np.ndarray
    g: np.ndarray
    parent: np.ndarray
    wp: int
    start: int
    goal: int


class HeapArrays(NamedTuple):
    """The open list's keys and nodes (its size travels separately: kernels return it)."""

    key: np.ndarray
    node: np.ndarray


class SearchRules(NamedTuple):
    """Successor masks (``(256,)``, :mod:`usvplan.planning._rules`) and the heuristic."""

    table: np.ndarray
    start_table: np.ndarray
    goal_table: np.ndarray
    hkind: int
    weight: float


class OpenList:
    """The heap arrays of one query, grown by doubling when a kernel returns GROW."""

    def __init__(self, capacity: int = 4096) -> None:
        self.key = np.empty(capacity, np.float64)
        self.node = np.empty(capacity, np.int32)
        self.size = 0

    def grow(self) -> None:
        """Double the capacity, keeping the entries."""
        cap = 2 * self.key.shape[0]
        for name in ("key", "node"):
            old = getattr(self, name)
            new = np.empty(cap, old.dtype)
            new[: self.size] = old[: self.size]
            setattr(self, name, new)

    def push(self, f: float, g: float, node: int) -> None:
        """Push one entry (used for the start)."""
        if self.size + 1 > self.key.shape[0]:
            self.grow()
        self.size = _heap_push_py(self.key, self.node, self.size, f - TIE_EPS * g, node)


@tiered(cache=True, inline="always")
def heuristic(kind: int, dx: int, dy: int) -> float:
    """Heuristic distance [cells] for the offset ``(dx, dy)`` to the goal."""
    ax = abs(dx)
    ay = abs(dy)
    if kind == 4:
        if ax > ay:
            return ax + SQRT2_M1 * ay
        return ay + SQRT2_M1 * ax
    if kind == 0:
        return 0.0
    if kind == 1:
        return float(ax + ay)
    if kind == 2:
        return math.sqrt(float(ax * ax + ay * ay))
    return float(max(ax, ay))


@tiered(cache=True, inline="always")
def heap_push(hk, hn, size, key, node):  # noqa: ANN001
    """Push ``(key, node)`` on the 4-ary heap (the caller guarantees room); return the size."""
    i = size
    while i > 0:
        up = (i - 1) >> 2
        if key < hk[up]:
            hk[i] = hk[up]
            hn[i] = hn[up]
            i = up
        else:
            break
    hk[i] = key
    hn[i] = node
    return size + 1


@tiered(cache=True)
def _heap_push_py(hk, hn, size, key, node):  # noqa: ANN001
    return heap_push(hk, hn, size, key, node)


@tiered(cache=True, inline="always")
def heap_pop(hk, hn, size):  # noqa: ANN001
    """Remove the first entry of the 4-ary heap; return ``(node, new_size)``."""
    node = hn[0]
    size -= 1
    if size > 0:
        key = hk[size]
        n = hn[size]
        i = 0
        while True:
            first = 4 * i + 1
            if first >= size:
                break
            best = first
            bk = hk[first]
            last = min(first + 4, size)
            for c in range(first + 1, last):
                if hk[c] < bk:
                    best = c
                    bk = hk[c]
            if bk < key:
                hk[i] = bk
                hn[i] = hn[best]
                i = best
            else:
                break
        hk[i] = key
        hn[i] = n
    return node, size


@tiered(cache=True, inline="always")
def next_to_expand(state, hk, hn, size, expansions, quota, goal):  # noqa: ANN001
    """Pop the heap until an open node comes up, close it and count it.

    Returns ``(code, node, size, expansions)``: ``EXPAND`` with the node to expand, or
    the search's answer: FOUND (``node`` is the goal), NO_PATH (the heap ran empty),
    MORE (``quota`` expansions done) or GROW (fewer than 8 heap slots left). Stale
    entries of nodes already closed are skipped; closed nodes are never re-opened.
    """
    cap = hk.shape[0] - 8
    while size > 0:
        if expansions >= quota:
            return MORE, -1, size, expansions
        if size > cap:
            return GROW, -1, size, expansions
        p, size = heap_pop(hk, hn, size)
        if state[p] & CLOSED:
            continue  # stale entry
        state[p] |= CLOSED
        expansions += 1
        return (FOUND if p == goal else EXPAND), p, size, expansions
    return NO_PATH, -1, size, expansions


@tiered(cache=True, inline="always")
def neighbour_mask(state, p: int, wp: int) -> int:  # noqa: ANN001
    """8-bit mask of the blocked neighbours of padded node ``p`` (bit ``k - 1`` = paper's k)."""
    return (
        (state[p + wp - 1] & 1)
        | ((state[p + wp] & 1) << 1)
        | ((state[p + wp + 1] & 1) << 2)
        | ((state[p - 1] & 1) << 3)
        | ((state[p + 1] & 1) << 4)
        | ((state[p - wp - 1] & 1) << 5)
        | ((state[p - wp] & 1) << 6)
        | ((state[p - wp + 1] & 1) << 7)
    )


@tiered(cache=True)
def search(
    nodes: SearchNodes,
    heap: HeapArrays,
    size: int,
    rules: SearchRules,
    quota: int,
) -> tuple[int, int, int]:
    """Best-first search on the padded grid for at most ``quota`` expansions.

    ``table``/``start_table``/``goal_table`` are ``(256,)`` successor masks (see
    :mod:`usvplan.planning._rules`): ``start_table`` is used when expanding the start,
    and an edge into the goal is allowed when ``table`` *or* ``goal_table`` allows it
    (pass ``table`` for both to apply one rule everywhere). Closed nodes are never
    re-opened.

    Returns ``(code, size, expansions)`` with ``code`` one of FOUND, NO_PATH (open
    list empty), MORE (quota used up) or GROW (the heap arrays need more room:
    enlarge them and call again).
    """
    state, g, parent, wp, start, goal = nodes
    hk, hn = heap
    table, start_table, goal_table, hkind, weight = rules
    sqrt2 = math.sqrt(2.0)
    offs = np.array([wp - 1, wp, wp + 1, -1, 1, -wp - 1, -wp, -wp + 1], dtype=np.int64)
    ddx = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)
    ddy = np.array([1, 1, 1, 0, 0, -1, -1, -1], dtype=np.int64)
    cost = np.array([sqrt2, 1.0, sqrt2, 1.0, 1.0, sqrt2, 1.0, sqrt2])
    dir_of = np.array([5, 6, 7, 3, -1, 4, 0, 1, 2], dtype=np.int64)  # (dy+1)*3+dx+1 -> d
    gy = goal // wp
    gx = goal - gy * wp
    tie = 1.0 - TIE_EPS  # key = f - eps g = tie * g + weight * h
    expansions = 0
    while True:
        code, p, size, expansions = next_to_expand(state, hk, hn, size, expansions, quota, goal)
        if code != EXPAND:
            return code, size, expansions
        gp = g[p]
        blocked = neighbour_mask(state, p, wp)
        allowed = start_table[blocked] if p == start else table[blocked]
        py = p // wp
        px = p - py * wp
        ex = gx - px
        ey = gy - py
        if abs(ex) <= 1 and abs(ey) <= 1:
            allowed |= goal_table[blocked] & (1 << dir_of[(ey + 1) * 3 + ex + 1])
        for d in range(8):
            if not (allowed >> d) & 1:
                continue
            n = p + offs[d]
            if state[n] & CLOSED:
                continue
            ng = gp + cost[d]
            if not state[n] & SEEN or ng < g[n]:
                state[n] |= SEEN
                g[n] = ng
                parent[n] = p
                h = heuristic(hkind, px + ddx[d] - gx, py + ddy[d] - gy)
                size = heap_push(hk, hn, size, tie * ng + weight * h, n)


@tiered(cache=True)
def trace_path(parent, wp: int, goal: int):  # noqa: ANN001
    """Cells ``(M, 2)`` int64 ``(x, y)`` (unpadded) from the start to ``goal``."""
    count = 1
    n = goal
    while parent[n] >= 0:
        n = parent[n]
        count += 1
    out = np.empty((count, 2), np.int64)
    n = goal
    for i in range(count - 1, -1, -1):
        y = n // wp
        out[i, 0] = n - y * wp - 1
        out[i, 1] = y - 1
        n = parent[n]
    return out
