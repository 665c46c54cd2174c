"""Path post-processing: node optimisation (prune) and Bezier smoothing.

Smoothers are chosen by name from :data:`SMOOTHERS` (``prune``, ``bezier_paper``,
``g2``); each ``smooth(polyline, grid)`` returns a :class:`SmoothResult`.
"""

from usvplan.smoothing.base import Smoother, SmoothResult
from usvplan.smoothing.curve import PiecewiseBezier
from usvplan.smoothing.registry import SMOOTHERS

__all__ = ["SMOOTHERS", "PiecewiseBezier", "SmoothResult", "Smoother"]
