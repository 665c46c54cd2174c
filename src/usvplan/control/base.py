"""The controller contract: a Protocol, its command, and the registry of controllers.

A local controller follows one global path on one map: :meth:`Controller.reset`
gives it the path, :meth:`Controller.compute` the present state and the moving
obstacles' :class:`~usvplan.snapshot.ObstacleSnapshot`, once per control period.
The simulator builds it by name (``controller: {type: dwa, ...}`` in a scenario)
with :func:`make_controller`; a second controller is one class with this shape plus
one line in :data:`CONTROLLERS` (``pure_pursuit``, :mod:`usvplan.control.pure_pursuit`).

What else the simulator may ask of a controller, it asks through the protocol: a
controller declares its :class:`Capability` set in ``capabilities`` and provides the
methods each one names. The simulator never reads or replaces a controller's parts.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.params import from_mapping
from usvplan.registry import Registry, spec_type
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

__all__ = [
    "CONTROLLERS",
    "Capability",
    "Command",
    "CommandStatus",
    "Controller",
    "ControllerBase",
    "capabilities_of",
    "check_options",
    "make_controller",
    "split_spec",
]


class Capability(enum.StrEnum):
    """What a controller can do beyond following a path (its ``capabilities`` set).

    Each capability names the protocol methods it promises:

    * ``TIMED_PATH`` — ``enable_timed_paths(lead_time, track_weight)`` once, then
      ``follow_timed_path(path, times)``: follows a space-time plan (``planner: sipp``);
    * ``MARGINS`` — a ``static_margin`` property [m] (what it keeps from the map) and
      ``relax_static_margin(margin)`` (the route's narrowest passage leaves less);
    * ``PREDICTOR`` — ``make_predictor()`` (a fresh predictor of its kind, for the
      timed route's plan) and ``set_predictor(predictor)`` (e.g. the known tracks);
    * ``COLREGS`` — a classmethod ``compose_colregs(spec, params, on, own_hull)`` that
      returns its scenario spec with the COLREGs rules added (``colregs: true``; ``params``
      its parameters, ``own_hull`` the own ``(length, beam)`` [m]);
    * ``PROGRESS`` — ``observe(state, t)``: while a command from outside is held (an
      agent of :mod:`usvplan.gym`), the progress along the path (``remaining``) still
      advances as :meth:`Controller.compute` would advance it. Without it the stuck
      detector sees progress only toward the goal during such commands.
    """

    TIMED_PATH = "timed_path"
    MARGINS = "margins"
    PREDICTOR = "predictor"
    COLREGS = "colregs"
    PROGRESS = "progress"


class CommandStatus(enum.StrEnum):
    """Why a command was given (compares equal to its string value)."""

    OK = "ok"  # the best admissible sample by the critics
    EVADING = "evading"  # no collision-free sample: the one that keeps out of the way longest
    BRAKING = "braking"  # nothing better than braking
    GOAL = "goal"  # within the goal tolerance: stop
    BACKING_OFF = "backing_off"  # stuck facing an obstacle: going astern (control.recovery)


@dataclasses.dataclass(frozen=True)
class Command:
    """A controller's output: commanded surge speed [m/s] and yaw rate ``omega`` [rad/s].

    (``surge`` is the body-x speed, :attr:`State.u <usvplan.vehicle.model.State>`;
    not :attr:`State.v`, the sway.) ``status`` is a :class:`CommandStatus`.
    """

    surge: float
    omega: float
    status: CommandStatus
    info: dict[str, Any] = dataclasses.field(default_factory=dict)


@runtime_checkable
class Controller(Protocol):
    """What the simulator needs from a local controller.

    Built as ``cls(params, vehicle, grid, control_period=None, current=(0, 0))``
    (:func:`make_controller`): its ``Params``, the :class:`VehicleParams`, the true
    :class:`GridMap`, the time [s] a command is held and the known water current
    [m/s]; :class:`ControllerBase` stores these for a new controller.
    """

    name: ClassVar[str]
    Params: ClassVar[type]
    #: what it can do beyond following a path (see :class:`Capability`)
    capabilities: ClassVar[frozenset[Capability]]
    #: keys of its scenario spec that go to the constructor, not to ``Params``
    spec_options: ClassVar[tuple[str, ...]]

    def reset(self, path: np.ndarray) -> None:
        """Follow a new global path ((N, 2) world metres, start -> goal)."""

    @property
    def remaining(self) -> float:
        """Arc length [m] still to go along the path (only shrinks: the stuck detector reads it)."""

    def compute(self, state: State, obstacles: ObstacleSnapshot, t: float = 0.0) -> Command:
        """The command for the next control period at time ``t`` [s]."""


class ControllerBase:
    """A base for a new controller: stores the constructor's arguments (``params``,
    ``vehicle``, ``grid``, ``control_period`` [s], ``current`` [m/s]), declares no
    capability and no spec option, then calls :meth:`setup` to build the parts."""

    name: ClassVar[str] = ""
    capabilities: ClassVar[frozenset[Capability]] = frozenset()
    spec_options: ClassVar[tuple[str, ...]] = ()

    def __init__(self, params: Any, vehicle: VehicleParams, grid: GridMap,
                 control_period: float | None = None,
                 current: tuple[float, float] = (0.0, 0.0)) -> None:  # fmt: skip
        self.params = params
        self.vehicle = vehicle
        self.grid = grid
        self.control_period = control_period
        self.current = (float(current[0]), float(current[1]))
        self.setup()

    def setup(self) -> None:
        """Build the controller's parts from the stored arguments (default: none)."""


def capabilities_of(controller: Any) -> frozenset[Capability]:
    """The capabilities a controller (class or instance) declares (none if it declares none).

    >>> sorted(str(c) for c in capabilities_of(CONTROLLERS.get("dwa")))
    ['colregs', 'margins', 'predictor', 'progress', 'timed_path']
    """
    return frozenset(getattr(controller, "capabilities", frozenset()))


def check_options(cls: Any, options: Mapping[str, Any], where: str) -> None:
    """Validate a scenario's constructor ``options`` for controller class ``cls`` (its
    classmethod ``check_options(options, where)`` if it declares one; errors name
    ``where.key``)."""
    check = getattr(cls, "check_options", None)
    if check is not None:
        check(options, where)


CONTROLLERS = Registry(
    "controller",
    {
        # name: "module:Class" — kept sorted
        "dwa": "usvplan.control.dwa.controller:DWA",
        "pure_pursuit": "usvplan.control.pure_pursuit:PurePursuit",
    },
)


def make_controller(
    spec: str | Mapping[str, Any],
    vehicle: VehicleParams,
    grid: GridMap,
    *,
    control_period: float | None = None,
    current: tuple[float, float] = (0.0, 0.0),
    where: str = "controller",
    **options: Any,
) -> Controller:
    """A controller from ``name`` or ``{"type": name, **params}`` (see :data:`CONTROLLERS`).

    ``params`` may also be a ready ``Params`` instance under the key ``"params"``;
    the keys the class lists in ``spec_options`` (e.g. the DWA's ``critics``) and
    ``options`` go to the constructor.

    >>> import numpy as np
    >>> grid = GridMap(np.zeros((5, 5), bool))
    >>> make_controller({"type": "dwa", "v_samples": 5}, VehicleParams(), grid).params.v_samples
    5
    """
    if isinstance(spec, str):
        spec = {"type": spec}
    if not isinstance(spec, Mapping) or "type" not in spec:
        raise ParameterError(f"{where}: expected a name or a mapping with 'type', got {spec!r}")
    cls = CONTROLLERS.get(spec["type"])
    rest, given = split_spec(cls, {k: v for k, v in spec.items() if k not in ("type", "params")})
    params = spec.get("params") or from_mapping(cls.Params, rest, where)
    options = {**given, **options}
    return cls(params, vehicle, grid, control_period=control_period, current=current, **options)


def split_spec(cls: Any, spec: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(parameters, options)`` of a controller spec without ``type``: the keys ``cls``
    lists in ``spec_options`` go to its constructor. An option that is also a ``Params``
    field (the DWA's ``predictor: {type: constant_turn, window: 2.0}``) leaves its
    name there, so that the parameters still say which part was chosen.

    >>> split_spec(CONTROLLERS.get("dwa"), {"dt": 0.2, "predictor": {"type": "constant_turn"}})
    ({'dt': 0.2, 'predictor': 'constant_turn'}, {'predictor': {'type': 'constant_turn'}})
    """
    names = getattr(cls, "spec_options", ())
    options = {k: spec[k] for k in names if k in spec}
    params = {k: v for k, v in spec.items() if k not in options}
    fields = {f.name for f in dataclasses.fields(cls.Params)}
    for key, value in options.items():
        if key in fields:
            params[key] = spec_type(value)
    return params, options
