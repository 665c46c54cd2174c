"""Global planners on occupancy grids, chosen by name from :data:`PLANNERS`."""

from usvplan.planning.base import Budget, Planner, PlanResult, PlanStatus, check_query
from usvplan.planning.registry import PLANNERS

__all__ = ["PLANNERS", "Budget", "PlanResult", "PlanStatus", "Planner", "check_query"]
