"""Multi-target tracking of the movers from sensor reports (docs/sensing.md).

:mod:`~usvplan.tracking.filters` (vectorised Kalman filters: constant velocity,
coordinated turn, their IMM), :mod:`~usvplan.tracking.tracker` (association, birth,
confirmation, deletion), :mod:`~usvplan.tracking.prediction` (predicted means and
covariances) and :mod:`~usvplan.tracking.perception` (sensor + tracker in the
closed loop).
"""
