"""Ocean-route geodesics for other packages: the public face of ``planning._geodesic``.

:func:`clearance_bound` (a lower bound on a route's distance to land, read by
``usvplan ocean``), :func:`geodesic_length` and :func:`prune_geodesic`; pyproj and
shapely are imported only when they are called.
"""

from __future__ import annotations

from usvplan.planning._geodesic import clearance_bound, geodesic_length, prune_geodesic

__all__ = ["clearance_bound", "geodesic_length", "prune_geodesic"]
