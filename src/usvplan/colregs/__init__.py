"""COLREGs: encounter geometry, classification, ship domains, a DWA cost and a judge.

* :mod:`~usvplan.colregs.geometry` — CPA/TCPA, relative bearing, aspect (vectorised);
* :mod:`~usvplan.colregs.encounter` — rules 13-15 classification, own role, the
  :class:`EncounterTracker` with hysteresis;
* :mod:`~usvplan.colregs.domain` — ship domains (Kijima & Furukawa 2003; Fujii & Tanaka 1971);
* :mod:`~usvplan.colregs.cost` — :func:`colregs_cost` over DWA candidate trajectories;
* :mod:`~usvplan.colregs.judge` — an independent compliance judge of a driven trace;
* :mod:`~usvplan.colregs.scaling` — distances and times derived from the ships' size,
  speed and turning (a 4 m USV to a 300 m ship);
* :mod:`~usvplan.colregs.imazu` — the 22 Imazu encounters as scenarios, at three scales;
* :mod:`~usvplan.colregs.encounters` — random head-on / crossing / overtaking scenarios;
* :mod:`~usvplan.colregs.log` — a run's encounters, verdicts and warnings from plain arrays.

See ``docs/colregs.md``.
"""

from usvplan.colregs.cost import CostParams, Encounters, Targets, colregs_cost
from usvplan.colregs.domain import DomainParams, domain_axes, domain_distance, hull_points
from usvplan.colregs.encounter import (
    ColregsParams,
    Encounter,
    EncounterRecord,
    EncounterTracker,
    Role,
    classify,
)
from usvplan.colregs.geometry import aspect, cpa_tcpa, relative_bearing

__all__ = [
    "ColregsParams",
    "CostParams",
    "DomainParams",
    "Encounter",
    "EncounterRecord",
    "EncounterTracker",
    "Encounters",
    "Role",
    "Targets",
    "aspect",
    "classify",
    "colregs_cost",
    "cpa_tcpa",
    "domain_axes",
    "domain_distance",
    "hull_points",
    "relative_bearing",
]
