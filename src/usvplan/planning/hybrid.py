"""The paper's hybrid global planner: improved A*, then node optimisation, then smoothing.

Three registered stages of one pipeline (SPEC sections 3-6):

=====================================  ===========================================
planner                                stages
=====================================  ===========================================
``improved_astar+prune``               improvement 1 + 2 (polyline, any-angle)
``improved_astar+prune+bezier_paper``  + the paper's grouped Bezier (improvement 3)
``hybrid``                             + our G2 smoother by default (``smoothing``)
=====================================  ===========================================

The result's ``path`` is the dense curve sampled every ``sample_step`` (the
pruned polyline's nodes when ``smoothing="none"``), ``length`` its polyline
length (the conformance contract: length of ``path``; the exact arc length of
the analytic curve is ``info["arc_length"]``; they differ by the chord error,
about 1e-5 relative at the default spacing), ``turning_points`` those of the
pruned polyline (as the paper counts, SPEC section 6), ``cells`` improved A*'s
cells. ``info`` holds each stage: ``raw_path`` (improved A*'s polyline [m]),
``pruned`` (the optimised nodes [m]), ``curve`` (the
:class:`~usvplan.smoothing.curve.PiecewiseBezier`), ``max_curvature`` [1/m],
``clearance`` [m] (exact for polylines, minimum over the dense samples for
curves), ``clearance_certified`` (every piece proven to keep ``robot_radius +
margin``: exact for segments, sphere tracing for curves), ``continuity``
(C0/G1/G2), ``smoother`` (its diagnostics) and ``stage_times_s``.

The pipeline is a composition of registered parts, as OMPL's SimpleSetup
composes a planner with a PathSimplifier: ``search`` names a grid planner of
:data:`~usvplan.planning.registry.PLANNERS` (improved A* by default), ``pruner``
and ``smoothing`` name smoothers of :data:`~usvplan.smoothing.registry.SMOOTHERS`
(``prune``; ``g2`` or ``bezier_paper``, ``paper`` being the older name of the
latter) or ``none``; a pruner prunes a grid path's cells (``prune_cells``), a
planner's points otherwise (``smooth``). Each part gets the hybrid's shared parameters that its own
``Params`` declares (``robot_radius``, ``margin``, ``r_min``, ``sample_step``,
``safe_radius``, ``heuristic``, ``endpoints``).

Units: ``safe_radius``, ``robot_radius``, ``margin``, ``r_min`` and
``sample_step`` are metres; the paper's values (0.4 and 0.1 cells) are the
defaults on its 1 m grids.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

from usvplan.errors import ParameterError
from usvplan.metrics import polyline_clearance, polyline_length, turning_points
from usvplan.params import Params, param
from usvplan.planning._paths import failed_result
from usvplan.planning._planner import GridPlanner, Query
from usvplan.planning.base import PlanResult, PlanStatus
from usvplan.planning.registry import PLANNERS
from usvplan.smoothing.curve import PiecewiseBezier
from usvplan.smoothing.registry import SMOOTHERS

__all__ = ["Hybrid", "HybridPaper", "HybridParams", "ImprovedAStarPrune"]

_SMOOTHING = ("g2", "bezier_paper", "paper", "none")
_OLD_NAMES = {"paper": "bezier_paper"}  # smoothing names before they were the registry's
_now = time.perf_counter  # the stages' clock (a test replaces it)


@dataclasses.dataclass(frozen=True)
class HybridParams(Params):
    """Parameters of the hybrid global pipeline."""

    smoothing: str = param(
        "g2", choices=_SMOOTHING, doc="smoother: g2 (ours), bezier_paper (= paper, Eq. 10-12), none"
    )
    search: str = param("improved_astar", doc="grid planner of PLANNERS whose cells are pruned")
    pruner: str = param("prune", choices=("prune", "none"), doc="node optimisation (SMOOTHERS)")
    heuristic: str = param(
        "octile",
        choices=("octile", "euclidean", "chebyshev", "manhattan"),
        doc="improved A* heuristic (the paper uses manhattan, not optimal on an 8-grid)",
    )
    endpoints: str = param(
        "strict", choices=("strict", "relaxed"), doc="improved A* rules at start and goal"
    )
    safe_radius: float = param(
        0.4, unit="m", low=0.0, doc="node optimisation clearance (paper: 0.4 cells)"
    )
    robot_radius: float = param(0.1, unit="m", low=0.0, doc="USV radius (paper: 0.1 cells)")
    margin: float = param(0.2, unit="m", low=0.0, doc="clearance beyond the radius the curve keeps")
    r_min: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="minimum turning radius (g2 only)"
    )
    sample_step: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="curve sample spacing (None: 0.1 cells)"
    )


@dataclasses.dataclass(frozen=True)
class PruneOnlyParams(HybridParams):
    """Parameters of ``improved_astar+prune`` (``smoothing`` fixed to none)."""

    smoothing: str = param("none", choices=("none",), doc="no smoothing (stage 2 of 3)")


@dataclasses.dataclass(frozen=True)
class PaperParams(HybridParams):
    """Parameters of ``improved_astar+prune+bezier_paper`` (``smoothing`` = paper)."""

    smoothing: str = param("paper", choices=("paper",), doc="the paper's Bezier (stage 3)")


class Hybrid(GridPlanner, name="hybrid", params=HybridParams, optimal=False, any_angle=True):
    """The hybrid global planner ``hybrid`` (improved A* -> prune -> G2 by default).

    Examples
    --------
    >>> import numpy as np
    >>> occ = np.zeros((8, 8), dtype=bool); occ[2:6, 3:5] = True
    >>> r = Hybrid(HybridParams()).plan(occ, (0, 0), (7, 7))
    >>> r.status.value, r.turning_points, r.info["continuity"]
    ('found', 1, 'G2')
    >>> bool(r.info["clearance"] >= 0.3), bool(r.length < r.info["raw_length"])
    (True, True)
    """

    def __init__(self, params: HybridParams | None = None) -> None:
        self.params = params or self.Params()
        p = self.params
        shared = dataclasses.asdict(p)
        if p.search.startswith(("hybrid", "improved_astar+")):
            raise ParameterError(f"search: a grid planner, not a pipeline, got {p.search!r}")
        self._search = _part(PLANNERS, p.search, shared, "search")
        self._pruner = None if p.pruner == "none" else _part(SMOOTHERS, p.pruner, shared, "pruner")
        name = _OLD_NAMES.get(p.smoothing, p.smoothing)
        self._smoother = None if name == "none" else _part(SMOOTHERS, name, shared, "smoothing")

    def _clock(self) -> float:
        return _now()

    def _plan(self, query: Query) -> PlanResult:
        """Plan from cell ``start`` to cell ``goal`` (``(x, y)``, y up); see the module doc.

        ``budget`` limits the improved A* search. Its ``max_seconds`` counts for
        the whole query: when the search and the node optimisation have used it
        up, smoothing does not start and the result is ``BUDGET_SPENT``, with the
        stages done in ``info`` (``raw_path``, ``pruned``: a drivable polyline for a
        caller in a hurry). A stage that has started runs to its end (smoothing is
        linear in the path's size: ~30 ms for 190 nodes on a 1024 x 1024 map).
        """
        grid, s, t, budget, started = query
        raw = self._search.plan(grid, s, t, budget=budget)
        t_search = _now()
        if raw.status is not PlanStatus.FOUND:
            return dataclasses.replace(
                raw,
                planner=self.name,
                planning_time_s=_now() - started,
                info={**raw.info, "stage": "improved_astar"},
            )
        if self._pruner is None:
            pruned = raw.path
        elif raw.cells is not None:  # a grid path: the pruner's exact cell test, no curve
            pruned = grid.cell_to_world(self._pruner.prune_cells(raw.cells, grid))
        else:
            pruned = self._pruner.smooth(raw.path, grid).points
        t_prune = _now()
        info: dict[str, Any] = {
            "raw_path": raw.path,
            "raw_length": raw.length,
            "raw_turning_points": raw.turning_points,
            "pruned": pruned,
            "pruned_length": polyline_length(pruned),
        }
        if budget is not None and budget.max_seconds is not None:
            if t_prune - started >= budget.max_seconds:
                info["stage"] = "smoothing"
                spent = failed_result(self.name, PlanStatus.BUDGET_SPENT, raw.expansions, 0.0, info)
                return dataclasses.replace(spent, planning_time_s=_now() - started)
        need = self.params.robot_radius + self.params.margin
        if self._smoother is None:
            path = pruned
            curve = PiecewiseBezier.from_polyline(pruned)
            clearance = polyline_clearance(pruned, grid)
            certified = clearance >= need
            info["smoother"] = {}
        else:
            smoothed = self._smoother.smooth(pruned, grid)
            path, curve = smoothed.points, smoothed.curve
            # the start's clearance bounds the minimum: cap the scan there (fast in open water)
            cap = float(grid.clearance(path[0]))
            clearance = float(grid.clearance(path, cap=cap).min())
            certified = bool(smoothed.info["clearance_certified"])
            info["smoother"] = {k: v for k, v in smoothed.info.items() if k != "groups"}
        t_smooth = _now()
        info.update(
            curve=curve,
            arc_length=curve.length(),
            max_curvature=curve.max_curvature(),
            continuity=curve.continuity(),
            clearance=clearance,
            clearance_certified=certified,
            stage_times_s={
                "improved_astar": t_search - started,
                "prune": t_prune - t_search,
                "smooth": t_smooth - t_prune,
            },
        )
        return PlanResult(
            status=PlanStatus.FOUND,
            planner=self.name,
            path=path,
            cells=raw.cells,
            length=polyline_length(path),
            turning_points=turning_points(pruned),
            expansions=raw.expansions,
            planning_time_s=_now() - started,
            info=info,
        )


def _part(registry: Any, name: str, shared: dict[str, Any], where: str) -> Any:
    """``registry.make(name)`` with the shared parameters its ``Params`` declares."""
    fields = {f.name for f in dataclasses.fields(registry.get(name).Params)}
    return registry.make({"type": name, **{k: v for k, v in shared.items() if k in fields}}, where)


class ImprovedAStarPrune(Hybrid, name="improved_astar+prune", params=PruneOnlyParams):
    """Stages 1-2: improved A* then node optimisation (a polyline)."""


class HybridPaper(Hybrid, name="improved_astar+prune+bezier_paper", params=PaperParams):
    """Stages 1-3 as in the paper: improved A*, node optimisation, grouped Bezier."""
