"""improved_astar obeys SPEC section 3 on every edge (independent predicate, random maps)."""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
import pytest
from _plan_geometry import OFFSETS, blocked, improved_excluded, legal_step
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from usvplan.planning import PLANNERS, PlanStatus


def reference_length(occ, start, goal, excluded) -> float:
    """Plain Dijkstra over the edges the predicate allows (pure Python, exact graph)."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    done = set()
    while heap:
        d, p = heapq.heappop(heap)
        if p in done:
            continue
        done.add(p)
        if p == goal:
            return d
        for dx, dy in OFFSETS.values():
            n = (p[0] + dx, p[1] + dy)
            if blocked(occ, *n) or excluded(occ, p, n):
                continue
            nd = d + (math.sqrt(2.0) if dx and dy else 1.0)
            if nd < dist.get(n, math.inf) - 1e-12:
                dist[n] = nd
                heapq.heappush(heap, (nd, n))
    return math.inf


def edges(cells):
    cells = [tuple(int(v) for v in c) for c in cells]
    return list(itertools.pairwise(cells))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.05, 0.35),
    heuristic=st.sampled_from(["octile", "manhattan"]),
)
def test_never_takes_an_excluded_edge(seed, density, heuristic):
    rng = np.random.default_rng(seed)
    occ = rng.random((16, 16)) < density
    free = np.argwhere(~occ)
    assume(len(free) >= 2)
    i, j = rng.choice(len(free), size=2, replace=False)
    start, goal = (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))
    result = PLANNERS.make("improved_astar", heuristic=heuristic).plan(occ, start, goal)
    expected = reference_length(occ, start, goal, improved_excluded)
    if result.status is PlanStatus.FOUND:
        for a, b in edges(result.cells):
            assert not improved_excluded(occ, a, b), (a, b)
        if heuristic == "octile":  # admissible: shortest path of the pruned graph
            assert math.isclose(result.length, expected, rel_tol=1e-12)
        else:
            assert result.length >= expected - 1e-9
    else:
        assert result.status is PlanStatus.NO_PATH
        assert math.isinf(expected)
        assert result.info["reason"]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), density=st.floats(0.05, 0.35))
def test_relaxed_endpoints_only_relax_the_end_edges(seed, density):
    rng = np.random.default_rng(seed)
    occ = rng.random((14, 14)) < density
    free = np.argwhere(~occ)
    assume(len(free) >= 2)
    i, j = rng.choice(len(free), size=2, replace=False)
    start, goal = (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))
    result = PLANNERS.make("improved_astar", endpoints="relaxed").plan(occ, start, goal)

    def excluded(occ_, p, n):
        if p == start or n == goal:
            return not legal_step(occ_, p, n, "no-cut") and improved_excluded(occ_, p, n)
        return improved_excluded(occ_, p, n)

    expected = reference_length(occ, start, goal, excluded)
    if result.found:
        path_edges = edges(result.cells)
        for k, (a, b) in enumerate(path_edges):
            if k in (0, len(path_edges) - 1):
                assert legal_step(occ, a, b, "no-cut")
            else:
                assert not improved_excluded(occ, a, b), (a, b)
        assert math.isclose(result.length, expected, rel_tol=1e-12)
    else:
        assert math.isinf(expected)


def _map_with(blocked_neighbours, size=9):
    """A free map with the paper-numbered neighbours of P = (4, 4) blocked."""
    occ = np.zeros((size, size), dtype=bool)
    for k in blocked_neighbours:
        dx, dy = OFFSETS[k]
        occ[4 + dy, 4 + dx] = True
    return occ


P = (4, 4)


def _toward(k):
    dx, dy = OFFSETS[k]
    return (P[0] + dx, P[1] + dy)


@pytest.mark.parametrize(
    ("blocked_neighbours", "edge_to", "rule"),
    [
        # (a) dangerous node: a blocked orthogonal neighbour excludes its two diagonals
        ((2,), 1, "a"),
        ((2,), 3, "a"),
        ((4,), 1, "a"),
        ((4,), 6, "a"),
        ((5,), 3, "a"),
        ((5,), 8, "a"),
        ((7,), 6, "a"),
        ((7,), 8, "a"),
        # (b) narrow passage: a free orthogonal neighbour between two blocked diagonals
        ((1, 3), 2, "b"),
        ((1, 6), 4, "b"),
        ((3, 8), 5, "b"),
        ((6, 8), 7, "b"),
        ((1, 5), 2, "c"),  # Table 2
        ((4, 3), 2, "c"),
        ((2, 8), 5, "c"),
        ((3, 7), 5, "c"),
        ((5, 6), 7, "c"),
        ((8, 4), 7, "c"),
        ((7, 1), 4, "c"),
        ((6, 2), 4, "c"),
    ],
)
def test_each_rule_by_hand(blocked_neighbours, edge_to, rule):
    occ = _map_with(blocked_neighbours)
    target = _toward(edge_to)
    assert improved_excluded(occ, P, target)
    # A* (the cut rule for rule (a), no-cut otherwise) takes the direct edge ...
    corner = "cut" if rule == "a" else "no-cut"
    direct = PLANNERS.make("astar", corner=corner).plan(occ, P, target)
    assert direct.cells.tolist() == [list(P), list(target)]
    # ... the improved search never does: it goes round, or (when the target is
    # itself in the gap and every way in is excluded) finds no path.
    improved = PLANNERS.make("improved_astar").plan(occ, P, target)
    expected = reference_length(occ, P, target, improved_excluded)
    if math.isinf(expected):
        assert improved.status is PlanStatus.NO_PATH
        return
    assert improved.found
    assert (P, target) not in edges(improved.cells)
    assert math.isclose(improved.length, expected) and improved.length > direct.length
    for a, b in edges(improved.cells):
        assert not improved_excluded(occ, a, b)


def test_free_neighbours_not_named_by_a_rule_stay_allowed():
    occ = _map_with((2,))  # rule (a) removes 1 and 3 only
    for k in (4, 5, 6, 7, 8):
        r = PLANNERS.make("improved_astar").plan(occ, P, _toward(k))
        assert r.cells.tolist() == [list(P), list(_toward(k))]


def test_start_in_one_cell_gap_strict_and_relaxed():
    occ = np.zeros((7, 9), dtype=bool)
    occ[3, :] = True
    occ[3, 4] = False  # a one-cell gap in a wall
    occ[2, 3] = occ[2, 5] = True  # ... with obstacles beside its lower exit
    occ[4, 3] = occ[4, 5] = True  # ... and its upper one: rule (b) shuts both
    start, goal = (4, 3), (4, 6)  # the start sits in the gap
    strict = PLANNERS.make("improved_astar").plan(occ, start, goal)
    assert strict.status is PlanStatus.NO_PATH
    assert "start (4, 3)" in strict.info["reason"]
    relaxed = PLANNERS.make("improved_astar", endpoints="relaxed").plan(occ, start, goal)
    assert relaxed.found
    first = edges(relaxed.cells)[0]
    assert legal_step(occ, *first, "no-cut")


def test_goal_unreachable_by_rules_says_so():
    occ = np.zeros((5, 7), dtype=bool)
    occ[0:2, 3] = True
    occ[3:5, 3] = True  # the goal (3, 2) is a one-cell gap in a wall
    r = PLANNERS.make("improved_astar").plan(occ, (0, 2), (3, 2))
    assert r.status is PlanStatus.NO_PATH
    assert "goal (3, 2)" in r.info["reason"]
    assert PLANNERS.make("improved_astar", endpoints="relaxed").plan(occ, (0, 2), (3, 2)).found


def test_paper_manhattan_heuristic_is_accepted():
    occ = np.zeros((10, 10), dtype=bool)
    r = PLANNERS.make("improved_astar", heuristic="manhattan").plan(occ, (1, 1), (8, 8))
    assert r.found and math.isclose(r.length, 7 * math.sqrt(2))


@pytest.mark.parametrize("rule", ["improved", "no-cut", "cut"])
def test_successor_tables_equal_the_independent_predicate_for_all_256_patterns(rule):
    from usvplan.planning._rules import RULE_CODES, neighbours_of, successor_tables

    table = successor_tables()[RULE_CODES[rule]]
    for mask in range(256):
        occ = np.zeros((3, 3), dtype=bool)
        for k in range(1, 9):
            if mask >> (k - 1) & 1:
                dx, dy = OFFSETS[k]
                occ[1 + dy, 1 + dx] = True
        expected = set()
        for k, (dx, dy) in OFFSETS.items():
            n = (1 + dx, 1 + dy)
            if rule == "improved":
                ok = not improved_excluded(occ, (1, 1), n)
            else:
                ok = legal_step(occ, (1, 1), n, rule)
            if ok:
                expected.add(k)
        assert set(neighbours_of(table[mask])) == expected, (rule, mask)
