"""The registry of planners: ``{"type": "theta_star", ...}`` -> a planner.

Add a planner with one line here; the conformance suite
(``tests/planning/test_conformance.py``) then runs it automatically.
"""

from __future__ import annotations

from usvplan.registry import Registry

__all__ = ["PLANNERS"]

PLANNERS = Registry(
    "planner",
    {
        # name: "module:Class" — kept sorted
        "astar": "usvplan.planning.astar:AStar",
        "dijkstra": "usvplan.planning.astar:Dijkstra",
        "hybrid": "usvplan.planning.hybrid:Hybrid",
        "improved_astar": "usvplan.planning.astar:ImprovedAStar",
        "improved_astar+prune": "usvplan.planning.hybrid:ImprovedAStarPrune",
        "improved_astar+prune+bezier_paper": "usvplan.planning.hybrid:HybridPaper",
        "jps": "usvplan.planning.jps:JPS",
        "rrt": "usvplan.planning.rrt:RRT",
        "sipp": "usvplan.planning.sipp:SIPP",
        "theta_star": "usvplan.planning.theta_star:ThetaStar",
        "weighted_astar": "usvplan.planning.astar:WeightedAStar",
    },
)
