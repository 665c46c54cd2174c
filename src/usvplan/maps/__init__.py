"""Occupancy grids and the map formats usvplan reads and writes."""

from usvplan.maps.grid import GridMap, as_gridmap

__all__ = ["GridMap", "as_gridmap"]
