"""Scenario keys of issue 13 (COLREGs): ``kind: vessel`` obstacles, own hull, ``colregs``.

Kept out of :mod:`usvplan.sim.scenario` (which calls these) so that the schema of
vessels and of the COLREGs critic lives in one place. Errors name the key path.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from usvplan.errors import ParameterError, ScenarioError
from usvplan.registry import spec_type
from usvplan.sim._checks import positive

if TYPE_CHECKING:
    from usvplan.sim.settings import VehicleSpec

__all__ = ["_VESSEL_KEYS", "_colregs", "_edge_units", "_hull_free", "_own_hull", "_vessel_hull"]


def _mapping_or_empty(value: Any) -> Mapping[str, Any]:
    return value if isinstance(value, Mapping) else {}


_VESSEL_KEYS = ("kind", "length", "beam")
_OBSTACLE_KINDS = ("disc", "vessel")


def _vessel_hull(item: Mapping[str, Any], where: str) -> tuple[float, float] | None:
    """``(length, beam)`` [m] of a ``kind: vessel`` obstacle; ``None`` for a disc."""
    kind = item.get("kind", "disc")
    if kind not in _OBSTACLE_KINDS:
        raise ScenarioError(f"{where}.kind: expected one of {', '.join(_OBSTACLE_KINDS)}, "
                            f"got {kind!r}")  # fmt: skip
    if kind == "disc":
        for key in ("length", "beam"):
            if key in item:
                raise ScenarioError(f"{where}.{key}: only for kind: vessel")
        return None
    if "length" not in item:
        raise ScenarioError(f"{where}.length: missing (a vessel needs its length [m])")
    length = positive(item, "length", where, "m")
    beam = positive(item, "beam", where, "m") if "beam" in item else length / 3.0
    return length, beam


def _ship(spec: Mapping[str, Any]) -> Any:
    """The :class:`~usvplan.vehicle.nomoto.NomotoShip` of ``vehicle.ship`` (or ``None``)."""
    if "ship" not in spec:
        return None
    from usvplan.vehicle.nomoto import ship_named

    try:
        return ship_named(spec["ship"], "vehicle.ship")
    except ParameterError as exc:
        raise ScenarioError(str(exc)) from None


def _hull_free(data: Mapping[str, Any]) -> Any:
    """The ``vehicle`` mapping without ``length``/``beam`` (read by :func:`_own_hull`);
    ``ship: <preset or trial figures>`` becomes the limits of a ship turning and slowing
    as Nomoto's model of it (:func:`usvplan.vehicle.nomoto.vehicle_limits`), keys given
    beside it overriding."""
    spec = data.get("vehicle")
    if not isinstance(spec, Mapping):
        return spec
    ship = _ship(spec)
    limits: dict[str, Any] = {}
    if ship is not None:
        from usvplan.vehicle.nomoto import vehicle_limits

        limits = vehicle_limits(ship)
    limits.update({k: v for k, v in spec.items() if k not in ("length", "beam", "ship")})
    return limits


def _own_hull(data: Mapping[str, Any], vehicle_spec: VehicleSpec) -> tuple[float, float]:
    """Own ``(length, beam)`` [m] from ``vehicle: {length, beam}`` (default from the disc)."""
    spec = _mapping_or_empty(data.get("vehicle"))
    ship = _ship(spec)
    if ship is not None:  # the ship's hull unless given
        spec = {"length": ship.length, "beam": ship.beam, **spec}
    length = (positive(spec, "length", "vehicle", "m") if "length" in spec
              else 2.0 * vehicle_spec.robot_radius)  # fmt: skip
    beam = (
        positive(spec, "beam", "vehicle", "m")
        if "beam" in spec
        else min(vehicle_spec.robot_radius, length)
    )
    return length, beam


def _colregs(
    data: Mapping[str, Any],
    cls: Any,
    params: Any,
    spec: dict[str, Any],
    vehicle_spec: VehicleSpec,
) -> dict[str, Any]:
    """The controller ``spec`` composed with the COLREGs (``colregs: true``) by the
    controller class ``cls`` (capability ``colregs``), own hull filled in."""
    from usvplan.control.base import Capability, capabilities_of, check_options

    on = data.get("colregs", False)
    if not isinstance(on, bool):
        raise ScenarioError(f"colregs: expected true or false, got {on!r}")
    if Capability.COLREGS not in capabilities_of(cls):
        if on:
            raise ScenarioError(
                f"colregs: the {spec['type']} controller does not keep the COLREGs "
                "(capability colregs; the dwa does)"
            )
        return spec
    composed = cls.compose_colregs(spec, params, on, _own_hull(data, vehicle_spec))
    ship = _ship(_mapping_or_empty(data.get("vehicle")))
    if ship is not None and "critics" in composed:  # thresholds' time from its turning circle
        composed["critics"] = tuple(
            {**c, "tactical_diameter": c.get("tactical_diameter", ship.tactical_diameter)}
            if spec_type(c) == "colregs"
            else c
            for c in composed["critics"]
        )
    where = "dwa" if "dwa" in data else "controller"
    try:
        check_options(cls, composed, where)
    except ParameterError as exc:
        raise ScenarioError(str(exc)) from None
    return composed


def _edge_units(critic_specs: Any) -> Any:
    """``dwa.critics`` with the COLREGs critic's ``*_nm`` / ``*_kn`` keys in SI."""
    if not isinstance(critic_specs, list | tuple):
        return critic_specs
    from usvplan.colregs.scaling import si_keys

    out = []
    for i, spec in enumerate(critic_specs):
        if isinstance(spec, Mapping) and spec.get("type") == "colregs":
            try:
                spec = si_keys(spec, f"dwa.critics[{i}]")
            except ParameterError as exc:
                raise ScenarioError(str(exc)) from None
        out.append(spec)
    return type(critic_specs)(out)
