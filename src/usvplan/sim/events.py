"""What a closed-loop run reports: :class:`Event` and the kinds of event (:class:`EventKind`).

Apart from the simulator so that readers of results (batch CSV, Monte Carlo,
plots) name the kinds without importing the simulator. The kinds are a
:class:`~enum.StrEnum`: each compares equal to, prints as and serialises to its
plain string (``EventKind.REACHED == "reached"``), so CSV and JSON outputs read
the same as strings would.

>>> Event(1.5, "reached", "0.2 m from the goal").kind is EventKind.REACHED
True
>>> Event(0.0, "teleported")
Traceback (most recent call last):
...
ValueError: 'teleported' is not a valid EventKind
"""

from __future__ import annotations

import dataclasses
import enum
from typing import Any

__all__ = ["EPISODES", "FINAL_EVENTS", "Event", "EventKind"]


class EventKind(enum.StrEnum):
    """The kinds of :class:`Event` (:mod:`usvplan.sim.simulator` says when each happens).

    Ends of a run (exactly one per run, its ``outcome``): ``reached``, ``collision``,
    ``gave_up``, ``no_path``, ``timeout``. Episodes of the controller (one event at
    the start of each): ``braking``, ``evading``, ``backing_off``. On the way: ``stuck``,
    ``replanned``, ``replan_failed``; before the start: ``margin_relaxed`` (the
    plan gave up part of the safety margin), ``start_adjusted``, ``goal_adjusted``
    (planning from/to the nearest free cell).
    """

    REACHED = "reached"
    COLLISION = "collision"
    GAVE_UP = "gave_up"
    NO_PATH = "no_path"
    TIMEOUT = "timeout"
    BRAKING = "braking"
    EVADING = "evading"
    BACKING_OFF = "backing_off"
    STUCK = "stuck"
    REPLANNED = "replanned"
    REPLAN_FAILED = "replan_failed"
    MARGIN_RELAXED = "margin_relaxed"
    START_ADJUSTED = "start_adjusted"
    GOAL_ADJUSTED = "goal_adjusted"


FINAL_EVENTS = (
    EventKind.REACHED,
    EventKind.COLLISION,
    EventKind.GAVE_UP,
    EventKind.NO_PATH,
    EventKind.TIMEOUT,
)
"""The kinds that end a run: every run ends with exactly one (its ``outcome``)."""

EPISODES = {
    EventKind.BRAKING: "no admissible DWA sample",
    EventKind.EVADING: "no collision-free sample: keeping out of a moving obstacle's way",
    EventKind.BACKING_OFF: "stuck facing an obstacle: going astern",
}
"""Controller states whose start is an event, with the event's detail."""


@dataclasses.dataclass(frozen=True)
class Event:
    """Something that happened at time ``t`` [s]; ``kind`` is read as an :class:`EventKind`."""

    t: float
    kind: EventKind
    detail: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", EventKind(self.kind))  # a typo'd kind fails here

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"t": self.t, "kind": str(self.kind), "detail": self.detail}
