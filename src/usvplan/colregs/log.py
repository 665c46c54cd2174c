"""The encounters of a simulated run, for ``summary.json`` (computed after the run).

:func:`encounter_log` replays the run's trace through a fresh
:class:`~usvplan.colregs.encounter.EncounterTracker` at the control period, with the
scenario's vessels (``kind: vessel`` obstacles) at their true positions and own speed
taken as at least the vehicle's ``v_max`` (as the critic's tracker), whether or
not the controller had the COLREGs critic: the log of a run with ``colregs: false``
says which encounters it met and what it did in them. Each entry is the tracker's
record (vessel index in ``obstacles``, type, role, CPA and TCPA at detection, start
and end times, least range) plus own ship's manoeuvre during the encounter: the
largest course change from own course at the start (``+`` = starboard), the time
it first reached ``turn_threshold``, and the least surge speed.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from usvplan.colregs.encounter import ColregsParams, EncounterTracker

__all__ = ["encounter_log"]


def encounter_log(
    result: Any, params: ColregsParams | None = None, turn_threshold: float = math.radians(5.0)
) -> list[dict[str, Any]]:
    """Encounters of ``result`` (a :class:`~usvplan.sim.simulator.SimResult`), JSON-ready.

    ``turn_threshold`` [rad]: a course change this large counts as the manoeuvre's
    start. Degrees and seconds in the output (it is a file's). No vessels: ``[]``.
    """
    sc = result.scenario
    vessels = [i for i, ob in enumerate(sc.obstacles) if getattr(ob, "vessel", False)]
    tr = result.trace
    t = np.asarray(tr["t"], dtype=float)
    if not vessels or len(t) < 2:
        return []
    step = max(1, round(sc.settings.control_dt / sc.settings.physics_dt))
    rows = np.arange(0, len(t), step)
    psi = np.unwrap(np.asarray(tr["psi"], dtype=float))
    tracker = EncounterTracker(params)
    # risk at own top speed, as the COLREGs critic's tracker judges it
    top = float(getattr(sc.vehicle, "v_max", 0.0))
    for k in rows:
        pos = result.obstacle_tracks[k, vessels]
        vel = np.array([sc.obstacles[i].velocity(t[k]) for i in vessels])
        tracker.update(
            float(t[k]),
            (float(tr["x"][k]), float(tr["y"][k]), float(psi[k]), max(float(tr["u"][k]), top)),
            vessels, pos, np.arctan2(vel[:, 1], vel[:, 0]), np.hypot(vel[:, 0], vel[:, 1]),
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
            min_speed_mps=round(float(np.min(tr["u"][during])), 3) if dev.size else None,
        )
        out.append(entry)
    return out
