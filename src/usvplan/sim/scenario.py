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
``stamp_obstacles``, ``current: [cx, cy]``, ``start_speed``
    See :class:`SimSettings`.
``vehicle``
    :class:`VehicleSpec` (yaw limits in degrees, converted here).
``planner``
    A name or ``{type: name, ...}`` of :data:`usvplan.planning.registry.PLANNERS`.
``dwa``
    :class:`usvplan.control.dwa.DWAParams` (its ``goal_tolerance`` comes from the top level),
    plus ``critics: [{type: heading, weight: 1.0}, ...]`` from
    :data:`usvplan.control.critics.CRITICS` (default: the paper's set).
``controller``
    A name or ``{type: name, ...}`` of :data:`usvplan.control.base.CONTROLLERS`
    (default ``dwa``, whose parameters are the ``dwa`` key).
``stuck_time``, ``stuck_progress``
    Stuck detection of the simulator (:class:`SimSettings`; also accepted under ``dwa``).
``obstacles``
    A list of moving discs, each with ``radius`` and exactly one of
    ``velocity: [vx, vy]`` + ``start: [x, y]``; ``waypoints: [[x, y], ...]`` + ``speed``
    (+ ``loop``); ``trajectory: [[t, x, y], ...]`` (+ ``loop``). ``start_time`` [s]
    delays the first two; ``name`` is free text. ``kind: vessel`` with ``length`` and
    ``beam`` [m] (beam default ``length / 3``; radius default ``length / 2``) makes it a
    ship whose domain the COLREGs critic keeps out of (heading = its direction of motion).
``colregs: true``
    Adds the COLREGs critic (:mod:`usvplan.control.critics_colregs`, default weight) to
    the DWA's critics, unless ``dwa.critics`` lists it already; own hull from
    ``vehicle: {length, beam}`` [m] (default ``2 robot_radius`` by ``robot_radius``).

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
    MAX_COORDINATE,
    MAX_OBSTACLE_POINTS,
    check_count,
)
from usvplan.maps.grid import GridMap
from usvplan.params import from_mapping
from usvplan.sim._checks import check_work, is_number, is_number_like, numbers, positive, shown
from usvplan.sim._vessels import _VESSEL_KEYS, _colregs, _edge_units, _hull_free, _vessel_hull
from usvplan.sim.obstacles import MovingObstacle
from usvplan.sim.settings import SimSettings, VehicleSpec
from usvplan.vehicle.model import VehicleParams

__all__ = ["Scenario", "SimSettings", "VehicleSpec", "load_scenario"]


_TOP_KEYS = {
    "name",
    "description",
    "map",
    "start",
    "goal",
    "vehicle",
    "planner",
    "dwa",
    "controller",
    "obstacles",
    "meta",  # free-form mapping (e.g. a generator's difficulty): recorded by batch, not read here
    "colregs",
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
    controller_spec: Any = "dwa"  # a name or {type: name, ...} of CONTROLLERS
    critic_specs: tuple[Any, ...] | None = None  # dwa.critics; None: the paper's set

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

    def make_controller(self, static_margin: float | None = None, **kwargs: Any) -> Any:
        """A fresh local controller (:data:`~usvplan.control.base.CONTROLLERS`) for this
        scenario's vehicle and true map; ``static_margin`` [m] replaces the DWA's
        (the simulator relaxes it for narrow routes); ``kwargs`` go to
        :func:`~usvplan.control.base.make_controller`."""
        from usvplan.control.base import make_controller

        spec = self.controller_spec
        if (spec["type"] if isinstance(spec, Mapping) else spec) == "dwa":
            params = self.dwa
            if static_margin is not None:
                params = dataclasses.replace(params, static_margin=static_margin)
            spec = {"type": "dwa", "params": params}
            if self.critic_specs is not None:
                kwargs["critics"] = self.critic_specs
        return make_controller(spec, self.vehicle, self.grid, where="controller", **kwargs)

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
        from usvplan.maps.georef import resolve_geo_endpoints  # start_geo/goal_geo [deg]

        data = resolve_geo_endpoints(data, base_dir)
        for key in data:
            if key not in _TOP_KEYS:
                raise ScenarioError(f"{key}: unknown key (known: {', '.join(sorted(_TOP_KEYS))})")
        for key in ("map", "start", "goal"):
            if key not in data:
                raise ScenarioError(f"{key}: missing")
        # dwa.stuck_time / stuck_progress (older files): settings of the simulator now
        stuck = {k: v for k, v in (_mapping_or_empty(data.get("dwa"))).items() if k in _STUCK}
        if stuck.keys() & data.keys():
            raise ScenarioError(
                f"dwa.{min(stuck.keys() & data.keys())}: also given at the top level"
            )
        settings = _wrap(lambda: from_mapping(SimSettings, {**_settings_part(data), **stuck}, ""))
        grid = _load_grid(data["map"], Path(base_dir) if base_dir is not None else Path.cwd())
        check_count("map", grid.width * grid.height, "MAX_MAP_CELLS", "cells")
        sx, sy, heading = numbers(data["start"], "start", 3)
        numbers([sx, sy], "start", 2, MAX_COORDINATE)
        check_count("start[2]", abs(heading), "MAX_HEADING_DEG", "degrees of heading")
        gx, gy = numbers(data["goal"], "goal", 2, MAX_COORDINATE)
        vehicle_spec = _wrap(lambda: from_mapping(VehicleSpec, _hull_free(data), "vehicle"))
        vehicle = _wrap(lambda: vehicle_spec.to_params())
        if settings.start_speed > vehicle.v_max:
            raise ScenarioError(
                f"start_speed: must be <= vehicle.v_max ({vehicle.v_max:g}) [m/s], "
                f"got {settings.start_speed:g}"
            )
        dwa_map = dict(data.get("dwa") or {}) if isinstance(data.get("dwa"), Mapping) else None
        if dwa_map is None and data.get("dwa") is not None:
            raise ScenarioError(f"dwa: expected a mapping, got {shown(data['dwa'])}")
        dwa_map = dwa_map or {}
        if "goal_tolerance" in dwa_map:
            raise ScenarioError("dwa.goal_tolerance: set goal_tolerance at the top level")
        dwa_map["goal_tolerance"] = settings.goal_tolerance
        for key in _STUCK:
            dwa_map.pop(key, None)
        critic_specs = _edge_units(dwa_map.pop("critics", None))  # COLREGs' nm and kn
        for key in ("dt", "predict_time"):  # DWAParams divides them before its range check
            if is_number_like(dwa_map.get(key)) and not is_number(dwa_map[key]):
                raise ScenarioError(
                    f"dwa.{key}: expected a finite number, got {shown(dwa_map[key])}"
                )
        dwa = _wrap(lambda: from_mapping(DWAParams, dwa_map, "dwa"))
        controller_spec, critic_specs = _controller(data.get("controller", "dwa"), critic_specs)
        critic_specs = _colregs(data, controller_spec, critic_specs, dwa, vehicle_spec)
        planner_spec = data.get("planner", "hybrid")
        from usvplan.planning.registry import PLANNERS

        try:
            _wrap(lambda: PLANNERS.make(planner_spec, where="planner"))
        except UnknownComponent as exc:
            raise ScenarioError(f"planner.type: {exc}") from None
        obstacles = _obstacles(data.get("obstacles") or [])
        check_work(settings, dwa, len(obstacles))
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
            controller_spec=controller_spec,
            critic_specs=critic_specs,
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


_STUCK = ("stuck_time", "stuck_progress")


def _mapping_or_empty(value: Any) -> Mapping[str, Any]:
    return value if isinstance(value, Mapping) else {}


def _controller(spec: Any, critic_specs: Any) -> tuple[Any, tuple[Any, ...] | None]:
    """Validate ``controller`` (a name or ``{type: name, ...}``) and ``dwa.critics``."""
    from usvplan.control.base import CONTROLLERS

    name = spec.get("type") if isinstance(spec, Mapping) else spec
    try:
        cls = CONTROLLERS.get(name)
    except UnknownComponent as exc:
        raise ScenarioError(f"controller.type: {exc}") from None
    if isinstance(spec, Mapping) and name == "dwa" and len(spec) > 1:
        raise ScenarioError("controller: give the DWA's parameters under dwa:")
    if isinstance(spec, Mapping):
        rest = {k: v for k, v in spec.items() if k != "type"}
        _wrap(lambda: from_mapping(cls.Params, rest, "controller"))
    if critic_specs is None:
        return spec, None
    if not isinstance(critic_specs, Sequence) or isinstance(critic_specs, str):
        raise ScenarioError("dwa.critics: expected a list of {type: name, weight: w, ...}")
    from usvplan.control.dwa import build_critics

    try:
        _wrap(lambda: build_critics(critic_specs))
    except UnknownComponent as exc:
        raise ScenarioError(f"dwa.critics: {exc}") from None
    return spec, tuple(critic_specs)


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


def _obstacles(items: Any) -> tuple[MovingObstacle, ...]:
    """The ``obstacles`` list: each item's motion model is the one whose key it has."""
    from usvplan.sim.motion import MOTION_MODELS

    if not isinstance(items, Sequence) or isinstance(items, str):
        raise ScenarioError("obstacles: expected a list")
    check_count("obstacles", len(items), "MAX_OBSTACLES", "moving obstacles")
    points_left = MAX_OBSTACLE_POINTS
    out = []
    for i, item in enumerate(items):
        where = f"obstacles[{i}]"
        if not isinstance(item, Mapping):
            raise ScenarioError(f"{where}: expected a mapping")
        kinds = [k for k in MOTION_MODELS.names() if k in item]
        if len(kinds) != 1:
            raise ScenarioError(f"{where}: give exactly one of {', '.join(MOTION_MODELS.names())}")
        model = MOTION_MODELS.get(kinds[0])
        known = {"radius", "name", *_VESSEL_KEYS, *model.keys}
        for key in item:
            if key not in known:
                raise ScenarioError(
                    f"{where}.{key}: unknown key for a {kinds[0]} obstacle "
                    f"({', '.join(sorted(known))})"
                )
        hull = _vessel_hull(item, where)
        if "radius" not in item and hull is None:
            raise ScenarioError(f"{where}.radius: missing")
        radius = (
            positive(item, "radius", where, "m", MAX_COORDINATE)
            if "radius" in item
            else 0.5 * hull[0]
        )
        n_points = sum(len(item[k]) for k in ("waypoints", "trajectory") if _is_sized(item.get(k)))
        points_left -= n_points
        if points_left < 0:
            check_count(
                where,
                MAX_OBSTACLE_POINTS - points_left,
                "MAX_OBSTACLE_POINTS",
                "points over all obstacles so far",
            )
        ob = model(model.parse(item, where)).obstacle(radius)
        if hull is not None:
            ob = dataclasses.replace(ob, vessel=True, length=hull[0], beam=hull[1])
        out.append(ob)
    return tuple(out)


def _is_sized(value: Any) -> bool:
    return isinstance(value, Sequence | np.ndarray) and not isinstance(value, str)
