"""``--legs`` and ``--leg-tolerance``: what an exported route's legs are, and how
closely their readings must agree (``usvplan plan`` and ``usvplan ocean``)."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

__all__ = ["add_leg_options", "with_leg_options"]


def add_leg_options(p: argparse.ArgumentParser) -> None:
    """Add ``--legs rhumb|geodesic`` and ``--leg-tolerance M`` to an export command."""
    p.add_argument("--legs", choices=("rhumb", "geodesic"), default="rhumb",
                   help="what the exported legs are declared to be (rhumb: straight on a "
                   "Mercator chart, as chart plotters and ECDIS draw them; default); legs are "
                   "split until every reading of them agrees, so the clearance holds for all "
                   "(also .rtz for ECDIS and .kml for Google Earth)")  # fmt: skip
    p.add_argument("--leg-tolerance", type=float, metavar="M",
                   help="the readings of a leg (geodesic, rhumb, local straight line, straight "
                   "in lat/lon) agree to this [m] (10) and to half the leg clearance")  # fmt: skip


def with_leg_options(params: Any, args: argparse.Namespace) -> Any:
    """``params`` (:class:`~usvplan.export.ExportParams`) with ``--legs`` and
    ``--leg-tolerance`` (checked by the parameter class, errors naming the option)."""
    from usvplan.params import from_mapping

    given = dataclasses.asdict(params)
    given["legs"] = args.legs
    if args.leg_tolerance is not None:
        given["leg_tolerance"] = args.leg_tolerance
    return from_mapping(type(params), given, "--export")
