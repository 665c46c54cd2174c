"""COLREGs distances and times that scale with the ships, from a 4 m USV to a 300 m ship.

Every range and time threshold of the classification, the cost and the judge is
derived, unless given explicitly, from own ship (length ``L``, service speed ``U``,
tactical diameter ``D_T``) and each target (length ``L_t``, speed ``U_t``). Two
scales enter:

* the **manoeuvring time** ``tau = D_T / U`` [s]: the time own ship takes to sail
  its tactical diameter, i.e. to make a large alteration of course and settle on
  it. ``D_T`` defaults to ``5 L``, the upper limit of the IMO *Standards for ship
  manoeuvrability* (resolution MSC.137(76), 2002, 5.3.1: tactical diameter under 5
  ship lengths, advance under 4.5 lengths); a ship with its own turning circle
  test gives ``tactical_diameter``. A 4 m USV at 2 m/s has ``tau = 10 s``; a 122 m
  ferry at 10 kn 119 s; a 300 m ship at 15 kn 195 s.
* the **passing distance** ``safe_dcpa`` [m], per target: the largest of
  ``5 L_t`` (ship lengths), twice the starboard semi-axis of the target's ship
  domain (Kijima & Furukawa 2003, speed dependent, :mod:`usvplan.colregs.domain`:
  passing abeam at twice the domain's half-width leaves one domain width of water)
  and, for a large own ship, ``1 nm`` (the passing distance of open-sea practice:
  Coldwell 1983, "Marine traffic behaviour in restricted waters", J. Navigation
  36(3), found ships passing at up to about 1 nm; Goodwin 1975, "A statistical
  study of ship domains", J. Navigation 28(3), about 0.7-0.85 nm ahead and to
  starboard in open sea). The nautical-mile floor fades in linearly from
  ``0`` at ``L = 20 m`` to full at ``L = 100 m`` (a small craft among small craft
  passes at its own scale; this ramp is our choice, not from a source).

From these (the constants chosen so that the 4 m USV at 2 m/s among 10 m targets gets
exactly the thresholds the shipped Imazu and random-encounter results were tuned
with; times in units of ``tau``, so that a ship with the same turning in its own
terms gets the same encounter in its own terms):

=================  =====================================  ==========  ==============
threshold          rule                                   4 m USV     300 m, 15 kn
=================  =====================================  ==========  ==============
``risk_dcpa``      ``1.2 safe_dcpa``                       60 m        2761 m
``safe_dcpa``      (above)                                 50 m        2301 m (1.2 nm)
``act_dcpa``       ``0.8 safe_dcpa``                       40 m        1840 m
``clear_range``    ``2 safe_dcpa``                         100 m       4601 m
``domain_buffer``  ``0.4 safe_dcpa``                       20 m        920 m
``risk_tcpa``      ``18 tau``                              180 s       3499 s (58 min)
``detect_range``   ``(U + max(U, U_t)) 5/6 risk_tcpa``     600 m       45.0 km (24 nm)
``act_tcpa``       ``7.5 tau``                             75 s        1458 s (24 min)
``act_time``       ``1.2 act_tcpa`` (judge)                90 s        1750 s
``min_lead``       ``risk_tcpa / 6`` (judge)               30 s        583 s
``crossing_hold``  ``0.8 act_tcpa``                        60 s        1166 s
``hold_time``      ``tau / 2``                             5 s         97 s
``pass_give``      ``0.5 nm`` x ramp (judge, give way)     0 m         926 m
``pass_stand``     ``0.25 nm`` x ramp (judge, stand on)    0 m         463 m
=================  =====================================  ==========  ==============

(The 300 m column is against a 300 m target at 15 kn.) With the IMO's upper bound of
``5 L`` for the tactical diameter the times of a 300 m ship are long: ship practice
assesses risk at 6-12 nm and acts with 10-30 min to the CPA (ARPA practice; Lenart
1983, "Collision threat parameters for a new radar display and plot technique",
J. Navigation 36(3)). A ship's own turning circle shortens them: a 300 m ship with
``D_T = 3 L`` (``tactical_diameter=900``) gets ``tau = 117 s``, risk at 35 min, the
stand-on action at 15 min. The judge's passing distances are the "half a mile when
giving way or head-on, a quarter of a mile when standing on" of the industry's test
situations quoted in issue 21; the stand-on vessel's action point ``act_tcpa`` is a
number of manoeuvring times: the room own ship needs to act itself when the other
does not (rule 17(a)(ii), (b)).

Explicit values in :class:`~usvplan.colregs.encounter.ColregsParams`,
:class:`~usvplan.colregs.cost.CostParams` or
:class:`~usvplan.colregs.judge.JudgeParams` override the derived ones (a ``None``
field is derived).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from usvplan.colregs.domain import domain_axes
from usvplan.errors import ParameterError
from usvplan.params import Params, param

__all__ = [
    "KNOT",
    "NAUTICAL_MILE",
    "OwnShip",
    "Thresholds",
    "manoeuvre_time",
    "resolve",
    "si_keys",
    "thresholds",
]

NAUTICAL_MILE = 1852.0  #: [m]
KNOT = NAUTICAL_MILE / 3600.0  #: [m/s]

_TACTICAL_LENGTHS = 5.0  # MSC.137(76) 5.3.1: tactical diameter < 5 L
_PASS_LENGTHS = 5.0
_PASS_DOMAIN = 2.0
_PASS_NM = 1.0
_JUDGE_GIVE_NM, _JUDGE_STAND_NM = 0.5, 0.25
_SHIP_FROM, _SHIP_FULL = 20.0, 100.0  # [m] the nautical-mile floors fade in between


@dataclasses.dataclass(frozen=True)
class OwnShip(Params):
    """Own ship as the thresholds see it (SI). ``None``: from the run (service speed)."""

    own_length: float = param(4.0, unit="m", low=0.0, low_open=True, doc="own hull length")
    own_speed: float | None = param(
        None, unit="m/s", low=0.0, low_open=True,
        doc="own service speed for the thresholds (None: the speed given with own state)",
    )  # fmt: skip
    tactical_diameter: float | None = param(
        None, unit="m", low=0.0, low_open=True,
        doc="own tactical diameter (None: 5 own lengths, MSC.137(76))",
    )  # fmt: skip


class Thresholds(NamedTuple):
    """Derived thresholds; the distances are ``(K,)`` arrays (per target), times floats."""

    risk_dcpa: np.ndarray  #: [m] rule 7: risk of collision below
    safe_dcpa: np.ndarray  #: [m] the CPA a give-way vessel opens
    act_dcpa: np.ndarray  #: [m] the stand-on vessel acts below (with act_tcpa)
    clear_range: np.ndarray  #: [m] past and clear beyond
    domain_buffer: np.ndarray  #: [m] soft gap kept outside a ship domain
    detect_range: np.ndarray  #: [m] an encounter starts within
    risk_tcpa: float  #: [s] risk if 0 < TCPA below
    act_tcpa: float  #: [s] the stand-on vessel acts with the CPA nearer than this
    act_time: float  #: [s] judge: the stand-on vessel may act this long before the CPA
    min_lead: float  #: [s] judge: the give-way vessel acts at least this long before
    crossing_hold: float  #: [s] the critic's port veto after a crossing
    hold_time: float  #: [s] an end condition holds this long
    pass_give: float  #: [m] judge: least passing distance giving way / head-on
    pass_stand: float  #: [m] judge: least passing distance standing on


def manoeuvre_time(
    own_length: float, own_speed: float, tactical_diameter: float | None = None
) -> float:
    """``tau = D_T / U`` [s]: own ship sailing its tactical diameter (default ``5 L``).

    >>> manoeuvre_time(4.0, 2.0), round(manoeuvre_time(300.0, 15 * KNOT), 1)
    (10.0, 194.4)
    """
    diameter = _TACTICAL_LENGTHS * own_length if tactical_diameter is None else tactical_diameter
    return float(diameter) / max(float(own_speed), 1e-6)


def _ship_ramp(own_length: float) -> float:
    return min(1.0, max(0.0, (own_length - _SHIP_FROM) / (_SHIP_FULL - _SHIP_FROM)))


def thresholds(
    own_length: float,
    own_speed: float,
    tgt_length: Any,
    tgt_speed: Any,
    *,
    tactical_diameter: float | None = None,
) -> Thresholds:
    """The COLREGs thresholds for own ship among targets (module docs; SI).

    Parameters
    ----------
    own_length, own_speed : float
        Own length [m] and service speed [m/s].
    tgt_length, tgt_speed : array_like, shape (K,)
        Targets' lengths [m] and speeds [m/s].
    tactical_diameter : float, optional
        Own tactical diameter [m] (default ``5 * own_length``).

    Examples
    --------
    The shipped USV scale (4 m at 2 m/s, a 10 m target at 2 m/s), and a 122 m ferry
    at 10 kn meeting a 50 m ship at 10 kn:

    >>> th = thresholds(4.0, 2.0, [10.0], [2.0])
    >>> [float(v[0]) for v in (th.safe_dcpa, th.risk_dcpa, th.detect_range)], th.risk_tcpa
    ([50.0, 60.0, 600.0], 180.0)
    >>> th = thresholds(122.0, 10 * KNOT, [50.0], [10 * KNOT])
    >>> round(float(th.safe_dcpa[0])), round(th.risk_tcpa / 60, 1), round(th.pass_give)
    (1852, 35.6, 926)
    """
    length = np.asarray(tgt_length, dtype=float).reshape(-1)
    speed = np.broadcast_to(np.asarray(tgt_speed, dtype=float).reshape(-1), length.shape)
    tau = manoeuvre_time(own_length, own_speed, tactical_diameter)
    ramp = _ship_ramp(float(own_length))
    starboard = domain_axes(length, speed)[..., 2]
    safe = np.maximum.reduce([
        _PASS_LENGTHS * length, _PASS_DOMAIN * starboard,
        np.full(length.shape, _PASS_NM * NAUTICAL_MILE * ramp),
    ])  # fmt: skip
    risk_tcpa = 18.0 * tau
    act_tcpa = 7.5 * tau
    closing = float(own_speed) + np.maximum(float(own_speed), speed)
    return Thresholds(
        risk_dcpa=1.2 * safe, safe_dcpa=safe, act_dcpa=0.8 * safe, clear_range=2.0 * safe,
        domain_buffer=0.4 * safe, detect_range=closing * risk_tcpa * 5.0 / 6.0,
        risk_tcpa=risk_tcpa, act_tcpa=act_tcpa, act_time=1.2 * act_tcpa,
        min_lead=risk_tcpa / 6.0, crossing_hold=0.8 * act_tcpa, hold_time=0.5 * tau,
        pass_give=_JUDGE_GIVE_NM * NAUTICAL_MILE * ramp,
        pass_stand=_JUDGE_STAND_NM * NAUTICAL_MILE * ramp,
    )  # fmt: skip


def resolve(params: Any, own_speed: float, tgt_length: Any, tgt_speed: Any) -> Thresholds:
    """:func:`thresholds` for ``params`` (an :class:`OwnShip`), explicit fields overriding.

    ``own_speed`` [m/s] is used where ``params.own_speed`` is ``None``. Any field of
    ``params`` named as a threshold and not ``None`` replaces the derived value
    (broadcast to the targets for the distances).

    >>> from usvplan.colregs.encounter import ColregsParams
    >>> resolve(ColregsParams(risk_dcpa=80.0), 2.0, [10.0, 20.0], [2.0, 2.0]).risk_dcpa.tolist()
    [80.0, 80.0]
    """
    speed = params.own_speed if params.own_speed is not None else own_speed
    th = thresholds(params.own_length, speed, tgt_length, tgt_speed,
                    tactical_diameter=params.tactical_diameter)  # fmt: skip
    given = {}
    for name in Thresholds._fields:
        value = getattr(params, name, None)
        if value is None:
            continue
        current = getattr(th, name)
        given[name] = np.full(current.shape, float(value)) if isinstance(
            current, np.ndarray) else float(value)  # fmt: skip
    return th._replace(**given) if given else th


_EDGE_UNITS = {"_nm": NAUTICAL_MILE, "_kn": KNOT}


def si_keys(spec: Mapping[str, Any], where: str) -> dict[str, Any]:
    """``spec`` with its nautical-mile and knot keys in SI: ``safe_dcpa_nm: 1`` becomes
    ``safe_dcpa: 1852.0``, ``own_speed_kn: 10`` ``own_speed: 5.144...`` (the file's edge).

    Raises :class:`~usvplan.errors.ParameterError` naming ``where.key`` for a value
    that is not a number or a key given in both units.

    >>> si_keys({"type": "colregs", "safe_dcpa_nm": 0.5, "own_speed_kn": 10}, "critic")
    {'type': 'colregs', 'safe_dcpa': 926.0, 'own_speed': 5.144444444444445}
    """
    out: dict[str, Any] = {}
    for key, value in spec.items():
        suffix = key[-3:] if isinstance(key, str) else ""
        if suffix not in _EDGE_UNITS:
            out[key] = value
            continue
        name = key[:-3]
        if name in spec:
            raise ParameterError(f"{where}.{key}: give {name} or {key}, not both")
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise ParameterError(f"{where}.{key}: expected a finite number, got {value!r}")
        out[name] = float(value) * _EDGE_UNITS[suffix]
    return out
