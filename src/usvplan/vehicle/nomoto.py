"""Ship steering and speed response: Nomoto's first-order model, from the IMO manoeuvring standards.

Nomoto's first-order steering model (K. Nomoto, T. Taguchi, K. Honda & S. Hirano,
1957, "On the steering qualities of ships", International Shipbuilding Progress 4)
relates the yaw rate ``r`` to the rudder angle ``delta``:

    ``T dr/dt + r = K delta``

with the gain ``K`` [1/s] and the time constant ``T`` [s]; in Nomoto's non-dimensional
form ``K' = K L / U``, ``T' = T U / L``, so that a ship of the same form at another
length or speed has ``K ~ U / L`` and ``T ~ L / U``. The surge speed follows a first
order response ``T_u du/dt + u = u_cmd`` (speed changes by the engine take a time of
the order of the stopping time).

:func:`from_manoeuvres` derives ``K``, ``T`` and ``T_u`` from the three figures of a
ship's manoeuvring trials, as the IMO *Standards for ship manoeuvrability*
(resolution MSC.137(76), 2002) define them and bound them for ships of 100 m and more:

* the **tactical diameter** ``D_T`` of the turning circle at hard-over rudder
  (35 deg; standard: under 5 L). The steady turn has ``r = K delta_max`` and a radius
  ``U / r``; we take the steady diameter as ``0.9 D_T`` (the tactical diameter includes
  the transfer of the first 180 deg, somewhat larger than the steady circle), so
  ``K = U / (0.45 D_T delta_max)``;
* the **initial turning ability**: the track reach ``s_10`` by the time the heading has
  changed by 10 deg after 10 deg of rudder (standard: under 2.5 L). The first-order
  heading after a rudder step is ``K delta (t - T (1 - exp(-t / T)))``; ``T`` is the value
  for which it reaches 10 deg at ``t = s_10 / U`` (solved by bisection);
* the **stopping** track reach ``s_stop`` (crash stop; standard: under 15 L, 20 L for
  large ships): a first-order speed response from ``U`` to rest covers ``U T_u``, so
  ``T_u = s_stop / U``.

The simulator and the DWA use a rate-limited kinematic vehicle
(:mod:`usvplan.vehicle.model`). :func:`vehicle_limits` maps a ship onto it: the yaw
rate bound ``K delta_max``, the yaw acceleration ``K delta_max / (2 T)``, the surge
acceleration ``U / (2 T_u)`` (a constant deceleration
that stops the ship in its crash-stop reach ``U T_u``, as the first-order response
does). The ramp to the hard-over yaw rate then takes ``2 T`` and lags the steady
turn by ``K delta_max T`` in heading, exactly as the first-order response does
(whose lag ``r (t - T (1 - exp(-t / T)))`` short of ``r t`` tends to ``r T``): the
two turn the ship onto the same steady circle at the same place; in between their
headings differ by at most ``0.17 K delta_max T`` (for the ferry preset 5.5 deg).
:func:`turn_heading` gives either for comparison (tests compare the two).

:data:`SHIP_PRESETS` are typical ships of their type within the IMO limits (our
round figures, not any one ship's trials): give a ship's own trial figures where
known. In a scenario: ``vehicle: {ship: ferry}`` (or ``{ship: {length: .., speed_kn:
.., tactical_diameter: .., ...}}``); keys given beside it override the limits.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from usvplan.errors import ParameterError
from usvplan.params import Params, from_mapping, param

__all__ = [
    "SHIP_PRESETS",
    "NomotoShip",
    "from_manoeuvres",
    "rudder_step_heading",
    "ship_named",
    "turn_heading",
    "vehicle_limits",
]

_KNOT = 1852.0 / 3600.0
_HARD_OVER = math.radians(35.0)  # SOLAS II-1/29: 35 deg either side


@dataclasses.dataclass(frozen=True)
class NomotoShip(Params):
    """A ship's size, service speed and manoeuvring trial figures (SI; distances [m])."""

    length: float = param(122.0, unit="m", low=1.0, high=500.0, doc="length")
    beam: float = param(20.0, unit="m", low=0.1, high=80.0, doc="beam")
    speed: float = param(5.144, unit="m/s", low=0.1, high=30.0, doc="service speed")
    tactical_diameter: float = param(
        366.0, unit="m", low=0.0, low_open=True, doc="turning circle at hard-over (< 5 L)"
    )
    initial_turning: float = param(
        183.0, unit="m", low=0.0, low_open=True, doc="track reach to 10 deg after 10 deg rudder"
    )
    stopping: float = param(976.0, unit="m", low=0.0, low_open=True, doc="crash-stop track reach")
    rudder_max: float = param(
        _HARD_OVER, unit="rad", low=0.0, low_open=True, high=math.pi / 2, doc="hard-over rudder"
    )

    def _check(self) -> None:
        # the first-order model reaches 10 deg at the earliest when T -> 0
        k = self.speed / (0.45 * self.tactical_diameter * self.rudder_max)
        earliest = self.speed / k  # heading K delta t reaches delta at t = 1 / K
        if self.initial_turning <= earliest:
            raise ParameterError(
                f"initial_turning: must exceed {earliest:.1f} m (the reach at which a "
                f"ship with this turning circle makes 10 deg without any lag), got "
                f"{self.initial_turning}"
            )


#: Typical ships (length [m], beam [m], speed [kn], D_T / L, initial turning / L,
#: stopping / L): within MSC.137(76)'s 5 L, 2.5 L and 15 L.
_TYPICAL = {
    "workboat": (30.0, 8.0, 10.0, 2.5, 1.0, 5.0),
    "coaster": (90.0, 14.0, 12.0, 3.0, 1.8, 7.0),
    "ferry": (122.0, 20.0, 10.0, 3.0, 1.5, 8.0),
    "bulk_carrier": (225.0, 32.0, 14.0, 3.3, 2.2, 11.0),
    "tanker": (250.0, 44.0, 14.0, 3.2, 2.2, 12.0),
    "container": (300.0, 40.0, 15.0, 3.5, 2.0, 12.0),
}
SHIP_PRESETS: dict[str, NomotoShip] = {
    name: NomotoShip(length=lg, beam=b, speed=round(kn * _KNOT, 3), tactical_diameter=dt * lg,
                     initial_turning=it * lg, stopping=st * lg)
    for name, (lg, b, kn, dt, it, st) in _TYPICAL.items()
}  # fmt: skip


def ship_named(spec: str | Mapping[str, Any], where: str = "vehicle.ship") -> NomotoShip:
    """A preset by name, or a mapping of :class:`NomotoShip` keys (``speed_kn`` for knots).

    >>> ship_named("ferry").length, round(ship_named({"speed_kn": 10}).speed, 3)
    (122.0, 5.144)
    """
    if isinstance(spec, str):
        if spec not in SHIP_PRESETS:
            raise ParameterError(
                f"{where}: expected one of {', '.join(SHIP_PRESETS)}, got {spec!r}"
            )
        return SHIP_PRESETS[spec]
    if not isinstance(spec, Mapping):
        raise ParameterError(f"{where}: expected a preset name or a mapping, got {spec!r}")
    data = dict(spec)
    if "speed_kn" in data:
        if "speed" in data:
            raise ParameterError(f"{where}.speed_kn: give speed or speed_kn, not both")
        knots = data.pop("speed_kn")
        if isinstance(knots, bool) or not isinstance(knots, int | float):
            raise ParameterError(f"{where}.speed_kn: expected a number, got {knots!r}")
        data["speed"] = float(knots) * _KNOT
    return from_mapping(NomotoShip, data, where)


def rudder_step_heading(k: float, t_const: float, rudder: float, t: float) -> float:
    """Heading change [rad] at ``t`` [s] after a rudder step ``rudder`` [rad] (first order).

    >>> round(rudder_step_heading(0.1, 10.0, 0.2, 1e6) / 1e6, 6)  # the steady rate K delta
    0.02
    """
    if t_const <= 0.0:
        return k * rudder * t
    return k * rudder * (t - t_const * (1.0 - math.exp(-t / t_const)))


def from_manoeuvres(ship: NomotoShip) -> tuple[float, float, float]:
    """``(K [1/s], T [s], T_u [s])`` of ``ship`` (module docs).

    >>> k, t, tu = from_manoeuvres(SHIP_PRESETS["ferry"])
    >>> round(k * 122 / 5.144, 2), round(t * 5.144 / 122, 2), round(tu)  # K', T', T_u
    (1.21, 0.8, 190)
    """
    k = ship.speed / (0.45 * ship.tactical_diameter * ship.rudder_max)
    t10 = ship.initial_turning / ship.speed
    ten = math.radians(10.0)
    lo, hi = 0.0, 1.0
    while rudder_step_heading(k, hi, ten, t10) > ten:  # grow until 10 deg comes too late
        hi *= 2.0
        if hi > 1e7:  # unreachable given the check in NomotoShip
            raise ParameterError("initial_turning: no time constant reaches it")
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if rudder_step_heading(k, mid, ten, t10) > ten else (lo, mid)
    return k, 0.5 * (lo + hi), ship.stopping / ship.speed


def vehicle_limits(ship: NomotoShip) -> dict[str, float]:
    """The ``vehicle:`` keys of the rate-limited vehicle for ``ship`` (degrees as in files).

    >>> lim = vehicle_limits(SHIP_PRESETS["container"])
    >>> lim["robot_radius"], round(lim["max_yaw_rate_deg"], 3), round(lim["a_v_max"], 4)
    (150.0, 0.936, 0.0083)
    """
    k, t_const, t_u = from_manoeuvres(ship)
    r_max = k * ship.rudder_max
    return {
        "robot_radius": 0.5 * ship.length,
        "v_max": ship.speed,
        "max_yaw_rate_deg": math.degrees(r_max),
        "max_yaw_accel_deg": math.degrees(r_max / (2.0 * t_const)),
        "a_v_max": ship.speed / (2.0 * t_u),  # U^2 / (2 a) = U T_u: stops in s_stop
    }


def turn_heading(ship: NomotoShip, t: float, *, rate_limited: bool = False) -> float:
    """Heading change [rad] ``t`` [s] after hard-over rudder: first order, or the
    rate-limited ramp of :func:`vehicle_limits` (what the simulator and the DWA use).

    >>> ship = SHIP_PRESETS["tanker"]
    >>> exact, ramp = turn_heading(ship, 120.0), turn_heading(ship, 120.0, rate_limited=True)
    >>> round(math.degrees(exact)), round(math.degrees(ramp))
    (73, 61)
    """
    k, t_const, _ = from_manoeuvres(ship)
    if not rate_limited:
        return rudder_step_heading(k, t_const, ship.rudder_max, t)
    r_max = k * ship.rudder_max
    ramp = 2.0 * t_const  # the time to the hard-over yaw rate at vehicle_limits' rate
    if t <= ramp:
        return 0.5 * r_max / ramp * t * t
    return r_max * (t - t_const)
