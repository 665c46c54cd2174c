"""What the world generators share: the small vessel, difficulty classes, the ends."""

from __future__ import annotations

import bisect
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["SMALL_VESSEL_TASK", "grade", "scenario_of"]

SMALL_VESSEL_TASK: dict[str, Any] = {
    "goal_tolerance": 1.0,
    "time_limit": 100.0,
    "vehicle": {
        "robot_radius": 0.2,
        "v_max": 0.5,
        "max_yaw_rate_deg": 90.0,
        "max_yaw_accel_deg": 360.0,  # full yaw rate in 0.25 s: turns on the spot
    },
}
"""The vessel and task of the clutter worlds and the arenas: a hull of 0.2 m radius at
0.5 m/s that must arrive within 1 m of the goal in 100 s."""


def grade(value: float, bounds: Sequence[float], classes: Sequence[str]) -> str:
    """The class of ``value``: ``classes[i]`` for ``bounds[i-1] <= value < bounds[i]``.

    ``classes`` has one more entry than the increasing ``bounds``.

    >>> [grade(v, (12.0, 22.0), ("easy", "medium", "hard")) for v in (3.0, 12.0, 30.0)]
    ['easy', 'medium', 'hard']
    """
    return classes[bisect.bisect_right(bounds, value)]


def scenario_of(
    task: Mapping[str, Any], start: np.ndarray, goal: np.ndarray, **keys: Any
) -> dict[str, Any]:
    """A world's scenario: ``task``'s keys, ``start`` ``(x, y)`` [m] at heading 0 and ``goal``.

    >>> scenario_of({"time_limit": 9.0}, np.array([1, 2]), np.array([3, 4]))
    {'time_limit': 9.0, 'start': [1.0, 2.0, 0.0], 'goal': [3.0, 4.0]}
    """
    ends = {
        "start": [float(start[0]), float(start[1]), 0.0],
        "goal": [float(goal[0]), float(goal[1])],
    }
    return {**task, **ends, **keys}
