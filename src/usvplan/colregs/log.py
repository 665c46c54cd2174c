"""The COLREGs record of a run, for ``summary.json``: encounters, the judge's verdicts, warnings.

Everything here takes plain arrays (own trace, the vessels' sampled tracks), so that
the simulator (or anything else with a trace) calls it after a run without this
package knowing the simulator:

* :func:`encounter_log` replays the trace through a fresh
  :class:`~usvplan.colregs.encounter.EncounterTracker` at the control period, with
  the vessels at their true positions and own speed taken as at least its service
  speed (as the critic's tracker), whether or not the controller had the COLREGs
  critic. Each entry is the tracker's record (vessel index, type, role, CPA and TCPA
  at detection, start and end times, least range) plus own ship's manoeuvre during
  the encounter: the largest course change from own course at the start (``+`` =
  starboard), the time it first reached ``turn_threshold``, the least surge speed.
* :func:`colregs_report` adds the independent judge's verdict on every vessel
  (:func:`usvplan.colregs.judge.judge`, thresholds scaled to own ship and each
  target) and the warnings, e.g. COLREGs on but no encounter ever classified while
  own hull entered a vessel's domain.
* :func:`verdict_columns` flattens the verdicts into one column per rule for the
  batch results.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from usvplan.colregs.encounter import ColregsParams, EncounterTracker
from usvplan.colregs.judge import JudgeParams, TargetTrack, judge

__all__ = [
    "COLREGS_COLUMNS",
    "RULES",
    "OwnTrace",
    "VesselTracks",
    "colregs_report",
    "encounter_log",
    "verdict_columns",
]

#: The judge's rules, in the order of the batch columns.
RULES = ("head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "overtaken")
#: The batch columns of :func:`verdict_columns`.
COLREGS_COLUMNS = ("colregs_compliant", *("colregs_" + r.replace("-", "_") for r in RULES),
                   "colregs_encounters", "colregs_warnings")  # fmt: skip


class OwnTrace(NamedTuple):
    """Own ship's trace: ``(N,)`` arrays of times [s], positions [m], heading [rad], surge
    [m/s]; hull [m]; service speed [m/s]; control period [s]; tactical diameter [m]
    (``None``: 5 lengths)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    psi: np.ndarray
    u: np.ndarray
    length: float
    beam: float
    speed: float
    control_dt: float
    tactical_diameter: float | None = None


class VesselTracks(NamedTuple):
    """The vessels at the trace's times: ids ``(n,)``, positions and velocities ``(N, n, 2)``
    [m, m/s], hulls ``(n,)`` [m]."""

    ids: list
    xy: np.ndarray
    velocity: np.ndarray
    length: np.ndarray
    beam: np.ndarray


def encounter_log(
    own: OwnTrace, vessels: VesselTracks, turn_threshold: float = math.radians(5.0)
) -> list[dict[str, Any]]:
    """Encounters of a run, JSON-ready (degrees and seconds: it is a file's).

    ``turn_threshold`` [rad]: a course change this large counts as the manoeuvre's
    start. No vessels: ``[]``.
    """
    t = np.asarray(own.t, dtype=float)
    if not len(vessels.ids) or len(t) < 2:
        return []
    step = max(1, round(own.control_dt / max(float(np.median(np.diff(t))), 1e-12)))
    psi = np.unwrap(np.asarray(own.psi, dtype=float))
    tracker = EncounterTracker(ColregsParams(own_length=own.length, own_speed=own.speed,
                                             tactical_diameter=own.tactical_diameter))  # fmt: skip
    for k in range(0, len(t), step):
        vel = vessels.velocity[k]
        tracker.update(
            float(t[k]),
            (float(own.x[k]), float(own.y[k]), float(psi[k]), max(float(own.u[k]), own.speed)),
            list(vessels.ids), vessels.xy[k], np.arctan2(vel[:, 1], vel[:, 0]),
            np.hypot(vel[:, 0], vel[:, 1]), vessels.length,
        )  # fmt: skip
    out = []
    for rec in tracker.records:
        entry = rec.to_dict()
        during = (t >= rec.t_start) & (t <= (t[-1] if rec.t_end is None else rec.t_end))
        dev = -(psi[during] - rec.own_course_start)  # + = starboard
        big = np.flatnonzero(np.abs(dev) >= turn_threshold)
        k = int(np.argmax(np.abs(dev))) if dev.size else 0
        entry.update(
            manoeuvre_deg=round(math.degrees(float(dev[k])), 3) if dev.size else 0.0,
            manoeuvre_t_s=round(float(t[during][big[0]]), 3) if big.size else None,
            min_speed_mps=round(float(np.min(own.u[during])), 3) if dev.size else None,
        )
        out.append(entry)
    return out


def colregs_report(own: OwnTrace, vessels: VesselTracks, *, colregs_on: bool) -> dict[str, Any]:
    """Encounters, the judge's verdicts and warnings of a run (JSON-ready).

    Returns ``{"encounters": [...], "judge": {"compliant": bool | None, "verdicts":
    [...]}, "warnings": [...]}``; without vessels the judge's ``compliant`` is
    ``None`` and its list empty.

    Examples
    --------
    Own ship north at 2 m/s, a vessel coming south down the same line, neither turning:

    >>> t = np.arange(0.0, 100.0, 0.5)
    >>> own = OwnTrace(t, 0 * t, 2 * t, np.full_like(t, np.pi / 2), np.full_like(t, 2.0),
    ...                4.0, 1.5, 2.0, 0.5)
    >>> xy = np.stack([0 * t, 300 - 2 * t], -1)[:, None]
    >>> ships = VesselTracks([0], xy, np.tile([[0.0, -2.0]], (len(t), 1, 1)),
    ...                      np.array([10.0]), np.array([3.0]))
    >>> rep = colregs_report(own, ships, colregs_on=True)
    >>> rep["judge"]["compliant"], rep["judge"]["verdicts"][0]["rule"], rep["warnings"]
    (False, 'head-on', [])
    """
    encounters = encounter_log(own, vessels)
    if not len(vessels.ids) or len(own.t) < 2:
        return {"encounters": encounters, "judge": {"compliant": None, "verdicts": []},
                "warnings": []}  # fmt: skip
    t = np.asarray(own.t, dtype=float)
    tracks = [
        TargetTrack(str(vid), t, vessels.xy[:, i, 0], vessels.xy[:, i, 1],
                    float(vessels.length[i]), float(vessels.beam[i]))
        for i, vid in enumerate(vessels.ids)
    ]  # fmt: skip
    params = JudgeParams(own_length=own.length, own_beam=own.beam, own_speed=own.speed,
                         tactical_diameter=own.tactical_diameter)  # fmt: skip
    verdicts = judge(t, own.x, own.y, own.psi, tracks, params)
    warnings = []
    entered = [v.target for v in verdicts if v.domain_intrusion > 0.0]
    if colregs_on and not encounters and entered:
        warnings.append(
            "colregs: no encounter was ever classified, but own hull entered the ship "
            f"domain of vessel(s) {', '.join(entered)}: check the vessels' lengths and "
            "speeds and the COLREGs thresholds (docs/colregs.md)"
        )
    return {
        "encounters": encounters,
        "judge": {"compliant": all(v.compliant for v in verdicts),
                  "verdicts": [v.to_dict() for v in verdicts]},
        "warnings": warnings,
    }  # fmt: skip


def verdict_columns(report: dict[str, Any]) -> dict[str, Any]:
    """Flat batch columns of a :func:`colregs_report` (or a ``summary.json``'s ``colregs``).

    ``colregs_compliant`` (``True``/``False``, empty without vessels), one
    ``colregs_<rule>`` per rule of :data:`RULES` (``ok`` / ``violated`` / empty where
    no vessel was judged in it), ``colregs_encounters`` (count) and
    ``colregs_warnings`` (count).

    >>> verdict_columns({"encounters": [], "warnings": [], "judge": {"compliant": True,
    ...     "verdicts": [{"rule": "head-on", "compliant": True}]}})["colregs_head_on"]
    'ok'
    """
    judged = report.get("judge", {})
    out: dict[str, Any] = {"colregs_compliant": None if judged.get("compliant") is None
                           else bool(judged["compliant"])}  # fmt: skip
    for rule in RULES:
        these = [v for v in judged.get("verdicts", []) if v["rule"] == rule]
        value = "" if not these else "ok" if all(v["compliant"] for v in these) else "violated"
        out["colregs_" + rule.replace("-", "_")] = value
    out["colregs_encounters"] = len(report.get("encounters", []))
    out["colregs_warnings"] = len(report.get("warnings", []))
    return out
