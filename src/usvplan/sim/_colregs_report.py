"""The run's COLREGs record for ``summary.json``: plain arrays to :mod:`usvplan.colregs.log`.

The simulator's side of the call: own trace, the ``kind: vessel`` obstacles' true
tracks and velocities at the trace's times, own hull (the COLREGs critic's
``own_length``/``own_beam`` where the scenario has it, else the hull disc's diameter
and radius) and service speed (``vehicle.v_max``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from usvplan.colregs.log import OwnTrace, VesselTracks, colregs_report

if TYPE_CHECKING:
    from usvplan.sim.simulator import SimResult

__all__ = ["colregs_summary"]


def _colregs_spec(critic_specs: Any) -> Mapping[str, Any] | None:
    for spec in critic_specs or ():
        if isinstance(spec, Mapping) and spec.get("type") == "colregs":
            return spec
        if spec == "colregs":
            return {}
    return None


def colregs_summary(result: SimResult) -> dict[str, Any]:
    """``{"encounters": [...], "colregs": {...}, "warnings": [...]}`` of ``result``."""
    sc = result.scenario
    tr = result.trace
    t = np.asarray(tr["t"], dtype=float)
    spec = _colregs_spec(sc.critic_specs)
    radius = float(sc.vehicle.robot_radius)
    length = float((spec or {}).get("own_length", 2.0 * radius))
    beam = float((spec or {}).get("own_beam", radius))
    diameter = (spec or {}).get("tactical_diameter")
    own = OwnTrace(
        t=t,
        x=tr["x"],
        y=tr["y"],
        psi=tr["psi"],
        u=tr["u"],
        length=length,
        beam=beam,
        speed=float(sc.vehicle.v_max),
        control_dt=float(sc.settings.control_dt),
        tactical_diameter=None if diameter is None else float(diameter),
    )
    ids = [i for i, ob in enumerate(sc.obstacles) if ob.vessel]
    if ids and len(t):
        vel = np.array([[sc.obstacles[i].velocity(tk) for i in ids] for tk in t])
        xy = result.obstacle_tracks[:, ids]
    else:
        vel = xy = np.zeros((len(t), 0, 2))
    vessels = VesselTracks(ids, xy, vel, np.array([sc.obstacles[i].length for i in ids]),
                           np.array([sc.obstacles[i].beam for i in ids]))  # fmt: skip
    report = colregs_report(own, vessels, colregs_on=spec is not None)
    return {"encounters": report["encounters"], "colregs": report["judge"],
            "warnings": report["warnings"]}  # fmt: skip
