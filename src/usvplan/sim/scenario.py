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
    A name or ``{type: name, ...}`` of :data:`usvplan.planning.registry.PLANNERS`, or a
    hybrid pipeline's list of stages (``[improved_astar, prune, bezier_paper]``).
``controller``
    A name or ``{type: name, ...params}`` of :data:`usvplan.control.base.CONTROLLERS`
    (default ``dwa``: :class:`usvplan.control.dwa.DWAParams`, whose ``goal_tolerance``
    comes from the top level, plus ``critics: [{type: heading, weight: 1.0}, ...]`` of
    :data:`usvplan.control.dwa.critics.CRITICS`, default the paper's set).
``dwa``
    An alias kept for older files: the DWA's parameters (and ``critics``), as if given
    under ``controller: {type: dwa, ...}``; a key given in both places is refused.
``stuck_time``, ``stuck_progress``
    Stuck detection of the simulator (:class:`SimSettings`; also accepted under ``dwa``).
``obstacles``
    A list of moving discs, each with ``radius`` and exactly one of
    ``velocity: [vx, vy]`` + ``start: [x, y]``; ``waypoints: [[x, y], ...]`` + ``speed``
    (+ ``loop``); ``trajectory: [[t, x, y], ...]`` (+ ``loop``). ``start_time`` [s]
    delays the first two; ``name`` is free text. ``kind: vessel`` with ``length`` and
    ``beam`` [m] (beam default ``length / 3``; radius default ``length / 2``) makes it a
    ship whose domain the COLREGs critic keeps out of (heading = its direction of motion).
``sensing``
    A name or ``{type: name, ..., tracker: {...}}`` of :data:`usvplan.sensing.SENSORS`
    (default ``perfect``): what the controller is told of the movers (docs/sensing.md).
``colregs: true``
    Asks the controller to keep the COLREGs (capability ``colregs``; the DWA adds its
    COLREGs critic, :mod:`usvplan.control.dwa.critics.colregs`, default weight, unless its
    ``critics`` list it already); own hull from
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

from usvplan.errors import ParameterError, ScenarioError, UnknownComponent
from usvplan.limits import (
    MAX_COORDINATE,
    MAX_OBSTACLE_POINTS,
    check_count,
)
from usvplan.maps.grid import GridMap
from usvplan.params import from_mapping
from usvplan.registry import spec_params, spec_type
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
    "sensing",  # {type: NAME, ...} of usvplan.sensing.SENSORS (default perfect)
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
    controller_params: Any  # the controller's validated Params (e.g. DWAParams)
    planner_spec: Any
    obstacles: tuple[MovingObstacle, ...]
    name: str = ""
    description: str = ""
    source: str | None = None
    # {type: name, **options}: the controller of CONTROLLERS and its constructor options
    # (the keys its class lists in spec_options, e.g. the DWA's critics)
    controller_spec: Any = dataclasses.field(default_factory=lambda: {"type": "dwa"})

    @property
    def dwa(self) -> Any:
        """The controller's parameters (the name is older than a second controller)."""
        return self.controller_params

    @property
    def critic_specs(self) -> tuple[Any, ...] | None:
        """The controller's ``critics`` option (None: its default set)."""
        return self.controller_spec.get("critics")

    sensing_spec: Any = "perfect"  # sensing: a name or {type: name, ...} of SENSORS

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

    def make_controller(self, **kwargs: Any) -> Any:
        """A fresh local controller (:data:`~usvplan.control.base.CONTROLLERS`) for this
        scenario's vehicle and true map; ``kwargs`` go to
        :func:`~usvplan.control.base.make_controller`."""
        from usvplan.control.base import make_controller

        spec = {**self.controller_spec, "params": self.controller_params}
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
        cls_, params, controller_spec = _controller(data, settings.goal_tolerance)
        controller_spec = _colregs(data, cls_, params, controller_spec, vehicle_spec)
        from usvplan.planning.registry import PLANNERS, pipeline_spec

        planner_spec = _wrap(lambda: pipeline_spec(data.get("planner", "hybrid")))

        try:
            _wrap(lambda: PLANNERS.make(planner_spec, where="planner"))
        except UnknownComponent as exc:
            raise ScenarioError(f"planner.type: {exc}") from None
        obstacles = _obstacles(data.get("obstacles") or [])
        sensing_spec = data.get("sensing", "perfect")
        from usvplan.tracking.perception import check_sensing

        check_sensing(sensing_spec, settings.sensing_noise)
        check_work(settings, params, len(obstacles))
        for name in ("name", "description"):
            if not isinstance(data.get(name, ""), str):
                raise ScenarioError(f"{name}: expected text")
        return cls(
            grid=grid,
            start=(sx, sy, math.radians(heading)),
            goal=(gx, gy),
            settings=settings,
            vehicle=vehicle,
            controller_params=params,
            planner_spec=planner_spec,
            obstacles=obstacles,
            name=str(data.get("name", "")),
            description=str(data.get("description", "")),
            source=source,
            controller_spec=controller_spec,
            sensing_spec=sensing_spec,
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


def _controller(data: Mapping[str, Any], goal_tolerance: float) -> tuple[Any, Any, dict]:
    """``controller`` (a name or ``{type: name, ...}``) with the ``dwa`` alias merged in:
    the class, its validated ``Params`` and ``{type: name, **options}``."""
    from usvplan.control.base import CONTROLLERS, check_options, split_spec

    spec = data.get("controller", "dwa")
    if not isinstance(spec, str | Mapping):
        raise ScenarioError(f"controller: expected a name or a mapping, got {shown(spec)}")
    name = spec_type(spec)
    try:
        cls = CONTROLLERS.get(name)
    except UnknownComponent as exc:
        raise ScenarioError(f"controller.type: {exc}") from None
    given = spec_params(spec)
    alias = data.get("dwa")
    if alias is not None and not isinstance(alias, Mapping):
        raise ScenarioError(f"dwa: expected a mapping, got {shown(alias)}")
    alias = {k: v for k, v in (alias or {}).items() if k not in _STUCK}  # read as settings
    if alias and name != "dwa":
        raise ScenarioError(f"dwa: only for controller dwa; give {name}'s under controller:")
    if both := alias.keys() & given.keys():
        raise ScenarioError(f"controller.{min(both)}: also given under dwa:")
    where = "dwa" if alias and not given else "controller"
    merged = {**alias, **given}
    if "goal_tolerance" in merged:
        raise ScenarioError(f"{where}.goal_tolerance: set goal_tolerance at the top level")
    merged, options = split_spec(cls, merged)
    if "critics" in options:  # the COLREGs critic's nm and kn, in SI before the check
        options["critics"] = _edge_units(options["critics"])
    if "goal_tolerance" in {f.name for f in dataclasses.fields(cls.Params)}:
        merged["goal_tolerance"] = goal_tolerance
    for key in ("dt", "predict_time"):  # DWAParams divides them before its range check
        if is_number_like(merged.get(key)) and not is_number(merged[key]):
            got = shown(merged[key])
            raise ScenarioError(f"{where}.{key}: expected a finite number, got {got}")
    params = _wrap(lambda: from_mapping(cls.Params, merged, where))
    try:
        _wrap(lambda: check_options(cls, options, where))
    except UnknownComponent as exc:
        raise ScenarioError(str(exc)) from None
    return cls, params, {"type": name, **options}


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
    """The ``obstacles`` list: each item's motion model is the one whose key it has.

    All items at once where they are plain (:func:`usvplan.sim._bulk_obstacles.bulk_obstacles`,
    20x faster for 10 000 obstacles), else one after the other, which words the first error.
    """
    from usvplan.sim._bulk_obstacles import bulk_obstacles
    from usvplan.sim.motion import MOTION_MODELS

    if not isinstance(items, Sequence) or isinstance(items, str):
        raise ScenarioError("obstacles: expected a list")
    check_count("obstacles", len(items), "MAX_OBSTACLES", "moving obstacles")
    if items.__class__ is list and _built_in_models(MOTION_MODELS):
        bulk = bulk_obstacles(items)
        if bulk is not None:
            return bulk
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
        if "name" in item:
            ob = dataclasses.replace(ob, name=str(item["name"]))
        out.append(ob)
    return tuple(out)


def _built_in_models(models: Any) -> bool:
    """The registry holds the three models of :mod:`usvplan.sim.motion` only (those
    :func:`~usvplan.sim._bulk_obstacles.bulk_obstacles` knows), not a plug-in's."""
    from usvplan.sim import motion

    built_in = {
        "trajectory": motion.SampledTrajectory,
        "velocity": motion.ConstantVelocity,
        "waypoints": motion.Waypoints,
    }
    return models.names() == sorted(built_in) and all(
        models.get(name) is cls for name, cls in built_in.items()
    )


def _is_sized(value: Any) -> bool:
    return isinstance(value, Sequence | np.ndarray) and not isinstance(value, str)
