"""A*, weighted A*, Dijkstra and the paper's improved A* (SPEC sections 2, 3 and 9).

All four run the same numba kernel (:mod:`usvplan.planning._kernels`) on the
8-connected grid: step cost 1 straight and sqrt(2) diagonal (cells; the result's
length is in metres), ``f = g + w * h``. They differ in the heuristic ``h``, the
weight ``w`` and the successor rule:

==================  ==========  =====  =====================================
planner             heuristic   w      successors of the expanded node P
==================  ==========  =====  =====================================
``dijkstra``        none        --     ``corner`` rule
``astar``           any (oct.)  1      ``corner`` rule
``weighted_astar``  any (oct.)  1.5    ``corner`` rule
``improved_astar``  any (oct.)  1      rules (a), (b), (c) of SPEC section 3
==================  ==========  =====  =====================================

Heuristics (in cells): ``octile`` ``max + (sqrt2 - 1) min`` (admissible and
consistent on this grid: the default, optimal), ``euclidean`` the true
``sqrt(dx^2 + dy^2)`` (admissible, optimal, slower), ``chebyshev`` ``max(|dx|,
|dy|)`` (admissible, optimal, slowest), ``manhattan`` ``|dx| + |dy|`` (the
paper's; it over-estimates diagonal moves, so A* with it is NOT guaranteed to
return the shortest path).

Closed nodes are never re-opened. With an admissible, consistent heuristic and
``w = 1`` the path is shortest; otherwise (manhattan, ``w > 1``) it is at most
``w`` times (weighted) or some amount (manhattan) longer.

Tie-breaking (deterministic: the same query always gives the same path): lower
``f``, then larger ``g``, then the heap's own push-order-dependent order (see
:mod:`usvplan.planning._kernels` for the one-float heap key and why the result
stays exactly optimal). ``expansions`` counts closed nodes, the goal included.

Examples
--------
>>> import numpy as np
>>> occ = np.zeros((3, 4), dtype=bool); occ[1, 1:3] = True
>>> r = AStar(AStar.Params()).plan(occ, (0, 0), (3, 2))
>>> r.status.value, r.length, r.cells.tolist()  # no-cut: (2, 0) -> (3, 1) grazes (2, 1)
('found', 5.0, [[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2]])
>>> r = AStar(AStar.Params(corner="cut")).plan(occ, (0, 0), (3, 2))
>>> round(r.length, 4), r.cells.tolist()
(4.4142, [[0, 0], [1, 0], [2, 0], [3, 1], [3, 2]])
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any, ClassVar

import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.params import Params, param
from usvplan.planning import _kernels, _rules
from usvplan.planning._paths import BudgetClock, GridSearch, cells_result, failed_result, run_chunks
from usvplan.planning._planner import GridPlanner, Query
from usvplan.planning.base import Budget, PlanResult, PlanStatus

__all__ = ["AStar", "Dijkstra", "ImprovedAStar", "WeightedAStar", "grid_search"]

HEURISTICS = ("octile", "euclidean", "chebyshev", "manhattan")
CORNERS = ("no-cut", "cut")
_TABLES = _rules.successor_tables()

_HEURISTIC_DOC = (
    "distance-to-goal estimate: octile (admissible, default), euclidean (true euclidean), "
    "chebyshev, manhattan (over-estimates on an 8-grid: not optimal)"
)
_CORNER_DOC = (
    "no-cut: a diagonal step needs both orthogonal cells free (Moving AI rule); "
    "cut: refused only when both are blocked"
)


def grid_search(
    grid: GridMap,
    start: tuple[int, int],
    goal: tuple[int, int],
    budget: Budget | None,
    *,
    rule: int,
    heuristic: str,
    weight: float = 1.0,
    start_rule: int | None = None,
    goal_rule: int | None = None,
) -> tuple[PlanStatus, np.ndarray | None, int]:
    """Run the A*-family kernel; return ``(status, cells or None, expansions)``.

    ``rule`` selects a successor table of :mod:`usvplan.planning._rules`;
    ``start_rule`` applies to the edges out of the start, and an edge into the
    goal is allowed when ``rule`` or ``goal_rule`` allows it.
    """
    hkind = _kernels.HEURISTIC_CODES[heuristic]
    h0 = _kernels.heuristic(hkind, start[0] - goal[0], start[1] - goal[1])
    run = GridSearch(grid, start, goal, first_key=weight * h0)
    table = _TABLES[rule]
    start_table = _TABLES[rule if start_rule is None else start_rule]
    goal_table = _TABLES[rule if goal_rule is None else goal_rule]
    clock = BudgetClock(budget, time.perf_counter())
    nodes = run.nodes
    rules = _kernels.SearchRules(table, start_table, goal_table, hkind, float(weight))
    step = run.stepper(lambda heap, size, quota: _kernels.search(nodes, heap, size, rules, quota))
    code = run_chunks(clock, step, _kernels.MORE)
    if code == _kernels.FOUND:
        return PlanStatus.FOUND, _kernels.trace_path(run.parent, run.wp, run.goal), clock.used
    status = PlanStatus.NO_PATH if code == _kernels.NO_PATH else PlanStatus.BUDGET_SPENT
    return status, None, clock.used


class _AStarFamily(GridPlanner):
    """Shared ``plan`` of the kernel-based planners."""

    name: ClassVar[str]
    Params: ClassVar[type]
    optimal: ClassVar[bool]
    any_angle: ClassVar[bool] = False

    def _setup(self) -> dict[str, Any]:
        p = self.params
        return {
            "rule": _rules.RULE_CODES[p.corner],
            "heuristic": getattr(p, "heuristic", "zero"),
            "weight": getattr(p, "weight", 1.0),
        }

    def _explain(self, grid: GridMap, start: tuple, goal: tuple) -> dict[str, Any]:
        return {}

    def _plan(self, query: Query) -> PlanResult:
        """Plan from cell ``start`` to cell ``goal`` (``(x, y)``, y up).

        Returns a :class:`~usvplan.planning.base.PlanResult` whose path runs
        through the centres of ``cells`` (world coordinates [m]).
        """
        grid, s, t, budget, started = query
        status, cells, expansions = grid_search(grid, s, t, budget, **self._setup())
        if cells is not None:
            return cells_result(self.name, grid, cells, expansions, started)
        info = self._explain(grid, s, t) if status is PlanStatus.NO_PATH else {}
        return failed_result(self.name, status, expansions, started, info)


@dataclasses.dataclass(frozen=True)
class AStarParams(Params):
    """Parameters of :class:`AStar`."""

    heuristic: str = param("octile", choices=HEURISTICS, doc=_HEURISTIC_DOC)
    corner: str = param("no-cut", choices=CORNERS, doc=_CORNER_DOC)


class AStar(_AStarFamily, name="astar", params=AStarParams, optimal=True):
    """A* on the 8-connected grid (SPEC section 2); optimal with the default octile."""


@dataclasses.dataclass(frozen=True)
class WeightedAStarParams(Params):
    """Parameters of :class:`WeightedAStar`."""

    weight: float = param(1.5, low=1.0, high=1e6, doc="heuristic weight w in f = g + w*h")
    heuristic: str = param("octile", choices=HEURISTICS, doc=_HEURISTIC_DOC)
    corner: str = param("no-cut", choices=CORNERS, doc=_CORNER_DOC)


class WeightedAStar(_AStarFamily, name="weighted_astar", params=WeightedAStarParams, optimal=False):
    """Weighted A*: ``f = g + w h``; at most ``w`` times the shortest length (octile)."""


@dataclasses.dataclass(frozen=True)
class DijkstraParams(Params):
    """Parameters of :class:`Dijkstra`."""

    corner: str = param("no-cut", choices=CORNERS, doc=_CORNER_DOC)


class Dijkstra(_AStarFamily, name="dijkstra", params=DijkstraParams, optimal=True):
    """Dijkstra's algorithm (A* with ``h = 0``), stopping when the goal is expanded."""


@dataclasses.dataclass(frozen=True)
class ImprovedAStarParams(Params):
    """Parameters of :class:`ImprovedAStar`."""

    heuristic: str = param(
        "octile", choices=HEURISTICS, doc=_HEURISTIC_DOC + "; the paper uses manhattan"
    )
    endpoints: str = param(
        "strict",
        choices=("strict", "relaxed"),
        doc="strict: rules (a)-(c) on every edge; relaxed: the first edge out of the start "
        "and the last edge into the goal only obey the no-cut rule (a)",
    )


class ImprovedAStar(_AStarFamily, name="improved_astar", params=ImprovedAStarParams, optimal=False):
    """The paper's improvement 1: A* whose successors obey SPEC section 3 exactly.

    Rules, per edge P -> n relative to the expanded node P (neighbours numbered
    ``1 2 3 / 4 P 5 / 6 7 8``, y up): (a) a blocked orthogonal neighbour excludes
    its two flanking diagonals (= the no-cut rule); (b) a free orthogonal
    neighbour whose two flanking diagonals are blocked is excluded (narrow
    passage); (c) Table 2: 2 if {1,5} or {4,3} are blocked, 5 if {2,8} or {3,7},
    7 if {5,6} or {8,4}, 4 if {7,1} or {6,2}.

    The heuristic defaults to octile (the paper uses manhattan, which is a
    parameter too). The result is the shortest path of the pruned graph with
    octile (it is not the grid's shortest path: ``optimal = False``).

    Start or goal inside a one-cell gap: with ``endpoints="strict"`` (default) the
    rules apply to every edge, such a query returns ``NO_PATH`` and
    ``info["reason"]`` says which end is locked in; ``endpoints="relaxed"`` judges
    the first and the last edge by rule (a) only, so a vessel may leave a berth
    in a narrow slip.

    Examples
    --------
    >>> import numpy as np
    >>> occ = np.zeros((5, 5), dtype=bool); occ[2, :] = True; occ[2, 2] = False
    >>> ImprovedAStar(ImprovedAStar.Params()).plan(occ, (2, 0), (2, 4)).status.value
    'no_path'
    >>> AStar(AStar.Params()).plan(occ, (2, 0), (2, 4)).status.value  # through the gap
    'found'
    """

    def _setup(self) -> dict[str, Any]:
        relaxed = self.params.endpoints == "relaxed"
        return {
            "rule": _rules.IMPROVED,
            "heuristic": self.params.heuristic,
            "start_rule": _rules.NO_CUT if relaxed else None,
            "goal_rule": _rules.NO_CUT if relaxed else None,
        }

    def _explain(self, grid: GridMap, start: tuple, goal: tuple) -> dict[str, Any]:
        relaxed = self.params.endpoints == "relaxed"
        out_rule = _rules.NO_CUT if relaxed else _rules.IMPROVED
        if not _TABLES[out_rule][_blocked_mask(grid, start)]:
            return {"reason": f"start {start} has no successor allowed by {_RULES_NAME[relaxed]}"}
        if not _enters(grid, goal, relaxed):
            return {
                "reason": f"no neighbour of goal {goal} may enter it under {_RULES_NAME[relaxed]}"
            }
        return {"reason": "start and goal are not connected under rules (a)-(c)"}


_RULES_NAME = {False: "rules (a)-(c) (endpoints='relaxed' judges it by (a))", True: "rule (a)"}


def _blocked_mask(grid: GridMap, cell: tuple[int, int]) -> int:
    mask = 0
    for k in range(8):
        if not grid.is_free((cell[0] + int(_rules.DX[k]), cell[1] + int(_rules.DY[k]))):
            mask |= 1 << k
    return mask


def _enters(grid: GridMap, goal: tuple[int, int], relaxed: bool) -> bool:
    """Whether some free neighbour Q of ``goal`` may take the edge Q -> goal."""
    for k in range(8):
        q = (goal[0] + int(_rules.DX[k]), goal[1] + int(_rules.DY[k]))
        if not grid.is_free(q):
            continue
        back = 7 - k  # the direction from q to goal is the opposite one
        mask = _blocked_mask(grid, q)
        allowed = _TABLES[_rules.IMPROVED][mask] | (_TABLES[_rules.NO_CUT][mask] if relaxed else 0)
        if allowed >> back & 1:
            return True
    return False
