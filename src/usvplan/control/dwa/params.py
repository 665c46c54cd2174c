"""The DWA's parameters (:class:`DWAParams`) and its default critic list.

Apart from :mod:`usvplan.control.dwa.controller` so that the parts the DWA is built from (the
escape manoeuvres, the fallbacks) can read them without importing the controller.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from usvplan.control.dwa.critics import CRITICS
from usvplan.errors import ParameterError
from usvplan.params import Params, param
from usvplan.prediction.predictors import PREDICTORS

__all__ = ["DWAParams", "paper_critics", "passage_critics"]


def _critic_default(name: str, key: str = "weight") -> Any:
    """The default of ``key`` in the ``Params`` of critic ``name`` of ``CRITICS``."""
    return CRITICS.get(name).Params.__dataclass_fields__[key].default


@dataclasses.dataclass(frozen=True)
class DWAParams(Params):
    """Parameters of the DWA controller (SI units)."""

    # bounded so that predict_time / dt is finite; the rollout's memory is bounded where the
    # sample count is known too (usvplan.limits.MAX_ROLLOUT_POINTS, checked by the scenario)
    dt: float = param(
        0.1, unit="s", low=0.0, low_open=True, high=60.0, doc="rollout step (paper T)"
    )
    predict_time: float = param(3.0, unit="s", low=0.0, low_open=True, high=1e6, doc="horizon")
    v_samples: int = param(20, low=1, high=200, doc="speed samples across the window")
    omega_samples: int = param(
        18, low=1, high=200, doc="yaw-rate samples across the window (+ 0 and the present one)"
    )
    # the default weights and cap are the critics' own (declared once, in each critic's Params)
    alpha: float = param(_critic_default("heading"), low=0.0, doc="weight of the heading critic")
    beta: float = param(_critic_default("clearance"), low=0.0, doc="weight of the clearance critic")
    gamma: float = param(_critic_default("velocity"), low=0.0, doc="weight of the velocity critic")
    delta: float = param(
        _critic_default("time"), low=0.0, doc="weight of the time (to collision) critic"
    )
    progress_weight: float = param(
        _critic_default("progress"), low=0.0, doc="weight of the progress critic"
    )
    smoothness_weight: float = param(
        _critic_default("smoothness"), low=0.0, doc="weight of the smoothness critic"
    )
    clearance_cap: float = param(
        _critic_default("clearance", "cap"), unit="m", low=0.0, low_open=True, doc="clearance cap"
    )
    sensing_range: float = param(5.0, unit="m", low=0.0, doc="moving obstacles trigger range")
    safety_margin: float = param(
        0.4, unit="m", low=0.0, doc="kept between hull and moving obstacles (paper safe radius)"
    )
    static_margin: float = param(0.1, unit="m", low=0.0, doc="kept between hull and the map")
    caution_margin: float = param(
        0.5, unit="m", low=0.0, doc="beyond the margins: distance that counts for the time critic"
    )
    lookahead: float = param(2.0, unit="m", low=0.0, low_open=True, doc="look-ahead distance")
    lookahead_visible: bool = param(
        True, doc="pull the look-ahead point back until the hull can drive straight to it"
    )
    goal_tolerance: float = param(0.3, unit="m", low=0.0, low_open=True, doc="goal reached")
    va_static_only: bool = param(
        True,
        doc="V_a (Eq. 18-19) counts the map only: braking is no defence from a moving disc",
    )
    va_distance: str = param(
        "gap",
        choices=("gap", "stopping"),
        doc="V_a's dist for the map: the least hull gap along the sample (the paper's reading), "
        "or the run before its first contact (Fox et al. 1997: can it stop in time?; with "
        "va_static_only, else the gap)",
    )
    passage_mode: bool = param(
        True,
        doc="on a route that passes where the margin had to be relaxed: passage_critics "
        "and V_a on the run to the first contact",
    )
    passage_velocity_weight: float = param(
        1.2, low=0.0, doc="weight of the velocity critic in passage_critics"
    )
    braking_samples: bool = param(
        False,
        doc="where no mover can matter and no sample at the window's top speed is clear over "
        "the horizon: add samples that brake to rest after their first step (Fox et al. 1997; "
        "opt-in: in the passages it led the vessel into bends at speed, docs/performance.md)",
    )
    accelerating_samples: bool = param(
        True, doc="add samples whose rollouts keep accelerating to the top speed"
    )
    predictor: str = param(
        "constant_velocity",
        doc="how the moving obstacles are predicted: a name in control.predictors.PREDICTORS "
        "(in a scenario also {type: name, ...params})",
    )
    prediction_growth: float = param(
        0.0, unit="m/s", low=0.0, high=10.0, doc="predicted discs' radii grow by this times t"
    )
    last_resort: str = param(
        "clearance",
        doc="no collision-free sample: a name in control.dwa.recovery.fallbacks.LAST_RESORTS "
        "(in a scenario also {type: name}; clearance: keep farthest away; time_to_contact: "
        "put the first contact off longest)",
    )
    escape_manoeuvres: bool = param(
        True,
        doc="samples trapped, none collision-free, or stalled at rest: turn onto a clean heading",
    )
    backoff_after: float = param(
        0.0, unit="s", low=0.0, high=1e6, doc="v_min < 0: stuck facing an obstacle this long: back"
    )
    backoff_distance: float = param(
        2.0, unit="m", low=0.0, high=1e6, doc="most astern in one back-off (control.recovery)"
    )

    def _check(self) -> None:
        if self.predictor not in PREDICTORS.names():  # the registry, so a plug-in is choosable
            raise ParameterError(
                f"predictor: unknown {self.predictor!r} (known: {', '.join(PREDICTORS.names())})"
            )
        steps = self.predict_time / self.dt
        if not math.isfinite(steps) or abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise ParameterError(
                f"predict_time: must be a whole multiple of dt ({self.dt}), got {self.predict_time}"
            )


def paper_critics(params: DWAParams) -> list[dict[str, Any]]:
    """The default critic list: Eq. 22's four plus progress and smoothness, weights from
    ``params`` (``alpha``, ``beta``, ``gamma``, ``delta``, ``progress_weight``,
    ``smoothness_weight``; the clearance cap ``clearance_cap``).

    >>> [c["type"] for c in paper_critics(DWAParams())]
    ['heading', 'clearance', 'velocity', 'time', 'progress', 'smoothness']
    """
    p = params
    return [
        {"type": "heading", "weight": p.alpha},
        {"type": "clearance", "weight": p.beta, "cap": p.clearance_cap},
        {"type": "velocity", "weight": p.gamma},
        {"type": "time", "weight": p.delta},
        {"type": "progress", "weight": p.progress_weight},
        {"type": "smoothness", "weight": p.smoothness_weight},
    ]


def passage_critics(params: DWAParams) -> list[dict[str, Any]]:
    """The critic list of ``passage_mode``: the route's critics
    (:mod:`usvplan.control.dwa.critics.path`) in place of the look-ahead point's.

    In a bend of a passage only the hull fits, the look-ahead point is pulled back to
    what the hull can see (``lookahead_visible``), a few centimetres ahead; the
    heading and progress critics then score every sample that runs past it as turned
    away, and the best is one that stops short of it: the vessel crawls, then stops.
    Scored along the route instead (arc length gained, alignment with its tangent,
    distance off it), a sample that follows the passage is the best however far it
    goes. Weights: ``path_align`` = ``alpha``, ``path_progress`` =
    ``progress_weight``, ``path_dist`` = ``progress_weight``, velocity =
    ``passage_velocity_weight``; clearance, time and smoothness as in
    :func:`paper_critics`.

    >>> [c["type"] for c in passage_critics(DWAParams())]
    ['path_align', 'clearance', 'velocity', 'time', 'path_progress', 'path_dist', 'smoothness']
    """
    p = params
    route = {
        "heading": [{"type": "path_align", "weight": p.alpha}],
        "velocity": [{"type": "velocity", "weight": p.passage_velocity_weight}],
        "progress": [
            {"type": "path_progress", "weight": p.progress_weight},
            {"type": "path_dist", "weight": p.progress_weight},
        ],
    }
    return [c for paper in paper_critics(p) for c in route.get(paper["type"], [paper])]
