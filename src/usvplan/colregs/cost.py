"""COLREGs cost of DWA candidate trajectories: one pure, vectorised function.

:func:`colregs_cost` scores ``S`` candidate trajectories against ``K`` vessels whose
encounters (type, own role, own course when it started) come from
:class:`~usvplan.colregs.encounter.EncounterTracker`. Lower is better; ``inf``
marks an inadmissible candidate. The terms, per target, are:

``domain`` (every vessel, whatever the encounter)
    Own hull (:func:`~usvplan.colregs.domain.hull_points`) entering the target's ship
    domain at any rollout time, the target predicted at constant velocity, is
    **inadmissible** (closer than ``domain_margin`` to it: the rollout is checked at
    its sample times only); if own hull is already that close or inside, its centre
    going deeper is. A
    soft term ``w_domain * max(0, 1 - d / domain_buffer)`` of the least radial gap
    ``d`` keeps distance.
``cpa`` (give way; stand-on when acting)
    ``w_cpa * max(0, 1 - DCPA_end / safe_dcpa)``: the DCPA if own ship went on from
    the trajectory's end with its end velocity. This is "keep out of the way"
    (rules 8(d), 13, 14, 15, 16): the CPA must open to a safe distance.
``apparent`` (give way, head-on and crossing, before the CPA)
    ``w_apparent * max(0, 1 - alteration / min_alteration)``, alteration = the end
    heading's turn to **starboard** from own course when the encounter started: an
    alteration "large enough to be readily apparent" (rule 8(b)), made as soon as
    the encounter starts (the tracker's start thresholds are the "ample time" of
    rule 8(a)), and held until the CPA is past.
``port`` (give way in head-on and crossing; stand-on in a crossing)
    A turn to port of the course at the start, beyond ``port_tolerance`` and further
    to port than the present heading, is **inadmissible** (rule 14(a): each alters
    to starboard; rule 15 with 16; rule 17(c): the stand-on vessel "shall not alter
    course to port for a vessel on her own port side"). The turn is counted along
    the candidate (:func:`turn_along`: 200 deg to port is not 160 to starboard).
    "Further than now" keeps some candidate admissible whatever the present heading
    if own ship can take off its yaw rate within a step; a ship that cannot has
    ``spare_least_port``. It holds before the
    CPA of the present motion and, after it, while the target is still forward of
    own beam: a vessel on the port bow that closes in again on the way back to the
    route is still one "on her own port side"; one abaft the beam and opening is not.
``astern`` (give way, crossing)
    ``w_astern * clip(0.5 + s / (2 safe_dcpa), 0, 1)``, ``s`` = own ship's position
    at the end-state CPA along the target's course from the target: crossing ahead
    (``s > 0``) costs, passing astern (``s < 0``) does not (rule 15: "avoid crossing
    ahead of the other vessel").
``side`` (head-on)
    ``w_side * clip(0.5 + q / (2 safe_dcpa), 0, 1)``, ``q`` = the target's offset to
    own **starboard** at the end-state CPA: port-to-port passing costs nothing.
``keep`` (stand-on, not yet acting)
    ``w_keep * (min(1, |dpsi| / keep_tolerance) + min(1, |du| / u)) / 2``: keep course
    and speed (rule 17(a)(i)), ``dpsi`` the end heading from the course at the start.
    The stand-on vessel **acts** (rule 17(a)(ii), (b)) when the present DCPA is below
    ``act_dcpa`` and the CPA is less than ``act_tcpa`` ahead: the give-way vessel is
    not keeping out of the way. Acting, ``keep`` is replaced by ``cpa`` (+ ``port`` in a
    crossing), and acting for one vessel drops ``keep`` for the others.
``slow`` (stand-on in a crossing, acting)
    ``w_slow * min(1, end speed / u)``: slacken speed (rule 8(e)); with the give-way
    vessel on own port side a starboard turn alone can put own ship on its course at
    its speed, ahead of it, with no way back to the route. Only where own ship is off
    the other's track to its starboard side by more than the domain's starboard
    semi-axis plus ``domain_buffer`` (a ship slowed nearer is run over by the domain).

Being overtaken (``Encounter.OVERTAKEN``) is stand-on without a side rule; overtaking
(``OVERTAKING``) is give-way with ``cpa`` and ``domain`` only (rule 13: keep out of the
way, either side).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple

import numpy as np

from usvplan.colregs._domain_kernel import HullTrack, VesselDomains, hull_domain_gaps
from usvplan.colregs.domain import (
    DomainParams,
    domain_axes,
    domain_distance,
    hull_local,
    hull_points,
)
from usvplan.colregs.encounter import Encounter, Role
from usvplan.colregs.geometry import cpa_tcpa, velocity, wrap_pi
from usvplan.colregs.scaling import OwnShip, resolve
from usvplan.errors import ParameterError
from usvplan.params import param

__all__ = ["TERMS", "CostParams", "Encounters", "Targets", "colregs_cost", "turn_along"]

# the terms of the cost (module docs), in the order they are summed
TERMS = ("domain", "cpa", "apparent", "port", "astern", "side", "keep", "slow")

_DEG = math.pi / 180.0


class Targets(NamedTuple):
    """The vessels around own ship, now; every field an array of shape ``(K,)``."""

    x: np.ndarray  #: position east [m]
    y: np.ndarray  #: position north [m]
    course: np.ndarray  #: course over ground [rad, CCW from east] (also the heading)
    speed: np.ndarray  #: speed [m/s]
    length: np.ndarray  #: hull length [m]
    beam: np.ndarray  #: hull beam [m]


class Encounters(NamedTuple):
    """Per target (``(K,)`` arrays): the tracker's kept classification."""

    kind: np.ndarray  #: :class:`~usvplan.colregs.encounter.Encounter` codes
    role: np.ndarray  #: :class:`~usvplan.colregs.encounter.Role` codes
    course_start: np.ndarray  #: own course when the encounter started [rad]


@dataclasses.dataclass(frozen=True)
class CostParams(OwnShip):
    """Own hull, thresholds and weights of :func:`colregs_cost` (SI, radians).

    ``None`` distances and times are derived per target from own ship and the target
    (:mod:`usvplan.colregs.scaling`); a number given overrides.
    """

    own_beam: float = param(1.5, unit="m", low=0.0, low_open=True, doc="own hull beam")
    domain_model: str = param("kijima", choices=("kijima", "fujii"), doc="target ship domain")
    domain_scale: float = param(1.0, low=0.0, low_open=True, doc="multiplies the domain")
    domain_margin: float = param(
        1.0, unit="m", low=0.0, doc="kept outside a domain (between the checked times)"
    )
    domain_buffer: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="soft gap kept (None: derived)"
    )
    safe_dcpa: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="CPA to open (None: derived)"
    )
    min_alteration: float = param(
        30 * _DEG, unit="rad", low=0.0, low_open=True, high=math.pi, doc="readily apparent turn"
    )
    port_tolerance: float = param(
        2 * _DEG, unit="rad", low=0.0, high=math.pi, doc="port turn counted from this"
    )
    keep_tolerance: float = param(
        10 * _DEG, unit="rad", low=0.0, low_open=True, high=math.pi, doc="stand-on course scale"
    )
    act_dcpa: float | None = param(
        None, unit="m", low=0.0, doc="stand-on acts if present DCPA below (None: derived)"
    )
    act_tcpa: float | None = param(
        None, unit="s", low=0.0, doc="... and CPA within this (None: derived)"
    )
    w_domain: float = param(1.0, low=0.0, doc="weight of the domain gap")
    w_cpa: float = param(2.0, low=0.0, doc="weight of the DCPA to open")
    w_apparent: float = param(1.0, low=0.0, doc="weight of the readily apparent alteration")
    w_astern: float = param(1.0, low=0.0, doc="weight of crossing ahead")
    w_side: float = param(1.0, low=0.0, doc="weight of starboard-to-starboard head-on")
    w_keep: float = param(1.0, low=0.0, doc="weight of the stand-on course and speed")
    w_slow: float = param(1.0, low=0.0, doc="weight of the acting stand-on vessel's speed")


def _check_shapes(traj_xy: np.ndarray, traj_heading: np.ndarray, times: np.ndarray) -> None:
    if traj_xy.ndim != 3 or traj_xy.shape[2] != 2:
        raise ParameterError(f"traj_xy: expected shape (S, T, 2), got {traj_xy.shape}")
    if traj_heading.shape != traj_xy.shape[:2]:
        raise ParameterError(f"traj_heading: expected shape {traj_xy.shape[:2]}, got "
                             f"{traj_heading.shape}")  # fmt: skip
    if times.shape != (traj_xy.shape[1],) or len(times) < 2 or np.any(np.diff(times) <= 0):
        raise ParameterError(f"times: expected {traj_xy.shape[1]} >= 2 increasing values")


def colregs_cost(
    traj_xy: np.ndarray,
    traj_heading: np.ndarray,
    times: np.ndarray,
    own: tuple[float, float, float, float],
    targets: Targets,
    encounters: Encounters,
    params: CostParams | None = None,
    *,
    terms: bool = False,
    spare_least_port: bool = False,
) -> np.ndarray | tuple[np.ndarray, dict[str, np.ndarray]]:
    """COLREGs cost of each candidate trajectory (lower is better, ``inf`` inadmissible).

    Parameters
    ----------
    traj_xy : numpy.ndarray, shape (S, T, 2)
        Own hull centre along each candidate [m] at ``times``.
    traj_heading : numpy.ndarray, shape (S, T)
        Own heading along each candidate [rad, CCW from east].
    times : numpy.ndarray, shape (T,)
        Times of the samples from now [s], increasing (the first may be 0 or one step).
    own : (x, y, psi, u)
        Own ship now [m, m, rad, m/s].
    targets : Targets
        The vessels now (predicted at constant velocity).
    encounters : Encounters
        Kept classification per target (``Role.NONE``: only the domain counts).
    params : CostParams, optional
    terms : bool
        Also return the ``(S,)`` array of every term (module docs), summed over targets.
    spare_least_port : bool
        The candidates are all own ship can do (a DWA's samples): where every one of
        them ends further to port than now, the ``port`` veto spares those that turn
        least to port. A ship turning to port at a rate it cannot take off within a
        control period has no candidate that ends short of its present heading, and a
        veto of every candidate leaves the choice to fallbacks that know no rules.

    Returns
    -------
    numpy.ndarray, shape (S,)
        The cost; ``inf`` where a candidate enters a ship domain or turns to port
        where the rules forbid it. (With ``terms``, ``(cost, {name: (S,)})``.)

    Examples
    --------
    Head-on at 300 m: of three straight candidates the one turned 30 deg to starboard
    costs least, the port one is inadmissible:

    >>> t = np.linspace(0.5, 10.0, 20)
    >>> heads = np.pi / 2 + np.radians([0.0, -30.0, 30.0])
    >>> xy = np.stack([2 * t[None] * np.cos(heads)[:, None],
    ...                2 * t[None] * np.sin(heads)[:, None]], axis=-1)
    >>> tg = Targets(*(np.array([v]) for v in (0.0, 300.0, -np.pi / 2, 2.0, 10.0, 3.0)))
    >>> enc = Encounters(np.array([Encounter.HEAD_ON]), np.array([Role.GIVE_WAY]),
    ...                  np.array([np.pi / 2]))
    >>> c = colregs_cost(xy, np.repeat(heads[:, None], 20, 1), t, (0, 0, np.pi / 2, 2.0),
    ...                  tg, enc)
    >>> int(np.argmin(c)), bool(np.isinf(c[2]))
    (1, True)
    """
    ps = params or CostParams()
    traj_xy = np.asarray(traj_xy, dtype=float)
    traj_heading = np.asarray(traj_heading, dtype=float)
    times = np.asarray(times, dtype=float)
    _check_shapes(traj_xy, traj_heading, times)
    n = traj_xy.shape[0]
    out: dict[str, np.ndarray] = {k: np.zeros(n) for k in TERMS}
    course = np.asarray(targets.course, dtype=float)
    if len(course) == 0:
        return (np.zeros(n), out) if terms else np.zeros(n)
    speed = np.asarray(targets.speed, dtype=float)
    x0, y0, psi0, u0 = (float(v) for v in own)
    scene = _Scene(
        traj_xy=traj_xy,
        traj_heading=traj_heading,
        times=times,
        own=(x0, y0, psi0, u0),
        tg_xy=np.stack([np.asarray(targets.x, float), np.asarray(targets.y, float)], axis=-1),
        tg_v=velocity(course, speed),
        course=course,
        axes=domain_axes(targets.length, speed, DomainParams(ps.domain_model, ps.domain_scale)),
        th=resolve(ps, u0, targets.length, speed),  # per-target distances, times
        ps=ps,
    )
    enters, least = _domain_gaps(scene)
    out["domain"] = ps.w_domain * np.clip(1.0 - least / scene.th.domain_buffer, 0.0, 1.0).sum(
        axis=1
    )
    _rule_terms(scene, encounters, _end_geometry(scene), out, spare_least_port)
    cost = sum(out.values())
    cost = np.where(enters.any(axis=1), np.inf, cost)
    return (cost, out) if terms else cost


class _Scene(NamedTuple):
    """What every term of :func:`colregs_cost` reads (SI units, ``K`` targets)."""

    traj_xy: np.ndarray  # (S, T, 2) own hull centre along each candidate [m]
    traj_heading: np.ndarray  # (S, T) [rad]
    times: np.ndarray  # (T,) [s]
    own: tuple[float, float, float, float]  # x, y, psi, u now
    tg_xy: np.ndarray  # (K, 2) targets now [m]
    tg_v: np.ndarray  # (K, 2) their velocities [m/s]
    course: np.ndarray  # (K,) [rad]
    axes: np.ndarray  # (K, 4) their domains' semi-axes [m]
    th: Any  # the thresholds resolved per target (colregs.scaling.resolve)
    ps: CostParams


class _EndGeometry(NamedTuple):
    """Each candidate's end state continued at its end velocity, against each target."""

    dcpa: np.ndarray  # (S, K) [m]; the present distance when the CPA is past
    s_along: np.ndarray  # (S, K) own position at CPA along the target's course [m]
    q_starboard: np.ndarray  # (S, K) the target's offset to own starboard at CPA [m]
    speed_end: np.ndarray  # (S,) [m/s]


def _domain_gaps(sc: _Scene) -> tuple[np.ndarray, np.ndarray]:
    """``(enters, least)``, both ``(S, K)``: whether a candidate enters a target's
    domain (or, already inside, goes deeper) and its least gap to it [m]."""
    ps, traj_xy, times = sc.ps, sc.traj_xy, sc.times
    x0, y0, psi0, _ = sc.own
    n, k = traj_xy.shape[0], len(sc.course)
    # Domain: own hull points at every time against each target's domain then.
    centres = sc.tg_xy[None] + times[:, None, None] * sc.tg_v[None]  # (T, K, 2)
    hull_now = hull_points(np.array([x0, y0]), psi0, ps.own_length, ps.own_beam)
    now = domain_distance(hull_now[:, None, :], sc.tg_xy[None], sc.course, sc.axes)  # (7, K)
    # Outside a domain, no hull point may enter it. Already inside, the hull centre
    # (the last of the points) may not go deeper: a turning hull swings its corners,
    # so "no point deeper than now" would leave only straight on, even to get out.
    inside = now.min(axis=0) < ps.domain_margin
    # A lower bound of every hull point's gap (the boundary is never farther from the
    # centre than the largest semi-axis, no hull point farther from own centre than
    # the half-diagonal): the targets it keeps beyond the buffer and the margin add
    # nothing, so only the others get the (S, T, 7, K) hull-against-domain test.
    reach = np.hypot(traj_xy[:, :, None, 0] - centres[None, ..., 0],
                     traj_xy[:, :, None, 1] - centres[None, ..., 1]).min(axis=(0, 1))  # fmt: skip
    bound = reach - 0.5 * math.hypot(ps.own_length, ps.own_beam) - sc.axes.max(axis=-1)
    near = inside | (bound < np.maximum(sc.th.domain_buffer, ps.domain_margin))
    least = np.broadcast_to(bound, (n, k)).copy()  # (S, K)
    centre_least = least.copy()
    if near.any():  # the (S, T, 7, K near) hull-against-domain test, in a numba kernel
        heading = sc.traj_heading
        hull = HullTrack(traj_xy[..., 0], traj_xy[..., 1], np.cos(heading), np.sin(heading),
                         hull_local(ps.own_length, ps.own_beam))  # fmt: skip
        domains = VesselDomains(centres[..., 0], centres[..., 1], np.cos(sc.course),
                                np.sin(sc.course), sc.axes)  # fmt: skip
        gaps, centre_gaps = hull_domain_gaps(hull, domains, near)
        least[:, near] = gaps[:, near]
        centre_least[:, near] = centre_gaps[:, near]
    enters = np.where(inside[None], centre_least < now[-1][None] - 1e-9, least < ps.domain_margin)
    return enters, least


def _end_geometry(sc: _Scene) -> _EndGeometry:
    """The CPA of each candidate's end state, continued at its end velocity."""
    traj_xy, times, course, tg_v = sc.traj_xy, sc.times, sc.course, sc.tg_v
    end_xy = traj_xy[:, -1]
    end_v = (traj_xy[:, -1] - traj_xy[:, -2]) / (times[-1] - times[-2])
    tg_end = sc.tg_xy + times[-1] * tg_v  # (K, 2)
    dcpa, tcpa = cpa_tcpa(end_xy[:, None], end_v[:, None], tg_end[None], tg_v[None])  # (S, K)
    rel_end = tg_end[None] - end_xy[:, None]
    dcpa = np.where(tcpa > 0.0, dcpa, np.hypot(rel_end[..., 0], rel_end[..., 1]))
    tc = np.maximum(tcpa, 0.0)[..., None]
    own_at_cpa = end_xy[:, None] + tc * end_v[:, None]
    tgt_at_cpa = tg_end[None] + tc * tg_v[None]
    unit_tgt = np.stack([np.cos(course), np.sin(course)], axis=-1)
    s_along = np.einsum("skc,kc->sk", own_at_cpa - tgt_at_cpa, unit_tgt)
    speed_end = np.hypot(end_v[:, 0], end_v[:, 1])
    dir_end = np.where(
        speed_end[:, None] > 1e-9,
        end_v / np.maximum(speed_end, 1e-9)[:, None],
        np.stack([np.cos(sc.traj_heading[:, -1]), np.sin(sc.traj_heading[:, -1])], -1),
    )
    off = tgt_at_cpa - own_at_cpa
    q_starboard = off[..., 0] * dir_end[:, None, 1] - off[..., 1] * dir_end[:, None, 0]
    return _EndGeometry(dcpa=dcpa, s_along=s_along, q_starboard=q_starboard, speed_end=speed_end)


def turn_along(psi0: float, heading: np.ndarray) -> np.ndarray:
    """Each candidate's turn [rad, + = port] from ``psi0`` to its last heading, counted
    along the way: ``heading`` ``(S, T)`` unwrapped from ``psi0`` (steps under 180 deg).

    Not wrapped at the end: a port turn of 200 deg is not a starboard one of 160.

    >>> turn_along(0.0, np.radians([[90.0, 180.0, 270.0]])).round(3).tolist()
    [4.712]
    """
    heading = np.asarray(heading, dtype=float)
    start = np.full((heading.shape[0], 1), float(psi0))
    return np.unwrap(np.concatenate([start, heading], axis=1), axis=1)[:, -1] - float(psi0)


def _rule_terms(
    sc: _Scene,
    encounters: Encounters,
    end: _EndGeometry,
    out: dict[str, np.ndarray],
    spare_least_port: bool = False,
) -> None:
    """Fill the rules' terms of ``out`` (all but ``domain``) from the present geometry
    (CPA past or not, stand-on acting or not) and each candidate's end state."""
    ps, th, tg_xy, course = sc.ps, sc.th, sc.tg_xy, sc.course
    x0, y0, psi0, u0 = sc.own
    dcpa_now, tcpa_now = cpa_tcpa(np.array([x0, y0]), velocity(psi0, u0), tg_xy, sc.tg_v)
    kind = np.asarray(encounters.kind, dtype=np.int64)
    role = np.asarray(encounters.role, dtype=np.int64)
    start = np.asarray(encounters.course_start, dtype=float)
    dpsi_now = wrap_pi(psi0 - start)  # (K,)
    # the end heading from the course at the start, the turn counted along the way: a
    # hard port turn past 180 deg from the start must not read as a starboard one
    # (Imazu 13 at the coastal scale went on turning to port so)
    turn = turn_along(psi0, sc.traj_heading)  # (S,)
    dpsi = dpsi_now[None] + turn[:, None]  # (S, K), > 0 = to port
    before_cpa = tcpa_now > 0.0
    acting = (dcpa_now < th.act_dcpa) & before_cpa & (tcpa_now < th.act_tcpa)
    give = role == Role.GIVE_WAY
    stand = role == Role.STAND_ON
    rules_side = (kind == Encounter.HEAD_ON) | (kind == Encounter.CROSSING)

    cpa_on = give | (stand & acting)
    cpa_term = ps.w_cpa * np.clip(1.0 - end.dcpa / th.safe_dcpa, 0.0, 1.0)
    out["cpa"] = (cpa_term * cpa_on).sum(axis=1)
    apparent_on = give & rules_side & before_cpa
    apparent = ps.w_apparent * np.clip(1.0 + dpsi / ps.min_alteration, 0.0, 1.0)
    out["apparent"] = (apparent * apparent_on).sum(axis=1)
    port_on = (give & rules_side) | (stand & (kind == Encounter.CROSSING))
    least = max(float(turn.min()), 0.0) if spare_least_port else 0.0
    to_port = (dpsi > ps.port_tolerance) & (dpsi > dpsi_now[None] + least + 1e-9)
    bearing = wrap_pi(psi0 - np.arctan2(tg_xy[:, 1] - y0, tg_xy[:, 0] - x0))  # + = starboard
    forward = np.abs(bearing) < np.pi / 2
    forbidden = (to_port & (port_on & (before_cpa | forward))[None]).any(axis=1)
    out["port"] = np.where(forbidden, np.inf, 0.0)
    astern_on = give & (kind == Encounter.CROSSING) & before_cpa
    ahead = ps.w_astern * np.clip(0.5 + end.s_along / (2 * th.safe_dcpa), 0.0, 1.0)
    out["astern"] = (ahead * astern_on).sum(axis=1)
    side_on = give & (kind == Encounter.HEAD_ON) & before_cpa
    side = ps.w_side * np.clip(0.5 + end.q_starboard / (2 * th.safe_dcpa), 0.0, 1.0)
    out["side"] = (side * side_on).sum(axis=1)
    # Rule 17 is written for two vessels: while own ship gives way to one, standing on
    # for another must not hold it on course (the port veto of 17(c) still holds).
    # Acting for one stand-on vessel (below) supersedes keeping course and speed for
    # another the same way.
    keep_on = (stand & ~acting & before_cpa & ~(give & before_cpa).any()
               & ~(stand & acting).any())  # fmt: skip
    du = np.abs(end.speed_end - u0) / max(u0, 1e-6)
    keep = 0.5 * ps.w_keep * (np.minimum(1.0, np.abs(dpsi) / ps.keep_tolerance)
                              + np.minimum(1.0, du)[:, None])  # fmt: skip
    out["keep"] = (keep * keep_on).sum(axis=1)
    # Acting in a crossing (the give-way vessel on own port side not keeping out of the
    # way), own ship also slackens speed (rule 8(e); 17(c) leaves no turn to port): a
    # starboard turn alone can bring own ship onto the other's course at its speed,
    # ahead of it with no way back to the route (Imazu 4, 16).
    # Only where own ship, even stopped here, stays clear of the domain sweeping along the
    # other's track: its offset to the track's starboard side beyond the domain's
    # starboard semi-axis and the soft gap (else a big vessel's domain runs over the
    # slowed ship; the turn of the cpa term is the way then).
    unit_now = np.stack([np.cos(course), np.sin(course)], axis=-1)
    rel_now = np.array([x0, y0])[None] - tg_xy
    off_starboard = rel_now[:, 0] * unit_now[:, 1] - rel_now[:, 1] * unit_now[:, 0]
    clear = off_starboard > sc.axes[:, 2] + th.domain_buffer
    slow_on = stand & acting & (kind == Encounter.CROSSING) & clear
    slow = ps.w_slow * np.minimum(1.0, end.speed_end / max(u0, 1e-6))
    out["slow"] = slow * slow_on.any()
