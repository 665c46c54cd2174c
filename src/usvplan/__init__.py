"""usvplan: path planning for unmanned surface vehicles.

The hybrid planner of "Hybrid Path Planning Method for USV Based on Improved
A-Star and DWA" (safe A* search, node optimisation, adaptive Bezier smoothing,
DWA with moving obstacles), its baselines, and real map formats.

The top-level functions are imported lazily so that ``import usvplan`` is cheap:
``plan``, ``load_map``, ``save_map``, ``simulate``.
"""

from __future__ import annotations

import importlib

TYPE_CHECKING = False  # typing costs 10-40 ms: the CLI's Ctrl-C handler waits for it
if TYPE_CHECKING:
    from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "GridMap": "usvplan.maps.grid",
    "plan": "usvplan.planning.api",
    "load_map": "usvplan.maps.io",
    "save_map": "usvplan.maps.io",
    "simulate": "usvplan.sim.api",
}

__all__ = ["GridMap", "__version__", "load_map", "plan", "save_map", "simulate"]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'usvplan' has no attribute {name!r}")
