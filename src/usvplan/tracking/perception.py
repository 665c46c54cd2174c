"""The vessel's perception in the closed loop: sensor, then tracker, then a snapshot.

The simulator calls :meth:`Perception.snapshot` once per control step instead of
reading the movers' true state; the true movers go to the sensor model only
(:class:`~usvplan.sensing.base.Truth`), and the simulator keeps judging collisions
against the truth. With ``sensing: perfect`` (the default) the snapshot is the
movers' true state as before, with the scenario's ``sensing_noise`` (so every older
result stays exactly as it was); any other sensor goes through the tracker.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from usvplan.errors import ParameterError, ScenarioError, UnknownComponent
from usvplan.params import from_mapping
from usvplan.sensing import SENSORS
from usvplan.sensing.base import Sensor, Truth
from usvplan.snapshot import ObstacleSnapshot
from usvplan.tracking.tracker import Tracker, TrackerParams

__all__ = ["Perception", "check_sensing", "make_perception"]


def _split(spec: Any) -> tuple[Any, Mapping[str, Any]]:
    """The sensor's spec and the tracker's mapping of a ``sensing`` key."""
    if isinstance(spec, Mapping):
        rest = {k: v for k, v in spec.items() if k != "tracker"}
        tracker = spec.get("tracker") or {}
        if not isinstance(tracker, Mapping):
            raise ParameterError(f"sensing.tracker: expected a mapping, got {tracker!r}")
        return rest, tracker
    return spec, {}


def check_sensing(spec: Any, sensing_noise: float = 0.0) -> tuple[Sensor, TrackerParams]:
    """Build a scenario's ``sensing`` key: a sensor model and the tracker's parameters.

    Raises
    ------
    ScenarioError
        An unknown sensor or parameter, a value out of range (the key is named), or
        a ``sensing_noise`` [m] (the noise of ``perfect`` sensing) with another sensor,
        which has a noise of its own.

    >>> sensor, tracker = check_sensing({"type": "detections", "tracker": {"model": "cv"}})
    >>> sensor.name, tracker.model
    ('detections', 'cv')
    >>> check_sensing({"type": "sonar"})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    usvplan.errors.ScenarioError: sensing.type: unknown sensor 'sonar' (known: ...)
    """
    try:
        sensor_spec, tracker_map = _split(spec)
        sensor = SENSORS.make(sensor_spec, where="sensing")
        tracker = from_mapping(TrackerParams, tracker_map, "sensing.tracker")
    except UnknownComponent as exc:
        raise ScenarioError(f"sensing.type: {exc}") from None
    except ParameterError as exc:
        raise ScenarioError(str(exc)) from None
    if sensor.name != "perfect" and sensing_noise > 0.0:
        raise ScenarioError(
            f"sensing_noise: only with sensing perfect; the {sensor.name} sensor has its own noise"
        )
    return sensor, tracker


class Perception:
    """What the controller is told of the movers, step by step (see the module docs).

    Parameters
    ----------
    sensor : Sensor
    tracker : Tracker or None
        None for ``perfect`` sensing (the true state, as before sensing was a part).
    obstacles : ObstacleSet
        The true movers (:class:`usvplan.sim.obstacles.ObstacleSet`).
    grid : GridMap or None
        The true map (occlusion).
    rng : numpy.random.Generator
        The run's generator (seeded from the scenario's ``seed``).
    noise : float
        ``sensing_noise`` [m] of ``perfect`` sensing.
    """

    def __init__(
        self,
        sensor: Sensor,
        tracker: Tracker | None,
        obstacles: Any,
        grid: Any,
        rng: np.random.Generator,
        noise: float = 0.0,
    ) -> None:
        self.sensor = sensor
        self.tracker = tracker
        self.obstacles = obstacles
        self.grid = grid
        self.rng = rng
        self.noise = float(noise)
        self.step_s: list[float] = []  # wall time of each sensor + tracker step [s]
        sensor.reset(rng)

    def snapshot(self, t: float, state: Any) -> ObstacleSnapshot:
        """The movers as the controller sees them at ``t`` [s] from the vessel's ``state``
        (x, y [m], psi [rad])."""
        if self.tracker is None:
            return self.obstacles.snapshot(t, self.rng, self.noise)
        wall = time.perf_counter()
        true = self.obstacles.snapshot(t)
        truth = Truth(
            float(t), np.array([state.x, state.y]), float(state.psi),
            true.positions, true.velocities, true.radii, self.grid,
        )  # fmt: skip
        self.tracker.step(t, self.sensor.scan(truth))
        snap = self.tracker.snapshot()
        self.step_s.append(time.perf_counter() - wall)
        return snap


def make_perception(scenario: Any, obstacles: Any, rng: np.random.Generator) -> Perception:
    """The perception of a scenario's run: its ``sensing`` key (default ``perfect``)."""
    sensor, params = check_sensing(getattr(scenario, "sensing_spec", "perfect"))
    settings = scenario.settings
    if sensor.name == "perfect":
        return Perception(sensor, None, obstacles, scenario.grid, rng, settings.sensing_noise)
    radius = float(obstacles.radii.max()) if len(obstacles) else 0.5
    tracker = Tracker(params, radius, sensor.revisit())
    return Perception(sensor, tracker, obstacles, scenario.grid, rng)
