"""The map's numba kernels that other packages call inside their own kernels.

The public face of :mod:`usvplan.maps._distance`: a controller's rollout or a
smoother's check reads a map's distance through these (in cells, on the row tables
of :attr:`GridMap.kernel_view <usvplan.maps.grid.GridMap.kernel_view>`), so the
private module can change without other packages noticing.

>>> import numpy as np
>>> from usvplan.maps.grid import GridMap
>>> occ = np.zeros((9, 9), bool)
>>> occ[:, 4] = True  # column 4 covers x in [4, 5) (cells outside the map count too)
>>> v = GridMap(occ).kernel_view
>>> float(clearance_at(v.left, v.right, 3.0, 4.5, 10.0))
1.0
"""

from __future__ import annotations

from usvplan.maps._distance import clearance_at

__all__ = ["clearance_at"]
