"""What a scenario may give the DWA besides its parameters, checked and composed.

The DWA's constructor options (``critics``, ``predictor``, ``last_resort``) are specs in
the one form of every part, a name or ``{type: name, ...params}``; this module checks
them before a run starts (errors name the key path) and composes the COLREGs critic
into the list when a scenario turns COLREGs on.

Examples
--------
>>> from usvplan.control.dwa.params import DWAParams
>>> out = compose_colregs({"critics": ["heading"]}, DWAParams(), True, (4.0, 1.5))
>>> out["critics"][1]
{'type': 'colregs', 'own_length': 4.0, 'own_beam': 1.5}
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from usvplan.control.dwa.critics import build_critics
from usvplan.control.dwa.params import DWAParams, paper_critics
from usvplan.control.dwa.recovery import fallbacks
from usvplan.errors import ParameterError, UnknownComponent
from usvplan.prediction.predictors import PREDICTORS
from usvplan.registry import spec_params, spec_type

__all__ = ["check_options", "compose_colregs", "last_resort"]


def last_resort(spec: Mapping[str, Any] | str, where: str) -> Callable[..., int]:
    """The function of ``LAST_RESORTS`` that ``spec`` (a name or ``{type: name}``) names.

    >>> last_resort({"type": "time_to_contact"}, "dwa.last_resort").__name__
    'latest_contact'
    """
    if spec_params(spec):
        raise ParameterError(
            f"{where}: {spec_type(spec)!r} takes no parameters "
            f"(got {', '.join(sorted(map(str, spec_params(spec))))})"
        )
    try:
        return fallbacks.LAST_RESORTS.get(spec_type(spec))
    except UnknownComponent as exc:
        raise ParameterError(f"{where}: {exc}") from None


def check_options(options: Mapping[str, Any], where: str = "dwa") -> None:
    """Validate a scenario's ``critics`` (errors name ``where.critics[i]``),
    ``predictor`` (a name or ``{type: name, ...params}`` of PREDICTORS) and
    ``last_resort`` (a name or ``{type: name}`` of LAST_RESORTS) options."""
    if "last_resort" in options:
        last_resort(options["last_resort"], f"{where}.last_resort")
    if "predictor" in options:
        try:
            PREDICTORS.make(options["predictor"], where=f"{where}.predictor")
        except UnknownComponent as exc:
            raise UnknownComponent(f"{where}.predictor: {exc}") from None
    specs = options.get("critics")
    if specs is None:
        return
    if not isinstance(specs, Sequence) or isinstance(specs, str):
        raise ParameterError(f"{where}.critics: expected a list of {{type: name, weight: w, ...}}")
    try:
        build_critics(specs, where=f"{where}.critics")
    except UnknownComponent as exc:
        raise UnknownComponent(f"{where}.critics: {exc}") from None


def compose_colregs(
    options: Mapping[str, Any], params: DWAParams, on: bool, own_hull: tuple[float, float]
) -> dict[str, Any]:
    """``options`` with the COLREGs critic (:mod:`usvplan.control.dwa.critics.colregs`) added
    to its ``critics`` (``on``; the default list of ``params`` if none is given) and the own
    hull ``(length, beam)`` [m] filled in every COLREGs critic it lists."""
    specs = options.get("critics")
    listed = specs is not None and any(spec_type(c) == "colregs" for c in specs)
    if not on and not listed:
        return dict(options)
    specs = [*(paper_critics(params) if specs is None else specs)]
    if not listed:
        specs.append("colregs")
    out = []
    for c in specs:
        if spec_type(c) == "colregs":
            c = {"type": "colregs", **spec_params(c)}
            c.setdefault("own_length", own_hull[0])
            c.setdefault("own_beam", own_hull[1])
        out.append(c)
    return {**options, "critics": tuple(out)}
