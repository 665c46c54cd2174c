"""Typed errors of usvplan.

Every error a user can cause is a subclass of :class:`UsvplanError`, itself a
:class:`ValueError`, so ``except ValueError`` catches all bad input. The CLI turns
any of them into one line on stderr and exit status 2.

Expected planning failures (no path exists, budget spent) are *not* errors: they
are statuses of :class:`usvplan.planning.PlanResult`.
"""

from __future__ import annotations

__all__ = [
    "GoalOccupied",
    "GoalOutOfBounds",
    "InvalidGoal",
    "InvalidQuery",
    "InvalidStart",
    "MapFormatError",
    "OutOfBounds",
    "ParameterError",
    "RouteFormatError",
    "ScenarioError",
    "StartOccupied",
    "StartOutOfBounds",
    "TrafficFormatError",
    "UnknownComponent",
    "UsvplanError",
]


class UsvplanError(ValueError):
    """Base class of every error caused by bad input to usvplan."""


class MapFormatError(UsvplanError):
    """A map file is malformed.

    Parameters
    ----------
    message : str
        What is wrong.
    path : str or os.PathLike, optional
        The file, named in the message.
    line : int, optional
        1-based line number (text formats) where the problem is.
    pixel : tuple of int, optional
        ``(column, row)`` of the offending pixel in file order (images).
    """

    def __init__(
        self,
        message: str,
        path: object | None = None,
        *,
        line: int | None = None,
        pixel: tuple[int, int] | None = None,
    ) -> None:
        where = ""
        if path is not None:
            where = f"{path}"
            if line is not None:
                where += f":{line}"
            if pixel is not None:
                where += f" pixel (col {pixel[0]}, row {pixel[1]})"
            where += ": "
        super().__init__(where + message)
        self.path = path
        self.line = line
        self.pixel = pixel


class OutOfBounds(UsvplanError):
    """A cell or point lies outside the map."""


class InvalidQuery(UsvplanError):
    """A planning query (start, goal) is unusable."""


class InvalidStart(InvalidQuery):
    """The start is malformed, outside the map or blocked."""


class InvalidGoal(InvalidQuery):
    """The goal is malformed, outside the map or blocked."""


class StartOutOfBounds(InvalidStart, OutOfBounds):
    """The start cell is outside the map."""


class GoalOutOfBounds(InvalidGoal, OutOfBounds):
    """The goal cell is outside the map."""


class StartOccupied(InvalidStart):
    """The start cell is an obstacle (or excluded by the planner's safety rules)."""


class GoalOccupied(InvalidGoal):
    """The goal cell is an obstacle (or excluded by the planner's safety rules)."""


class ParameterError(UsvplanError):
    """A parameter is unknown, of the wrong type or out of its range."""


class UnknownComponent(ParameterError):
    """A component (planner, smoother, critic, ...) name is not in its registry."""


class ScenarioError(UsvplanError):
    """A scenario file or dict is invalid; the message names the field."""


class TrafficFormatError(UsvplanError):
    """A vessel-traffic (AIS) file is malformed; the message names the file and line."""


class RouteFormatError(UsvplanError):
    """A route file (GPX, RTZ, GeoJSON, QGC WPL, KML) is malformed; the message names it."""
