"""Encounter classification of COLREG rules 13-15, own ship's role, and a stateful tracker.

The rules (COLREG 1972, IMO; the text as amended):

* **Rule 13 (overtaking).** "A vessel shall be deemed to be overtaking when coming up
  with another vessel from a direction more than 22.5 degrees abaft her beam", i.e.
  from the other's stern sector of ``2 x 67.5 = 135`` deg. The overtaking vessel keeps
  out of the way; the situation lasts "until she is finally past and clear" (13(d)).
* **Rule 14 (head-on).** Two power-driven vessels "meeting on reciprocal or nearly
  reciprocal courses": each alters course to starboard. "Nearly" is not quantified by
  the rules; the literature uses sectors of +-6 deg (the width of a masthead light
  pair seen in line, Tam & Bucknall 2010, J. Navigation 63(2)) to +-10 deg and more
  (Woerner 2016, MIT thesis; Woerner, Benjamin, Novitzky & Leonard 2019, Autonomous
  Robots 43). We take 10 deg for both the target's bearing off the bow and the
  course difference from reciprocal, as parameters.
* **Rule 15 (crossing).** "The vessel which has the other on her own starboard side
  shall keep out of the way" (give way); the other stands on (rule 17).

Classification (:func:`classify`) is from own ship's point of view, per target, from
the present geometry; it is applied only where a risk of collision exists (rule 7: a
DCPA below ``risk_dcpa`` within ``risk_tcpa``). :class:`EncounterTracker` adds the
memory that the rules imply: once an encounter starts, its type and own ship's role
are kept until it ends (a crossing does not become overtaking because the give-way
vessel turned; rule 13(d)); it starts and ends with separate thresholds (hysteresis).

Codes are small integers so that arrays of them enter vectorised cost functions.
"""

from __future__ import annotations

import dataclasses
import math
from enum import IntEnum

import numpy as np

from usvplan.colregs.geometry import aspect, cpa_tcpa, relative_bearing, velocity, wrap_pi
from usvplan.colregs.scaling import OwnShip, resolve
from usvplan.params import param

__all__ = [
    "ColregsParams",
    "Encounter",
    "EncounterRecord",
    "EncounterTracker",
    "Role",
    "classify",
]


class Encounter(IntEnum):
    """Encounter type of one target, from own ship's point of view."""

    NONE = 0  #: no risk of collision (or not yet / no longer an encounter)
    HEAD_ON = 1  #: rule 14
    CROSSING = 2  #: rule 15
    OVERTAKING = 3  #: rule 13, own ship overtakes the target
    OVERTAKEN = 4  #: rule 13, the target overtakes own ship


class Role(IntEnum):
    """Own ship's duty toward one target."""

    NONE = 0
    GIVE_WAY = 1  #: rules 13, 14 (both vessels), 15, 16
    STAND_ON = 2  #: rule 17


_DEG = math.pi / 180.0


@dataclasses.dataclass(frozen=True)
class ColregsParams(OwnShip):
    """Thresholds of the classification and the tracker (SI; angles in radians).

    Sector and course defaults are the rules' own numbers where the rules give one
    (22.5 deg abaft the beam), otherwise the literature's (module docs). Range and
    time thresholds are ``None`` by default: derived per target from own ship
    (``own_length``, ``own_speed``, ``tactical_diameter``) and the target's length and
    speed (:mod:`usvplan.colregs.scaling`); a number given overrides.
    """

    abaft_beam: float = param(
        22.5 * _DEG, unit="rad", low=0.0, high=math.pi / 2, doc="rule 13: overtaking sector "
        "starts this far abaft the beam (stern sector half-width = pi/2 - this)",
    )  # fmt: skip
    head_on_bearing: float = param(
        10 * _DEG,
        unit="rad",
        low=0.0,
        high=math.pi / 2,
        doc="rule 14: target within this of own bow",
    )
    head_on_course: float = param(
        10 * _DEG, unit="rad", low=0.0, high=math.pi / 2,
        doc="rule 14: courses within this of reciprocal",
    )  # fmt: skip
    risk_dcpa: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="rule 7: risk if DCPA below (None: derived)"
    )
    risk_tcpa: float | None = param(
        None, unit="s", low=0.0, low_open=True, doc="risk if 0 < TCPA below (None: derived)"
    )
    detect_range: float | None = param(
        None, unit="m", low=0.0, low_open=True,
        doc="an encounter starts only within this range (None: derived)",
    )  # fmt: skip
    clear_range: float | None = param(
        None, unit="m", low=0.0, low_open=True,
        doc="an encounter ends past CPA beyond this range (None: derived)",
    )  # fmt: skip
    hold_time: float | None = param(
        None, unit="s", low=0.0, doc="an end condition must hold this long (None: derived)"
    )


def _lengths(tgt_length: object, count: int, ps: ColregsParams) -> np.ndarray:
    """Target lengths [m]; unknown ones (``None``) count as own ship's length."""
    if tgt_length is None:
        return np.full(count, ps.own_length)
    return np.broadcast_to(np.asarray(tgt_length, dtype=float).reshape(-1), (count,))


def classify(
    own: tuple[float, float, float, float],
    tgt_xy: np.ndarray,
    tgt_course: np.ndarray,
    tgt_speed: np.ndarray,
    params: ColregsParams | None = None,
    *,
    require_risk: bool = True,
    tgt_length: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Encounter type and own ship's role toward each target, from the present geometry.

    Parameters
    ----------
    own : (x, y, psi, u)
        Own ship's position [m], heading [rad, CCW from east] and speed [m/s]
        (course taken equal to heading).
    tgt_xy : array_like, shape (K, 2)
    tgt_course, tgt_speed : array_like, shape (K,)
        Targets' positions [m], courses [rad] and speeds [m/s].
    params : ColregsParams, optional
    require_risk : bool
        If true (default), targets without a risk of collision (DCPA >= ``risk_dcpa``,
        TCPA outside ``(0, risk_tcpa]`` or range beyond ``detect_range``) are
        ``Encounter.NONE``.
    tgt_length : array_like, shape (K,), optional
        Targets' lengths [m] for the derived thresholds (default: own length).

    Returns
    -------
    kind : numpy.ndarray of int, shape (K,)
        :class:`Encounter` codes.
    role : numpy.ndarray of int, shape (K,)
        :class:`Role` codes.

    Examples
    --------
    Own ship heading north at 2 m/s; one target dead ahead heading south, one on the
    starboard bow heading west, one on the port bow heading east, one slower ahead:

    >>> ps = ColregsParams()
    >>> north, south, west, east = np.pi / 2, -np.pi / 2, np.pi, 0.0
    >>> k, r = classify((0, 0, north, 2.0), [[0, 300], [150, 150], [-150, 150], [0, 50]],
    ...                 [south, west, east, north], [2.0, 2.0, 2.0, 0.5], ps)
    >>> [Encounter(c).name for c in k]
    ['HEAD_ON', 'CROSSING', 'CROSSING', 'OVERTAKING']
    >>> [Role(c).name for c in r]
    ['GIVE_WAY', 'GIVE_WAY', 'STAND_ON', 'GIVE_WAY']
    """
    ps = params or ColregsParams()
    x, y, psi, u = (float(v) for v in own)
    tgt_xy = np.atleast_2d(np.asarray(tgt_xy, dtype=float))
    course = np.asarray(tgt_course, dtype=float).reshape(-1)
    speed = np.asarray(tgt_speed, dtype=float).reshape(-1)
    own_xy = np.array([x, y])
    bearing = relative_bearing(own_xy, psi, tgt_xy)  # target seen from own bow
    seen_by_target = aspect(own_xy, tgt_xy, course)  # own ship seen from target's bow
    stern_half = math.pi / 2 - ps.abaft_beam  # half-width of the stern sector (67.5 deg)
    own_abaft_target = np.abs(wrap_pi(seen_by_target - math.pi)) < stern_half
    target_abaft_own = np.abs(wrap_pi(bearing - math.pi)) < stern_half
    ahead = np.abs(wrap_pi(bearing)) <= ps.head_on_bearing
    reciprocal = np.abs(wrap_pi(course - psi - math.pi)) <= ps.head_on_course
    starboard = (bearing > 0.0) & (bearing < math.pi)

    dcpa, tcpa = cpa_tcpa(own_xy, velocity(psi, u), tgt_xy, velocity(course, speed))
    rng = np.hypot(*(tgt_xy - own_xy).T)
    closing = tcpa > 0.0

    kind = np.full(len(course), Encounter.CROSSING, dtype=np.int64)
    # Order matters only where sectors overlap; overtaking is decided first (rule 13(a)
    # "notwithstanding anything contained in the Rules of Part B, Sections I and II").
    head_on = ahead & reciprocal
    kind[head_on] = Encounter.HEAD_ON
    kind[target_abaft_own & ~head_on] = Encounter.OVERTAKEN
    kind[own_abaft_target & ~head_on] = Encounter.OVERTAKING
    role = np.where(starboard, Role.GIVE_WAY, Role.STAND_ON).astype(np.int64)
    role[kind == Encounter.HEAD_ON] = Role.GIVE_WAY
    role[kind == Encounter.OVERTAKING] = Role.GIVE_WAY
    role[kind == Encounter.OVERTAKEN] = Role.STAND_ON
    if require_risk:
        th = resolve(ps, u, _lengths(tgt_length, len(course), ps), speed)
        risk = closing & (dcpa < th.risk_dcpa) & (tcpa <= th.risk_tcpa) & (rng <= th.detect_range)
        kind[~risk] = Encounter.NONE
        role[~risk] = Role.NONE
    return kind, role


@dataclasses.dataclass
class EncounterRecord:
    """One encounter as the tracker saw it (times [s], distances [m], angles [rad])."""

    target: int | str
    kind: Encounter
    role: Role
    t_start: float
    dcpa_start: float
    tcpa_start: float
    own_course_start: float
    t_end: float | None = None
    min_range: float = math.inf

    def to_dict(self) -> dict:
        """Plain values for ``summary.json`` (names for codes, degrees for the course)."""
        return {
            "vessel": self.target,
            "type": self.kind.name.lower(),
            "role": self.role.name.lower(),
            "t_start": round(self.t_start, 3),
            "dcpa_at_detection": round(self.dcpa_start, 3),
            "tcpa_at_detection": round(self.tcpa_start, 3),
            "own_course_start_deg": round(math.degrees(self.own_course_start), 3),
            "t_end": None if self.t_end is None else round(self.t_end, 3),
            "min_range": round(self.min_range, 3),
        }


class EncounterTracker:
    """Encounters that persist: classified once at their start, kept until they end.

    Call :meth:`update` every control step with the present own state and targets
    (targets identified by ``ids``, stable across steps). An encounter **starts** when
    :func:`classify` sees a risk of collision (DCPA < ``risk_dcpa``, 0 < TCPA <=
    ``risk_tcpa``, range <= ``detect_range``); its type, own role, DCPA/TCPA and own
    course at that moment are frozen. It **ends** when, for ``hold_time`` seconds
    without interruption, the vessels are "past and clear" (rule 13(d)): the CPA is
    past (TCPA <= 0) and the range exceeds ``clear_range``; or the range exceeds
    ``detect_range`` (the target went away). A give-way manoeuvre that opens the
    DCPA does *not* end the encounter (the DCPA would fall again on the way back to
    the route, and the role would flip): the start and end tests differ (hysteresis).

    Examples
    --------
    >>> tr = EncounterTracker(ColregsParams(hold_time=0.0))
    >>> kind, role = tr.update(0.0, (0, 0, np.pi / 2, 2.0), ["A"], [[0, 300]], [-np.pi / 2], [2.0])
    >>> Encounter(kind[0]).name, Role(role[0]).name
    ('HEAD_ON', 'GIVE_WAY')
    >>> kind, role = tr.update(200.0, (0, 400, np.pi / 2, 2.0), ["A"], [[0, -100]],
    ...                        [-np.pi / 2], [2.0])
    >>> Encounter(kind[0]).name, tr.records[0].t_end
    ('NONE', 200.0)
    """

    def __init__(self, params: ColregsParams | None = None) -> None:
        self.params = params or ColregsParams()
        self.records: list[EncounterRecord] = []
        self._active: dict[int | str, EncounterRecord] = {}
        self._clear_since: dict[int | str, float] = {}

    def active(self, target: int | str) -> EncounterRecord | None:
        """The running encounter with ``target``, if any."""
        return self._active.get(target)

    def update(
        self,
        t: float,
        own: tuple[float, float, float, float],
        ids: list,
        tgt_xy: np.ndarray,
        tgt_course: np.ndarray,
        tgt_speed: np.ndarray,
        tgt_length: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Advance to time ``t`` [s]; return the (kept) type and role codes per target.

        Parameters as :func:`classify`, plus ``ids`` (one hashable id per target).
        Targets that disappear from ``ids`` end their encounter at ``t``.
        """
        ps = self.params
        tgt_xy = np.atleast_2d(np.asarray(tgt_xy, dtype=float)).reshape(-1, 2)
        course = np.asarray(tgt_course, dtype=float).reshape(-1)
        speed = np.asarray(tgt_speed, dtype=float).reshape(-1)
        lengths = _lengths(tgt_length, len(course), ps)
        kind_now, role_now = classify(own, tgt_xy, course, speed, ps, tgt_length=lengths)
        th = resolve(ps, float(own[3]), lengths, speed)
        own_xy = np.array([float(own[0]), float(own[1])])
        dcpa, tcpa = cpa_tcpa(
            own_xy, velocity(float(own[2]), float(own[3])), tgt_xy, velocity(course, speed)
        )
        rng = np.hypot(*(tgt_xy - own_xy).T)
        kind = np.zeros(len(ids), dtype=np.int64)
        role = np.zeros(len(ids), dtype=np.int64)
        for gone in set(self._active) - set(ids):
            self._finish(gone, t)
        for i, target in enumerate(ids):
            record = self._active.get(target)
            if record is None and kind_now[i] != Encounter.NONE:
                record = EncounterRecord(
                    target, Encounter(int(kind_now[i])), Role(int(role_now[i])), float(t),
                    float(dcpa[i]), float(tcpa[i]), float(own[2]),
                )  # fmt: skip
                self._active[target] = record
                self.records.append(record)
            if record is None:
                continue
            record.min_range = min(record.min_range, float(rng[i]))
            passed = tcpa[i] <= 0.0 and rng[i] > th.clear_range[i]
            if passed or rng[i] > th.detect_range[i]:
                since = self._clear_since.setdefault(target, float(t))
                if t - since >= th.hold_time:
                    self._finish(target, t)
                    continue
            else:
                self._clear_since.pop(target, None)
            kind[i], role[i] = record.kind, record.role
        return kind, role

    def _finish(self, target: int | str, t: float) -> None:
        self._active.pop(target).t_end = float(t)
        self._clear_since.pop(target, None)
