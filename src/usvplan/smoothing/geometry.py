"""Exact polyline-to-map distances for other packages: the public face of
``smoothing._geometry`` (read by :func:`usvplan.metrics.polyline_clearance`).

>>> import numpy as np
>>> occ = np.zeros((6, 6), bool)
>>> occ[0, :] = True  # row 0 covers y in [0, 1)
>>> float(polyline_clearance_cells(occ, np.array([[2.5, 2.0], [3.5, 2.0]]), 10.0))
1.0
"""

from __future__ import annotations

from usvplan.smoothing._geometry import polyline_clearance_cells

__all__ = ["polyline_clearance_cells"]
