"""Motion models of the moving obstacles: a Protocol, a Params dataclass each, a registry.

A scenario's obstacle item ``{radius: 0.3, waypoints: [[0, 0], [5, 0]], speed: 1}``
picks the model whose name is one of its keys (:data:`MOTION_MODELS`); the model
validates the item into its ``Params`` (:meth:`MotionModel.parse`, errors name the
key path) and builds the :class:`~usvplan.sim.obstacles.MovingObstacle`. A new
model is one class of this shape plus one registry line (its name is its YAML key).

Examples
--------
>>> model = MOTION_MODELS.get("velocity")
>>> p = model.parse({"velocity": [1, 0], "start": [0, 2]}, "obstacles[0]")
>>> model(p).obstacle(radius=0.5).position(3.0).tolist()
[3.0, 2.0]
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, ClassVar, Protocol

import numpy as np

from usvplan.errors import ScenarioError
from usvplan.limits import MAX_COORDINATE, MAX_SPEED, MAX_TIME
from usvplan.params import Params, param
from usvplan.registry import Registry
from usvplan.sim._checks import is_number, numbers, points, positive, shown, speeds_within_limit
from usvplan.sim.obstacles import MovingObstacle

__all__ = ["MOTION_MODELS", "ConstantVelocity", "MotionModel", "SampledTrajectory", "Waypoints"]


class MotionModel(Protocol):
    """How one moving obstacle moves (built from its scenario item)."""

    name: ClassVar[str]
    Params: ClassVar[type]
    keys: ClassVar[frozenset[str]]  # the item's keys besides radius and name
    # a valid item (without radius): the docs' example and what the conformance suite
    # (tests/sim/test_motion_contract.py) runs every registered model on
    example: ClassVar[dict[str, Any]]

    def __init__(self, params: Any) -> None: ...

    @classmethod
    def parse(cls, item: Mapping[str, Any], where: str) -> Any:
        """Validate a scenario item into ``Params`` (errors start with ``where.key``)."""

    def obstacle(self, radius: float) -> MovingObstacle:
        """The moving disc of ``radius`` [m] following this motion."""


def _start_time(item: Mapping[str, Any], where: str) -> float:
    start_time = item.get("start_time", 0.0)
    if not is_number(start_time) or not 0 <= start_time <= MAX_TIME:
        raise ScenarioError(
            f"{where}.start_time: must be a number in [0, {MAX_TIME:g}] [s], "
            f"got {shown(start_time)}"
        )
    return float(start_time)


def _loop(item: Mapping[str, Any], where: str) -> bool:
    loop = item.get("loop", False)
    if not isinstance(loop, bool):
        raise ScenarioError(f"{where}.loop: expected true or false, got {shown(loop)}")
    return loop


class _Model:
    """Shared constructor of the models."""

    def __init__(self, params: Any) -> None:
        self.params = params


@dataclasses.dataclass(frozen=True)
class ConstantVelocityParams(Params):
    """``velocity: [vx, vy]`` from ``start: [x, y]`` at ``start_time``, forever."""

    velocity: tuple[float, float] = param((0.0, 0.0), unit="m/s", doc="constant velocity")
    start: tuple[float, float] = param((0.0, 0.0), unit="m", doc="position at start_time")
    start_time: float = param(0.0, unit="s", low=0.0, doc="waits at start until then")


class ConstantVelocity(_Model):
    """Model ``velocity``: a straight line at constant velocity."""

    name: ClassVar[str] = "velocity"
    Params: ClassVar[type] = ConstantVelocityParams
    keys: ClassVar[frozenset[str]] = frozenset({"velocity", "start", "start_time"})
    example: ClassVar[dict[str, Any]] = {"velocity": [0.5, -0.2], "start": [1.0, 8.0]}

    @classmethod
    def parse(cls, item: Mapping[str, Any], where: str) -> ConstantVelocityParams:
        if "start" not in item:
            raise ScenarioError(f"{where}.start: missing (a velocity obstacle needs it)")
        return ConstantVelocityParams(
            velocity=numbers(item["velocity"], f"{where}.velocity", 2, MAX_SPEED, "m/s"),
            start=numbers(item["start"], f"{where}.start", 2, MAX_COORDINATE),
            start_time=_start_time(item, where),
        )

    def obstacle(self, radius: float) -> MovingObstacle:
        p = self.params
        return MovingObstacle.constant_velocity(
            p.start, p.velocity, radius=radius, start_time=p.start_time
        )


@dataclasses.dataclass(frozen=True)
class WaypointsParams(Params):
    """Along ``waypoints`` at ``speed`` from ``start_time``; ``loop`` returns to the first."""

    waypoints: tuple[tuple[float, float], ...] = param((), unit="m", doc="the polyline")
    speed: float = param(1.0, unit="m/s", low=0.0, low_open=True, doc="speed along it")
    loop: bool = param(False, doc="return to the first waypoint and repeat")
    start_time: float = param(0.0, unit="s", low=0.0, doc="waits at the first one until then")


class Waypoints(_Model):
    """Model ``waypoints``: along a polyline at constant speed (stops at the end or loops)."""

    name: ClassVar[str] = "waypoints"
    Params: ClassVar[type] = WaypointsParams
    keys: ClassVar[frozenset[str]] = frozenset({"waypoints", "speed", "loop", "start_time"})
    example: ClassVar[dict[str, Any]] = {
        "waypoints": [[1.0, 1.0], [8.0, 1.0], [8.0, 6.0]],
        "speed": 0.8,
        "loop": True,
        "start_time": 2.0,
    }

    @classmethod
    def parse(cls, item: Mapping[str, Any], where: str) -> WaypointsParams:
        start_time, loop = _start_time(item, where), _loop(item, where)
        if "speed" not in item:
            raise ScenarioError(f"{where}.speed: missing (waypoints need a speed)")
        speed = positive(item, "speed", where, "m/s", MAX_SPEED)
        pts = points(item["waypoints"], f"{where}.waypoints", 2, 1)
        return WaypointsParams(
            waypoints=tuple(map(tuple, pts)), speed=speed, loop=loop, start_time=start_time
        )

    def obstacle(self, radius: float) -> MovingObstacle:
        p = self.params
        return MovingObstacle.along_waypoints(
            np.array(p.waypoints),
            speed=p.speed,
            radius=radius,
            loop=p.loop,
            start_time=p.start_time,
        )


@dataclasses.dataclass(frozen=True)
class SampledTrajectoryParams(Params):
    """``trajectory: [[t, x, y], ...]`` (absolute times, strictly increasing), linear between."""

    trajectory: tuple[tuple[float, float, float], ...] = param(
        (), unit="s, m, m", doc="the samples"
    )
    loop: bool = param(False, doc="wrap the time with period t_last - t_first")


class SampledTrajectory(_Model):
    """Model ``trajectory``: through timed samples (e.g. a recorded AIS track)."""

    name: ClassVar[str] = "trajectory"
    Params: ClassVar[type] = SampledTrajectoryParams
    keys: ClassVar[frozenset[str]] = frozenset({"trajectory", "loop"})
    example: ClassVar[dict[str, Any]] = {
        "trajectory": [[0.0, 2.0, 2.0], [4.0, 4.0, 3.0], [9.0, 7.0, 7.0]],
        "loop": False,
    }

    @classmethod
    def parse(cls, item: Mapping[str, Any], where: str) -> SampledTrajectoryParams:
        loop = _loop(item, where)
        samples = points(item["trajectory"], f"{where}.trajectory", 3, 1)
        if np.any(np.diff(samples[:, 0]) <= 0):
            raise ScenarioError(f"{where}.trajectory: times must be strictly increasing")
        speeds_within_limit(samples, f"{where}.trajectory")
        return SampledTrajectoryParams(trajectory=tuple(map(tuple, samples)), loop=loop)

    def obstacle(self, radius: float) -> MovingObstacle:
        p = self.params
        return MovingObstacle.from_samples(np.array(p.trajectory), radius=radius, loop=p.loop)


MOTION_MODELS = Registry(
    "motion model",
    {
        # name (= the obstacle item's key): "module:Class" — kept sorted
        "trajectory": "usvplan.sim.motion:SampledTrajectory",
        "velocity": "usvplan.sim.motion:ConstantVelocity",
        "waypoints": "usvplan.sim.motion:Waypoints",
    },
)
