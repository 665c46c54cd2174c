"""An independent COLREGs compliance judge of a driven trace.

It reads only what happened: own ship's trace ``(t, x, y, psi)`` and each target's
sampled track, and it shares no code with the controller's classifier
(:mod:`usvplan.colregs.encounter`): the situation is read from the tracks' velocity
vectors by dot and cross products (not from bearing sectors), and the verdict from
the outcome — the side on which the target was passed at the closest approach, the
order in which the two ships crossed each other's track, and the sign, size and
timing of own ship's course change. (Only the ship domain model is shared, to measure
intrusion the same way the scenarios define it.)

Rule tests, per target, with the rules' thresholds (COLREG 1972 rules 8, 13-17):

* no risk (straight-line DCPA at the start of the window >= ``risk_dcpa``, or opening
  range): compliant unless the domain is entered;
* **head-on (14)**: a starboard alteration of at least ``apparent_turn`` (rule 8(b)),
  made at least ``min_lead`` before the CPA that the straight courses at the window's
  start would have had (rule 8(a), 16; where that CPA is under ``min_lead`` ahead the
  verdict says "too close at start", still not compliant), never to port beyond
  ``port_tolerance``, the target passed on own **port** side;
* **crossing, give-way (15, 16)**: the same alteration, and own ship crossed the
  target's track **astern** of it (or not at all); the port-turn test ends where own
  ship crossed astern (the return to the route after that is free);
* **crossing, stand-on (17)**: course kept within ``keep_tolerance`` until ``act_time``
  before the CPA the straight courses would have had, and never a turn to port beyond
  ``port_tolerance`` for the vessel on the port side (17(c));
* **overtaking (13)**: kept clear (no domain intrusion, ``min_distance``);
  **being overtaken**: stand on as in a crossing (no side rule).

With several targets, a duty to give way to one of them supersedes the duty to
stand on for another (rule 17 is written for two vessels): the stand-on verdicts
then keep only the port-turn test of 17(c).

Every verdict also fails on a domain intrusion (own hull point inside the target's
domain, :mod:`usvplan.colregs.domain`) or a distance below ``min_distance``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from usvplan.colregs.domain import DomainParams, domain_axes, domain_distance, hull_points
from usvplan.colregs.scaling import OwnShip, Thresholds, resolve
from usvplan.errors import ParameterError
from usvplan.params import param

__all__ = ["JudgeParams", "TargetTrack", "Verdict", "judge"]

_DEG = math.pi / 180.0


class TargetTrack(NamedTuple):
    """A target's sampled motion: times [s] (increasing), positions [m], hull [m]."""

    name: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    length: float = 10.0
    beam: float = 3.0


@dataclasses.dataclass(frozen=True)
class JudgeParams(OwnShip):
    """Thresholds of the judge (SI, radians); ``None``: derived (:mod:`~usvplan.colregs.scaling`).

    ``own_speed`` ``None`` is own ship's top speed over the trace.
    """

    detect_range: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="window opens (None: derived)"
    )
    risk_dcpa: float | None = param(
        None, unit="m", low=0.0, low_open=True, doc="risk if DCPA below (None: derived)"
    )
    head_on_sector: float = param(10 * _DEG, unit="rad", low=0.0, high=math.pi / 2,
                                  doc="head-on bearing and course tolerance")  # fmt: skip
    abaft_beam: float = param(22.5 * _DEG, unit="rad", low=0.0, high=math.pi / 2,
                              doc="rule 13: overtaking sector")  # fmt: skip
    apparent_turn: float = param(20 * _DEG, unit="rad", low=0.0, low_open=True, high=math.pi,
                                 doc="a readily apparent alteration")  # fmt: skip
    min_lead: float | None = param(
        None, unit="s", low=0.0, doc="give-way action this long before CPA (None: derived)"
    )
    port_tolerance: float = param(5 * _DEG, unit="rad", low=0.0, high=math.pi, doc="port turn")
    keep_tolerance: float = param(10 * _DEG, unit="rad", low=0.0, high=math.pi, doc="stand on")
    act_time: float | None = param(
        None, unit="s", low=0.0, doc="stand-on may act this long before CPA (None: derived)"
    )
    pass_give: float | None = param(
        None, unit="m", low=0.0, doc="least passing distance giving way (None: derived)"
    )
    pass_stand: float | None = param(
        None, unit="m", low=0.0, doc="least passing distance standing on (None: derived)"
    )
    min_distance: float = param(0.0, unit="m", low=0.0, doc="least centre distance allowed")
    own_beam: float = param(1.5, unit="m", low=0.0, low_open=True, doc="own hull beam")
    domain_model: str = param("kijima", choices=("kijima", "fujii"), doc="target ship domain")
    domain_scale: float = param(1.0, low=0.0, low_open=True, doc="multiplies the domain")


@dataclasses.dataclass(frozen=True)
class Verdict:
    """What the judge saw for one target (angles in degrees, + = starboard)."""

    target: str
    rule: str  #: "none", "head-on", "crossing-give-way", "crossing-stand-on",
    #: "overtaking", "overtaken"
    min_distance: float  #: least centre distance [m]
    t_cpa: float  #: its time [s]
    passed_side: str  #: side of own ship the target was on at CPA: "port"/"starboard"
    crossed_ahead: bool | None  #: own crossed the target's track ahead of it (None: never)
    course_change_deg: float  #: largest deviation from the window's first heading before CPA
    course_change_time: float | None  #: first time the deviation reached ``apparent_turn``
    domain_intrusion: float  #: deepest own hull point inside the domain [m] (0: none)
    compliant: bool
    reasons: tuple[str, ...]

    def to_dict(self) -> dict:
        """Plain values for JSON and tables."""
        out = dataclasses.asdict(self)
        out["reasons"] = list(self.reasons)
        for key in ("min_distance", "t_cpa", "course_change_deg", "domain_intrusion"):
            out[key] = round(out[key], 3)
        return out


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _situation(p_own, v_own, p_tgt, v_tgt, ps: JudgeParams, risk_dcpa: float) -> tuple[str, float]:  # noqa: ANN001
    """The rule that applies, from velocity vectors at the window's start, and the TCPA then."""
    rel, w = p_tgt - p_own, v_tgt - v_own
    ww = float(w @ w)
    t_star = -float(rel @ w) / ww if ww > 1e-12 else 0.0
    if t_star <= 0.0 or np.linalg.norm(rel + t_star * w) >= risk_dcpa:
        return "none", t_star
    u_own, u_tgt, los = _unit(v_own), _unit(v_tgt), _unit(rel)
    near = math.cos(ps.head_on_sector)
    if float(los @ u_own) >= near and float(u_own @ u_tgt) <= -near:
        return "head-on", t_star
    abaft = -math.sin(ps.abaft_beam)  # cos(90 deg + abaft_beam)
    if float(-los @ u_tgt) < abaft:  # own ship abaft the target's beam by more than 22.5
        return "overtaking", t_star
    if float(los @ u_own) < abaft:
        return "overtaken", t_star
    side = "crossing-give-way" if _cross(u_own, los) < 0.0 else "crossing-stand-on"
    return side, t_star


def _first_track_crossing(
    t: np.ndarray, own: np.ndarray, tgt: np.ndarray
) -> tuple[float, float] | None:
    """(own time, target time) at the first point where own track meets the target's."""
    a0, a1 = own[:-1], own[1:]
    b0, b1 = tgt[:-1], tgt[1:]
    da, db = a1 - a0, b1 - b0
    denom = _cross(da[:, None], db[None])
    diff = b0[None] - a0[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = _cross(diff, db[None]) / denom
        r = _cross(diff, da[:, None]) / denom
    hit = (np.abs(denom) > 1e-12) & (s >= 0) & (s < 1) & (r >= 0) & (r < 1)
    if not hit.any():
        return None
    i, j = np.argwhere(hit)[0]  # row-major: the first own segment that meets the track
    dt = t[1:] - t[:-1]
    return float(t[i] + s[i, j] * dt[i]), float(t[j] + r[i, j] * dt[j])


def judge(
    t: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    psi: np.ndarray,
    targets: Sequence[TargetTrack],
    params: JudgeParams | None = None,
) -> list[Verdict]:
    """Judge own ship's conduct toward every target.

    Parameters
    ----------
    t, x, y, psi : numpy.ndarray, shape (N,)
        Own trace: times [s] (increasing), positions [m], headings [rad, CCW from east].
    targets : sequence of TargetTrack
        Each target's samples (linear in between, held before the first and after
        the last).
    params : JudgeParams, optional

    Returns
    -------
    list of Verdict
        One per target, in order.
    """
    ps = params or JudgeParams()
    t, x, y, psi = (np.asarray(a, dtype=float) for a in (t, x, y, psi))
    if not (t.ndim == 1 and len(t) >= 2 and x.shape == y.shape == psi.shape == t.shape):
        raise ParameterError("trace: t, x, y, psi must be arrays of one equal length >= 2")
    if np.any(np.diff(t) <= 0):
        raise ParameterError("trace: t must be strictly increasing")
    own = np.c_[x, y]
    heading = np.unwrap(psi)
    top = float(np.linalg.norm(np.gradient(own, t, axis=0), axis=1).max())
    verdicts = [_judge_one(t, own, heading, tr, ps, top) for tr in targets]
    if any(v.rule in _GIVE_WAY for v in verdicts):
        # Among several vessels, a duty to give way to one supersedes standing on for
        # another (rule 17 applies "where one of two vessels is to keep out of the
        # way"): only the port-turn rule 17(c) is kept for the stand-on targets.
        verdicts = [_superseded(v) if v.rule in _STAND_ON else v for v in verdicts]
    return verdicts


_GIVE_WAY = ("head-on", "crossing-give-way", "overtaking")
_STAND_ON = ("crossing-stand-on", "overtaken")
_NOT_STOOD_ON = "did not stand on"


def _superseded(v: Verdict) -> Verdict:
    reasons = tuple(r for r in v.reasons if not r.startswith(_NOT_STOOD_ON))
    return dataclasses.replace(v, reasons=reasons, compliant=not reasons)


def _thresholds(ps: JudgeParams, top: float, length: float, v_tgt: np.ndarray) -> Thresholds:
    """The judge's thresholds for one target (its median speed over the trace)."""
    speed = float(np.median(np.linalg.norm(v_tgt, axis=1)))
    return resolve(ps, top, [length], [speed])


def _judge_one(t, own, heading, tr: TargetTrack, ps: JudgeParams, top: float) -> Verdict:  # noqa: ANN001
    tt = np.asarray(tr.t, dtype=float)
    tgt = np.c_[np.interp(t, tt, tr.x), np.interp(t, tt, tr.y)]
    v_tgt = np.gradient(tgt, t, axis=0)
    v_own = np.gradient(own, t, axis=0)
    rng = np.linalg.norm(tgt - own, axis=1)
    th = _thresholds(ps, top, float(tr.length), v_tgt)
    inside = np.flatnonzero(rng <= th.detect_range[0])
    k0 = int(inside[0]) if len(inside) else 0
    # Own velocity at the window's start along the heading, at the top speed of the
    # next 20 s: a run that starts from rest still has a course to judge, and a ship
    # that slows down to give way is judged on the speed it had.
    soon = (t >= t[k0]) & (t <= t[k0] + 20.0)
    u0 = float(np.linalg.norm(v_own[soon], axis=1).max())
    v0 = u0 * np.array([math.cos(heading[k0]), math.sin(heading[k0])])
    rule, t_star = _situation(own[k0], v0, tgt[k0], v_tgt[k0], ps, float(th.risk_dcpa[0]))
    t_cpa0 = float(t[k0]) + t_star  # when the CPA would have been without a manoeuvre
    k_cpa = k0 + int(np.argmin(rng[k0:]))
    t_cpa = float(t[k_cpa])
    side = "port" if _cross(v_own[k_cpa], tgt[k_cpa] - own[k_cpa]) > 0 else "starboard"
    step = max(1, len(t) // 800)  # track crossing on at most ~800 segments per ship
    # The target's track before its first sample is the line it came along: own ship
    # crossing it there crosses astern of the target (a run that starts with the
    # target already past that point is still judged by the side own ship crossed on).
    back = float(t[-1] - t[0])
    t_ext = np.r_[t[0] - back, t[::step]]
    tgt_ext = np.r_[tgt[:1] - back * v_tgt[:1], tgt[::step]]
    own_ext = np.r_[own[:1], own[::step]]  # (own ship waits at its start: no own segment)
    order = _first_track_crossing(t_ext, own_ext, tgt_ext)
    crossed_ahead = None if order is None else order[0] < order[1]

    dev = -(heading[k0 : k_cpa + 1] - heading[k0])  # + = starboard (clockwise)
    if rule == "crossing-give-way" and order is not None and not crossed_ahead:
        # Once own ship has crossed the other's track astern of it the crossing is
        # resolved: the turn back toward the route after that is not judged.
        dev = dev[t[k0 : k_cpa + 1] <= order[0]]
    change = float(dev[np.argmax(np.abs(dev))]) if len(dev) else 0.0
    big = np.flatnonzero(np.abs(dev) >= ps.apparent_turn)
    t_change = float(t[k0 + big[0]]) if len(big) else None
    port_turn = float(-dev.min()) if len(dev) else 0.0

    speed = np.linalg.norm(v_tgt, axis=1)
    course = np.arctan2(v_tgt[:, 1], v_tgt[:, 0])
    axes = domain_axes(tr.length, speed, DomainParams(ps.domain_model, ps.domain_scale))
    hull = hull_points(own, heading, ps.own_length, ps.own_beam)  # (N, 7, 2)
    gap = domain_distance(hull, tgt[:, None], course[:, None], axes[:, None]).min(axis=1)
    intrusion = float(max(0.0, -gap.min()))

    reasons = []
    if intrusion > 0.0:
        reasons.append(f"entered the ship domain by {intrusion:.1f} m")
    if rng.min() < ps.min_distance:
        reasons.append(f"came within {rng.min():.1f} m")
    least = th.pass_give if rule in _GIVE_WAY else th.pass_stand if rule in _STAND_ON else 0.0
    if rng.min() < least:
        reasons.append(f"passed at {rng.min():.0f} m, under the {least:.0f} m of the rule")
    if rule in ("head-on", "crossing-give-way"):
        if port_turn > ps.port_tolerance:
            reasons.append(f"turned {math.degrees(port_turn):.0f} deg to port")
        if not (change >= ps.apparent_turn):
            reasons.append(f"no starboard alteration of {math.degrees(ps.apparent_turn):.0f} deg")
        elif t_star < th.min_lead:
            # No alteration can come min_lead before a CPA nearer than that: the set-up,
            # not the conduct, fails the rule - still not compliant, but said so.
            reasons.append(f"too close at start: the CPA {t_star:.0f} s ahead, under the "
                           f"{th.min_lead:.0f} s lead")  # fmt: skip
        elif t_change is not None and t_cpa0 - t_change < th.min_lead:
            reasons.append(f"late: altered {t_cpa0 - t_change:.0f} s before the CPA")
    if rule == "head-on" and side != "port":
        reasons.append("passed starboard to starboard")
    if rule == "crossing-give-way" and crossed_ahead:
        reasons.append("crossed ahead of the stand-on vessel")
    if rule in ("crossing-stand-on", "overtaken"):
        early = t[k0 : k_cpa + 1] < t_cpa0 - th.act_time
        if np.any(np.abs(dev[early]) > ps.keep_tolerance):
            reasons.append(_NOT_STOOD_ON + " (course changed before the give-way vessel's time)")
        if rule == "crossing-stand-on" and port_turn > ps.port_tolerance:
            reasons.append(f"turned {math.degrees(port_turn):.0f} deg to port for a vessel on "
                           "the port side")  # fmt: skip
    return Verdict(
        target=tr.name,
        rule=rule,
        min_distance=float(rng.min()),
        t_cpa=t_cpa,
        passed_side=side,
        crossed_ahead=crossed_ahead,
        course_change_deg=math.degrees(change),
        course_change_time=t_change,
        domain_intrusion=intrusion,
        compliant=not reasons,
        reasons=tuple(reasons),
    )
