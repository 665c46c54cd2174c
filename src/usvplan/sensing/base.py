"""What a sensor is given (the truth at one instant) and what it gives back (a report).

A sensor model turns the true movers at one control instant (:class:`Truth`) into a
:class:`Report` of what the vessel would measure then, or into ``None`` when it
takes no measurement at that instant. The simulator keeps the truth for judging
collisions; the controller only ever sees what a tracker makes of the reports
(:mod:`usvplan.tracking`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from usvplan.maps.grid import GridMap
from usvplan.params import Params
from usvplan.registry import Component

__all__ = ["Report", "Sensor", "Truth"]


@dataclasses.dataclass(frozen=True, eq=False)
class Truth:
    """The world at one instant as the sensor model knows it (never given to a controller).

    ``t`` [s]; the vessel's ``own`` position (2,) [m] and ``heading`` [rad]
    (counter-clockwise from east); the movers' ``positions`` and ``velocities``
    (n, 2) [m, m/s] and ``radii`` (n,) [m]; the true ``grid`` (the map that occludes).
    """

    t: float
    own: np.ndarray
    heading: float
    positions: np.ndarray
    velocities: np.ndarray
    radii: np.ndarray
    grid: GridMap | None = None


@dataclasses.dataclass(frozen=True, eq=False)
class Report:
    """One sensor scan at time ``t`` [s]: ``n`` measurements, in no meaningful order.

    ``values`` (n, d): positions ``[x, y]`` [m] (d = 2) or positions and velocities
    ``[x, y, vx, vy]`` [m, m/s] (d = 4); ``covariances`` (n, d, d) their measurement
    noise; ``ids`` (n,) the movers' identities (AIS's MMSI) or ``None`` when the
    sensor gives none (a radar, a lidar: a tracker must associate them).
    """

    t: float
    values: np.ndarray
    covariances: np.ndarray
    ids: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.values.shape[0])

    @property
    def dim(self) -> int:
        """Values per measurement: 2 (position) or 4 (position and velocity)."""
        return int(self.values.shape[1])


class Sensor(Component):
    """Base class of the sensor models: :meth:`reset` per run, :meth:`scan` per step."""

    def __init__(self, params: Params | None = None) -> None:
        super().__init__(params)
        self.rng = np.random.default_rng(0)

    def reset(self, rng: np.random.Generator) -> None:
        """Start a run; every random draw of the sensor comes from ``rng``."""
        self.rng = rng

    def scan(self, truth: Truth) -> Report | None:
        """The report of a measurement at ``truth.t``, or None when none is taken."""
        raise NotImplementedError

    def revisit(self) -> float:
        """Longest time [s] between two reports of a mover the sensor keeps seeing."""
        return math.inf
