"""Real coastlines for any place: a land/water grid from the GLOBE land mask.

The optional dependency ``global-land-mask`` (MIT; ``pip install usvplan[coast]``)
ships the GLOBE 30-arc-second (~1 km) land mask of the whole Earth. This module
samples it at the centres of a metric grid laid on a :class:`~usvplan.geo.LocalFrame`
whose reference is the box's west edge at its middle latitude (so east-west
distances are true at mid-box); the grid's origin is the box's south-west corner.
Lakes count as land and channels narrower than about 1 km close: fine for
open-water routing, not for harbour berths.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from usvplan.errors import ParameterError
from usvplan.geo import LocalFrame
from usvplan.maps.grid import GridMap

__all__ = ["MAX_CELLS", "coast_grid"]

MAX_CELLS = 25_000_000
"""Largest grid :func:`coast_grid` builds (beyond it, ask for a coarser resolution)."""


def coast_grid(bounds: Sequence[float], resolution: float) -> tuple[GridMap, LocalFrame]:
    """Land (blocked) / water (free) grid of a latitude-longitude box.

    Parameters
    ----------
    bounds : (south, west, north, east)
        The box [deg]; it must not cross the antimeridian.
    resolution : float
        Cell side [m].

    Returns
    -------
    grid : GridMap
        Its origin is the box's south-west corner in ``frame``; it spans the box's
        width at the middle latitude and its height along the western edge.
    frame : LocalFrame
        The projection between the grid's world frame and latitude/longitude.

    Raises
    ------
    ParameterError
        Bounds out of order or range, resolution not > 0, or more than
        :data:`MAX_CELLS` cells.
    """
    try:
        south, west, north, east = (float(v) for v in bounds)
    except (TypeError, ValueError):
        raise ParameterError(
            f"bounds: expected (south, west, north, east), got {bounds!r}"
        ) from None
    if not (-89.0 <= south < north <= 89.0 and -180.0 <= west < east <= 180.0):
        raise ParameterError(
            f"bounds: need -89 <= south < north <= 89 and -180 <= west < east <= 180 [deg], "
            f"got ({south}, {west}, {north}, {east})"
        )
    try:
        res = float(resolution)
    except (TypeError, ValueError):
        res = math.nan
    if not (math.isfinite(res) and res > 0):
        raise ParameterError(f"resolution: must be a finite number > 0 [m], got {resolution!r}")
    resolution = res
    frame = LocalFrame(0.5 * (south + north), west)
    x_east, _ = frame.to_local(np.array([frame.lat0]), np.array([east]))
    _, y_edges = frame.to_local(np.array([south, north]), np.array([west, west]))
    nx = max(1, round(float(x_east[0]) / resolution))
    ny = max(1, round(float(y_edges[1] - y_edges[0]) / resolution))
    if nx * ny > MAX_CELLS:
        raise ParameterError(
            f"resolution: {nx} x {ny} cells exceed {MAX_CELLS}; choose a coarser resolution"
        )
    from global_land_mask import globe  # ~1 GB once loaded: only when asked for

    origin = (0.0, float(y_edges[0]))
    gx, gy = np.meshgrid((np.arange(nx) + 0.5) * resolution, (np.arange(ny) + 0.5) * resolution)
    lat, lon = frame.to_geodetic(gx + origin[0], gy + origin[1])
    land = np.asarray(globe.is_land(lat, lon), dtype=bool)
    return GridMap(land, resolution=resolution, origin=origin), frame
