"""The registry of smoothers: ``{"type": "g2", ...}`` -> a smoother.

>>> sorted(SMOOTHERS.names())
['bezier_paper', 'g2', 'prune']
"""

from __future__ import annotations

from usvplan.registry import Registry

__all__ = ["SMOOTHERS"]

SMOOTHERS = Registry(
    "smoother",
    {
        "bezier_paper": "usvplan.smoothing.bezier_paper:BezierPaper",
        "g2": "usvplan.smoothing.g2:G2Smoother",
        "prune": "usvplan.smoothing.prune:Prune",
    },
)
