"""Scenario files: one YAML (or dict) describing a closed-loop run, validated once.

Top-level keys (units SI; degrees only where the key says ``_deg``; reference with
ranges and defaults in ``docs/simulation.md``):

``map`` (required)
    Anything :func:`usvplan.maps.io.map_from_spec` accepts (a path relative to the
    YAML file, ``{file:, resolution:, origin:}``, inline ``{rows: [...]}``); from
    Python also a :class:`~usvplan.maps.grid.GridMap` or a boolean array.
``start: [x, y, heading_deg]``, ``goal: [x, y]`` (required)
    World coordinates [m]; heading counter-clockwise from east [deg].
``goal_tolerance``, ``time_limit``, ``physics_dt``, ``control_dt``,
``inflation_margin``, ``seed``, ``sensing_noise``, ``max_replans``,
``stamp_obstacles``, ``current: [cx, cy]``
    See :class:`SimSettings`.
``vehicle``
    :class:`VehicleSpec` (yaw limits in degrees, converted here).
``planner``
    A name or ``{type: name, ...}`` of :data:`usvplan.planning.registry.PLANNERS`.
``dwa``
    :class:`usvplan.control.dwa.DWAParams` (its ``goal_tolerance`` comes from the top level).
``obstacles``
    A list of moving discs, each with ``radius`` and exactly one of
    ``velocity: [vx, vy]`` + ``start: [x, y]``; ``waypoints: [[x, y], ...]`` + ``speed``
    (+ ``loop``); ``trajectory: [[t, x, y], ...]`` (+ ``loop``). ``start_time`` [s]
    delays the first two; ``name`` is free text.

Every unknown key and out-of-range value raises :class:`~usvplan.errors.ScenarioError`
or :class:`~usvplan.errors.ParameterError` whose message starts with the key path,
e.g. ``obstacles[2].speed``.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from usvplan.control.dwa import DWAParams
from usvplan.errors import ParameterError, ScenarioError, UnknownComponent
from usvplan.limits import (
    MAX_ACCELERATION,
    MAX_COORDINATE,
    MAX_OBSTACLE_POINTS,
    MAX_PHYSICS_STEPS,
    MAX_SPEED,
    MAX_TIME,
    check_count,
)
from usvplan.maps.grid import GridMap
from usvplan.params import Params, from_mapping, param
from usvplan.sim._checks import check_work as _check_work
from usvplan.sim._checks import is_number as _is_number
from usvplan.sim._checks import is_number_like as _is_number_like
from usvplan.sim._checks import numbers as _numbers
from usvplan.sim._checks import points as _points
from usvplan.sim._checks import positive as _positive
from usvplan.sim._checks import shown as _shown
from usvplan.sim.obstacles import MovingObstacle
from usvplan.vehicle.model import VehicleParams

__all__ = ["Scenario", "SimSettings", "VehicleSpec", "load_scenario"]


@dataclasses.dataclass(frozen=True)
class SimSettings(Params):
    """Scalar top-level keys of a scenario."""

    goal_tolerance: float = param(
        0.3, unit="m", low=0.0, low_open=True, high=MAX_COORDINATE, doc="goal reached"
    )
    time_limit: float = param(
        600.0, unit="s", low=0.0, low_open=True, high=1e6, doc="simulated time (at most ~11 days)"
    )
    physics_dt: float = param(0.05, unit="s", low=0.0, low_open=True, high=10.0, doc="physics")
    control_dt: float = param(0.1, unit="s", low=0.0, low_open=True, high=60.0, doc="control")
    inflation_margin: float = param(
        0.1,
        unit="m",
        low=0.0,
        high=MAX_COORDINATE,
        doc="global plan on the map inflated by robot_radius + this",
    )
    seed: int = param(0, low=0, doc="seed of the sensing noise")
    sensing_noise: float = param(
        0.0, unit="m", low=0.0, high=MAX_COORDINATE, doc="std of obstacle position noise"
    )
    max_replans: int = param(
        5, low=0, high=10_000, doc="replans after being stuck before giving up"
    )
    stamp_obstacles: bool = param(True, doc="block moving obstacles' cells when replanning")
    current: tuple[float, float] = param(
        (0.0, 0.0), unit="m/s", low=-MAX_SPEED, high=MAX_SPEED, doc="uniform water current"
    )

    def _check(self) -> None:
        ratio = self.control_dt / self.physics_dt
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise ParameterError(
                f"control_dt: must be a whole multiple of physics_dt ({self.physics_dt}), "
                f"got {self.control_dt}"
            )
        if len(self.current) != 2:
            raise ParameterError(f"current: expected [cx, cy], got {list(self.current)}")
        steps = self.time_limit / self.physics_dt
        if not steps <= MAX_PHYSICS_STEPS:
            raise ParameterError(
                f"time_limit / physics_dt: {self.time_limit} s at {self.physics_dt} s is "
                f"{steps:.6g} physics steps, at most {MAX_PHYSICS_STEPS} (memory of the trace; "
                "see docs/limits.md)"
            )


@dataclasses.dataclass(frozen=True)
class VehicleSpec(Params):
    """The ``vehicle:`` key: limits as written in files (yaw limits in degrees)."""

    robot_radius: float = param(
        0.1, unit="m", low=0.0, low_open=True, high=MAX_COORDINATE, doc="hull disc radius"
    )
    v_min: float = param(0.0, unit="m/s", low=0.0, high=MAX_SPEED, doc="minimum surge speed")
    v_max: float = param(
        1.0, unit="m/s", low=0.0, low_open=True, high=MAX_SPEED, doc="cruise / max speed"
    )
    max_yaw_rate_deg: float = param(
        20.0, unit="deg/s", low=0.0, low_open=True, high=720.0, doc="maximum yaw rate"
    )
    a_v_max: float = param(
        0.5, unit="m/s^2", low=0.0, low_open=True, high=MAX_ACCELERATION, doc="max surge accel."
    )
    max_yaw_accel_deg: float = param(
        50.0, unit="deg/s^2", low=0.0, low_open=True, high=3600.0, doc="max yaw acceleration"
    )

    def to_params(self, where: str = "vehicle") -> VehicleParams:
        """The SI :class:`VehicleParams` (degrees converted to radians here only)."""
        return from_mapping(
            VehicleParams,
            {
                "robot_radius": self.robot_radius,
                "v_min": self.v_min,
                "v_max": self.v_max,
                "omega_max": math.radians(self.max_yaw_rate_deg),
                "a_v_max": self.a_v_max,
                "a_omega_max": math.radians(self.max_yaw_accel_deg),
            },
            where,
        )


_TOP_KEYS = {
    "name",
    "description",
    "map",
    "start",
    "goal",
    "vehicle",
    "planner",
    "dwa",
    "obstacles",
    *(f.name for f in dataclasses.fields(SimSettings)),
}


@dataclasses.dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario (SI units, radians). Build with :meth:`from_dict` / :meth:`from_yaml`.

    Examples
    --------
    >>> sc = Scenario.from_dict({
    ...     "map": {"rows": ["....", "...."], "resolution": 1.0},
    ...     "start": [0.5, 0.5, 90], "goal": [3.5, 1.5], "planner": "astar",
    ...     "obstacles": [{"radius": 0.2, "velocity": [0.1, 0], "start": [0, 1]}]})
    >>> round(sc.start[2], 4), sc.goal, len(sc.obstacles)
    (1.5708, (3.5, 1.5), 1)
    >>> Scenario.from_dict({"map": {"rows": ["..."]}, "start": [0.5, 0.5, 0],
    ...     "goal": [2.5, 0.5], "planner": "astar",
    ...     "obstacles": [{"radius": 0.2, "waypoints": [[0, 0], [1, 0]], "speed": -1}]})
    Traceback (most recent call last):
    ...
    usvplan.errors.ScenarioError: obstacles[0].speed: must be > 0 [m/s], got -1
    """

    grid: GridMap
    start: tuple[float, float, float]  # x [m], y [m], psi [rad]
    goal: tuple[float, float]
    settings: SimSettings
    vehicle: VehicleParams
    dwa: DWAParams
    planner_spec: Any
    obstacles: tuple[MovingObstacle, ...]
    name: str = ""
    description: str = ""
    source: str | None = None

    # convenient views of the settings
    @property
    def goal_tolerance(self) -> float:
        """Distance [m] at which the goal counts as reached."""
        return self.settings.goal_tolerance

    @property
    def seed(self) -> int:
        """Seed of the run's randomness (sensing noise)."""
        return self.settings.seed

    def make_planner(self) -> Any:
        """A fresh planner from :data:`~usvplan.planning.registry.PLANNERS`."""
        from usvplan.planning.registry import PLANNERS

        return PLANNERS.make(self.planner_spec, where="planner")

    @classmethod
    def from_yaml(cls, path: str | os.PathLike[str]) -> Scenario:
        """Load and validate a scenario file (the map path is relative to it)."""
        from usvplan._yaml import read_yaml_file

        p = Path(path)
        data = read_yaml_file(p)
        if not isinstance(data, Mapping):
            raise ScenarioError(f"{p}: a scenario must be a mapping of keys")
        return cls.from_dict(data, base_dir=p.parent, source=str(p))

    @classmethod
    def from_dict(
        cls,
        data: Mapping[str, Any],
        base_dir: str | os.PathLike[str] | None = None,
        source: str | None = None,
    ) -> Scenario:
        """Validate a scenario given as a mapping (see the module docs for the keys)."""
        if not isinstance(data, Mapping):
            raise ScenarioError(f"scenario: expected a mapping, got {type(data).__name__}")
        for key in data:
            if key not in _TOP_KEYS:
                raise ScenarioError(f"{key}: unknown key (known: {', '.join(sorted(_TOP_KEYS))})")
        for key in ("map", "start", "goal"):
            if key not in data:
                raise ScenarioError(f"{key}: missing")
        settings = _wrap(lambda: from_mapping(SimSettings, _settings_part(data), ""))
        grid = _load_grid(data["map"], Path(base_dir) if base_dir is not None else Path.cwd())
        check_count("map", grid.width * grid.height, "MAX_MAP_CELLS", "cells")
        sx, sy, heading = _numbers(data["start"], "start", 3)
        _numbers([sx, sy], "start", 2, MAX_COORDINATE)
        check_count("start[2]", abs(heading), "MAX_HEADING_DEG", "degrees of heading")
        gx, gy = _numbers(data["goal"], "goal", 2, MAX_COORDINATE)
        vehicle_spec = _wrap(lambda: from_mapping(VehicleSpec, data.get("vehicle"), "vehicle"))
        vehicle = _wrap(lambda: vehicle_spec.to_params())
        dwa_map = dict(data.get("dwa") or {}) if isinstance(data.get("dwa"), Mapping) else None
        if dwa_map is None and data.get("dwa") is not None:
            raise ScenarioError(f"dwa: expected a mapping, got {_shown(data['dwa'])}")
        dwa_map = dwa_map or {}
        if "goal_tolerance" in dwa_map:
            raise ScenarioError("dwa.goal_tolerance: set goal_tolerance at the top level")
        dwa_map["goal_tolerance"] = settings.goal_tolerance
        for key in ("dt", "predict_time"):  # DWAParams divides them before its range check
            if _is_number_like(dwa_map.get(key)) and not _is_number(dwa_map[key]):
                raise ScenarioError(
                    f"dwa.{key}: expected a finite number, got {_shown(dwa_map[key])}"
                )
        dwa = _wrap(lambda: from_mapping(DWAParams, dwa_map, "dwa"))
        planner_spec = data.get("planner", "hybrid")
        from usvplan.planning.registry import PLANNERS

        try:
            _wrap(lambda: PLANNERS.make(planner_spec, where="planner"))
        except UnknownComponent as exc:
            raise ScenarioError(f"planner.type: {exc}") from None
        obstacles = _obstacles(data.get("obstacles") or [])
        _check_work(settings, dwa, len(obstacles))
        for name in ("name", "description"):
            if not isinstance(data.get(name, ""), str):
                raise ScenarioError(f"{name}: expected text")
        return cls(
            grid=grid,
            start=(sx, sy, math.radians(heading)),
            goal=(gx, gy),
            settings=settings,
            vehicle=vehicle,
            dwa=dwa,
            planner_spec=planner_spec,
            obstacles=obstacles,
            name=str(data.get("name", "")),
            description=str(data.get("description", "")),
            source=source,
        )


def load_scenario(scenario: Scenario | Mapping[str, Any] | str | os.PathLike[str]) -> Scenario:
    """A :class:`Scenario` from itself, a dict or a YAML path."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Mapping):
        return Scenario.from_dict(scenario)
    return Scenario.from_yaml(scenario)


# -- helpers ---------------------------------------------------------------------
def _wrap(build: Any) -> Any:
    """Re-raise ParameterError as ScenarioError (same message: it names the key)."""
    try:
        return build()
    except (ScenarioError, UnknownComponent):
        raise
    except ParameterError as exc:
        raise ScenarioError(str(exc)) from None


def _settings_part(data: Mapping[str, Any]) -> dict[str, Any]:
    names = {f.name for f in dataclasses.fields(SimSettings)}
    return {k: v for k, v in data.items() if k in names}


def _load_grid(spec: Any, base_dir: Path) -> GridMap:
    if isinstance(spec, GridMap):
        return spec
    if isinstance(spec, np.ndarray):
        return GridMap(spec)
    from usvplan.maps.io import map_from_spec

    try:
        return map_from_spec(spec, base_dir, where="map")
    except OverflowError:  # e.g. a 400-digit resolution converted by float()
        raise ScenarioError("map: a number of the map spec is too large for a float") from None


_MOTION = ("velocity", "waypoints", "trajectory")
_OBSTACLE_KEYS = {
    "velocity": {"radius", "name", "velocity", "start", "start_time"},
    "waypoints": {"radius", "name", "waypoints", "speed", "loop", "start_time"},
    "trajectory": {"radius", "name", "trajectory", "loop"},
}


def _obstacles(items: Any) -> tuple[MovingObstacle, ...]:
    if not isinstance(items, Sequence) or isinstance(items, str):
        raise ScenarioError("obstacles: expected a list")
    check_count("obstacles", len(items), "MAX_OBSTACLES", "moving obstacles")
    points_left = [MAX_OBSTACLE_POINTS]
    out = []
    for i, item in enumerate(items):
        where = f"obstacles[{i}]"
        if not isinstance(item, Mapping):
            raise ScenarioError(f"{where}: expected a mapping")
        kinds = [k for k in _MOTION if k in item]
        if len(kinds) != 1:
            raise ScenarioError(f"{where}: give exactly one of velocity, waypoints, trajectory")
        kind = kinds[0]
        for key in item:
            if key not in _OBSTACLE_KEYS[kind]:
                known = ", ".join(sorted(_OBSTACLE_KEYS[kind]))
                raise ScenarioError(f"{where}.{key}: unknown key for a {kind} obstacle ({known})")
        if "radius" not in item:
            raise ScenarioError(f"{where}.radius: missing")
        radius = _positive(item, "radius", where, "m", MAX_COORDINATE)
        start_time = item.get("start_time", 0.0)
        if not _is_number(start_time) or not 0 <= start_time <= MAX_TIME:
            raise ScenarioError(
                f"{where}.start_time: must be a number in [0, {MAX_TIME:g}] [s], "
                f"got {_shown(start_time)}"
            )
        loop = item.get("loop", False)
        if not isinstance(loop, bool):
            raise ScenarioError(f"{where}.loop: expected true or false, got {_shown(loop)}")
        if kind == "velocity":
            if "start" not in item:
                raise ScenarioError(f"{where}.start: missing (a velocity obstacle needs it)")
            vel = _numbers(item["velocity"], f"{where}.velocity", 2, MAX_SPEED, "m/s")
            start = _numbers(item["start"], f"{where}.start", 2, MAX_COORDINATE)
            ob = MovingObstacle.constant_velocity(
                start, vel, radius=radius, start_time=float(start_time)
            )
        elif kind == "waypoints":
            if "speed" not in item:
                raise ScenarioError(f"{where}.speed: missing (waypoints need a speed)")
            speed = _positive(item, "speed", where, "m/s", MAX_SPEED)
            pts = _points(item["waypoints"], f"{where}.waypoints", 2, 1, points_left)
            ob = MovingObstacle.along_waypoints(
                pts, speed=speed, radius=radius, loop=loop, start_time=float(start_time)
            )
        else:
            samples = _points(item["trajectory"], f"{where}.trajectory", 3, 1, points_left)
            if np.any(np.diff(samples[:, 0]) <= 0):
                raise ScenarioError(f"{where}.trajectory: times must be strictly increasing")
            step = np.hypot(*np.diff(samples[:, 1:], axis=0).T) / np.diff(samples[:, 0])
            if step.size and not step.max() <= MAX_SPEED:
                i = int(np.argmax(step))
                raise ScenarioError(
                    f"{where}.trajectory[{i + 1}]: moves at {step[i]:.6g} m/s from the sample "
                    f"before, above {MAX_SPEED:g} m/s (see docs/limits.md)"
                )
            ob = MovingObstacle.from_samples(samples, radius=radius, loop=loop)
        out.append(ob)
    return tuple(out)
