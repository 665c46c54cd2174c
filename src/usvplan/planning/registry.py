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
    },
)
