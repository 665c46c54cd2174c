"""Real vessel traffic (AIS) as moving obstacles."""

from usvplan.geo import LocalFrame
from usvplan.traffic.ais import VesselTrack, read_marinecadastre, tracks_to_obstacles

__all__ = ["LocalFrame", "VesselTrack", "read_marinecadastre", "tracks_to_obstacles"]
