"""Predictors: where the movers of an :class:`~usvplan.snapshot.ObstacleSnapshot` will be.

``PREDICTORS`` (:mod:`~usvplan.prediction.predictors`) builds them by name or spec;
controllers ask one for the movers' positions over their horizon, and ``sim`` uses one
for the timed planner's predicted futures. The tracker's predictions with covariance
are in :mod:`usvplan.tracking.prediction`.
"""

from usvplan.prediction.predictors import PREDICTORS, Predictor

__all__ = ["PREDICTORS", "Predictor"]
