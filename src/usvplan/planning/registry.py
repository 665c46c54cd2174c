"""The registry of planners: ``{"type": "theta_star", ...}`` -> a planner.

Add a planner with one line here; the conformance suite
(``tests/planning/test_conformance.py``) then runs it automatically.

A hybrid pipeline may also be given as its list of stages, a grid search then the
smoothing stages of :data:`~usvplan.smoothing.registry.SMOOTHERS` in order:
``["improved_astar", "prune", "bezier_paper"]`` is ``{type: hybrid, search:
improved_astar, pruner: prune, smoothing: bezier_paper}`` (:func:`pipeline_spec`). The
older names joined with ``+`` (``improved_astar+prune``) stay accepted.

>>> PLANNERS.make(["improved_astar", "prune"]).params.smoothing
'none'
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

from usvplan.errors import ParameterError
from usvplan.registry import Registry, spec_params, spec_type

__all__ = ["PLANNERS", "pipeline_spec"]


def pipeline_spec(spec: Any, where: str = "planner") -> Any:
    """``spec`` itself, or a list of stages as the hybrid planner's mapping.

    A stage is a name or ``{type: name, **params}``; its parameters must be ones the
    stage declares and the hybrid pipeline carries (:class:`~usvplan.planning.hybrid.
    HybridParams`), and two stages may not set one differently.

    >>> pipeline_spec(["theta_star", "prune", "g2"])
    {'type': 'hybrid', 'search': 'theta_star', 'pruner': 'prune', 'smoothing': 'g2'}
    >>> spec = pipeline_spec(["improved_astar", {"type": "prune", "safe_radius": 0.6}, "g2"])
    >>> spec["pruner"], spec["safe_radius"]
    ('prune', 0.6)
    >>> pipeline_spec(["astar", "g2", "prune"])
    Traceback (most recent call last):
    ...
    usvplan.errors.ParameterError: planner[2]: 'prune' must come before the smoother
    """
    if isinstance(spec, str | Mapping) or not isinstance(spec, Sequence):
        return spec
    from usvplan.smoothing.registry import SMOOTHERS

    stages = list(spec)
    names = [spec_type(s) for s in stages]
    if not stages or not all(isinstance(n, str) for n in names):
        raise ParameterError(
            f"{where}: a pipeline is a list of stages (names or specs), got {spec!r}"
        )
    out: dict[str, Any] = {
        "type": "hybrid",
        "search": names[0],
        "pruner": "none",
        "smoothing": "none",
    }
    for i, stage in enumerate(names[1:], start=1):
        if stage not in SMOOTHERS:
            known = ", ".join(SMOOTHERS.names())
            raise ParameterError(f"{where}[{i}]: unknown stage {stage!r} (known: {known})")
        if stage == "prune":
            if out["pruner"] != "none" or out["smoothing"] != "none":
                raise ParameterError(f"{where}[{i}]: 'prune' must come before the smoother")
            out["pruner"] = "prune"
        elif out["smoothing"] != "none":
            raise ParameterError(f"{where}[{i}]: one smoother at most, got a second {stage!r}")
        else:
            out["smoothing"] = stage
    for i, stage in enumerate(stages):
        _merge_stage_params(out, stage, SMOOTHERS if i else PLANNERS, f"{where}[{i}]")
    return out


def _merge_stage_params(out: dict[str, Any], stage: Any, registry: Any, where: str) -> None:
    """Add a stage spec's parameters to the pipeline mapping ``out``."""
    given = spec_params(stage)
    if not given:
        return
    from usvplan.planning.hybrid import HybridParams

    carried = {f.name for f in dataclasses.fields(HybridParams)} - {"search", "pruner", "smoothing"}
    declared = {f.name for f in dataclasses.fields(registry.get(spec_type(stage)).Params)}
    for key, value in given.items():
        if key not in declared & carried:
            known = ", ".join(sorted(declared & carried)) or "none"
            raise ParameterError(f"{where}.{key}: not a parameter of this stage (known: {known})")
        if key in out and out[key] != value:
            raise ParameterError(f"{where}.{key}: set to {out[key]!r} by an earlier stage")
        out[key] = value


class _Planners(Registry):
    """The planner registry; a spec may also be a pipeline's list of stages."""

    def make(self, spec: Any, where: str | None = None, **overrides: Any) -> Any:
        return super().make(pipeline_spec(spec, where or "planner"), where, **overrides)


PLANNERS = _Planners(
    "planner",
    {
        # name: "module:Class" — kept sorted
        "astar": "usvplan.planning.astar:AStar",
        "dijkstra": "usvplan.planning.astar:Dijkstra",
        "hybrid": "usvplan.planning.hybrid:Hybrid",
        "improved_astar": "usvplan.planning.astar:ImprovedAStar",
        # the stages joined with "+": older names of ["improved_astar", "prune", ...]
        "improved_astar+prune": "usvplan.planning.hybrid:ImprovedAStarPrune",
        "improved_astar+prune+bezier_paper": "usvplan.planning.hybrid:HybridPaper",
        "jps": "usvplan.planning.jps:JPS",
        "rrt": "usvplan.planning.rrt:RRT",
        "sipp": "usvplan.planning.sipp:SIPP",
        "theta_star": "usvplan.planning.theta_star:ThetaStar",
        "weighted_astar": "usvplan.planning.astar:WeightedAStar",
    },
)
