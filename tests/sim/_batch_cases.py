"""Small open-water scenarios the batch tests share (a few tenths of a second each)."""

from __future__ import annotations


def open_water(goal_x: float, cells: int = 8, time_limit: float = 40, **extra) -> dict:
    """A 3-row open map, start (0.5, 1.5) heading east, goal ``(goal_x, 1.5)``, A*."""
    return {
        "map": {"rows": ["." * cells] * 3},
        "start": [0.5, 1.5, 0],
        "goal": [goal_x, 1.5],
        "planner": "astar",
        "vehicle": {"v_max": 0.5},
        "time_limit": time_limit,
        "control_dt": 0.2,
        **extra,
    }
