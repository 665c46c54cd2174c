"""A scenario's ``obstacles`` list checked for all items at once, when nothing is wrong.

:func:`usvplan.sim.scenario._obstacles` checks one item after the other (its
motion model's ``parse``, a ``Params`` dataclass each, one ``numbers`` check per
point): 0.15 ms an obstacle, 1.5 s for the 10 000 that
:data:`~usvplan.limits.MAX_OBSTACLES` allows. :func:`bulk_obstacles` makes the
same obstacles for the common items -- plain numbers in lists, the three built-in
motion models, ``kind``/``length``/``beam``/``name`` -- with the per-point checks
done by numpy over every point of every obstacle. It is conservative: whatever it
does not take for certain to be valid (a wrong type, a bad number, a unit in
text, a numpy array from Python, a limit reached) makes it return ``None``, and
the caller's item-by-item path then refuses the first bad item with its usual
message (``obstacles[123].radius: ...``) or, for an item only unusual, accepts it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from itertools import chain
from typing import Any

import numpy as np

from usvplan.errors import ScenarioError
from usvplan.limits import MAX_COORDINATE, MAX_OBSTACLE_POINTS, MAX_SPEED, MAX_TIME
from usvplan.sim._vessels import _VESSEL_KEYS, _vessel_hull
from usvplan.sim.obstacles import MovingObstacle

__all__ = ["bulk_obstacles"]

_PLAIN = (float, int)  # exact types: bool, str and numpy scalars take the item path
_MODELS = {
    "trajectory": frozenset({"trajectory", "loop"}),
    "velocity": frozenset({"velocity", "start", "start_time"}),
    "waypoints": frozenset({"waypoints", "speed", "loop", "start_time"}),
}
_MODEL_KEYS = frozenset(_MODELS)
_COMMON = frozenset({"radius", "name", *_VESSEL_KEYS})
_ALLOWED = {name: keys | _COMMON | {name} for name, keys in _MODELS.items()}


class _Unsure(Exception):
    """Inside :func:`bulk_obstacles`: leave the list to the item-by-item path."""


def _number(value: Any, low: float, high: float, open_low: bool = False) -> float:
    """``value`` as a float if it is a plain finite number in ``[low, high]``
    (``(low, high]`` with ``open_low``), else :class:`_Unsure`."""
    if value.__class__ not in _PLAIN:
        raise _Unsure
    try:
        v = float(value)
    except OverflowError:  # a 400-digit integer
        raise _Unsure from None
    if not (low < v <= high if open_low else low <= v <= high):  # also NaN
        raise _Unsure
    return v


def _pair(value: Any, limit: float) -> tuple[float, float]:
    if value.__class__ is not list or len(value) != 2:
        raise _Unsure
    return _number(value[0], -limit, limit), _number(value[1], -limit, limit)


def bulk_obstacles(items: Sequence[Any]) -> tuple[MovingObstacle, ...] | None:
    """The obstacles of ``items`` (at most MAX_OBSTACLES, counted by the caller), or
    ``None`` when any item needs the item-by-item path of
    :func:`usvplan.sim.scenario._obstacles`.

    The motion models are the built-in three of :mod:`usvplan.sim.motion` (the caller
    does not come here when the registry names others).
    """
    try:
        return _bulk(items)
    except _Unsure:
        return None


def _bulk(items: Sequence[Any]) -> tuple[MovingObstacle, ...]:
    # pass 1, per item in Python: the keys and scalars; the point lists gathered
    plans: list[tuple[str, float, dict[str, Any], int, int]] = []
    tracks: dict[int, list[Any]] = {2: [], 3: []}  # every waypoint / sample, in order
    for i, item in enumerate(items):
        if item.__class__ is not dict:
            raise _Unsure
        keys = item.keys()
        kinds = keys & _MODEL_KEYS
        if len(kinds) != 1:
            raise _Unsure
        (kind,) = kinds
        if not keys <= _ALLOWED[kind]:
            raise _Unsure
        hull = None
        if not keys.isdisjoint(_VESSEL_KEYS):
            try:
                hull = _vessel_hull(item, f"obstacles[{i}]")
            except ScenarioError:
                raise _Unsure from None
        if "radius" in item:
            radius = _number(item["radius"], 0.0, MAX_COORDINATE, open_low=True)
        elif hull is not None:
            radius = 0.5 * hull[0]
        else:
            raise _Unsure
        extra: dict[str, Any] = {"hull": hull}
        if "name" in item:
            extra["name"] = item["name"]
        start = end = 0
        if kind == "velocity":
            if "start" not in item:
                raise _Unsure
            extra["velocity"] = _pair(item["velocity"], MAX_SPEED)
            extra["start"] = _pair(item["start"], MAX_COORDINATE)
        else:
            points = item[kind]
            if points.__class__ is not list or not points:
                raise _Unsure
            loop = item.get("loop", False)
            if loop.__class__ is not bool:
                raise _Unsure
            extra["loop"] = loop
            width = 3 if kind == "trajectory" else 2
            start = len(tracks[width])
            tracks[width].extend(points)
            end = len(tracks[width])
            if kind == "waypoints":
                if "speed" not in item:
                    raise _Unsure
                extra["speed"] = _number(item["speed"], 0.0, MAX_SPEED, open_low=True)
        if kind != "trajectory":
            extra["start_time"] = _number(item.get("start_time", 0.0), 0.0, MAX_TIME)
        plans.append((kind, radius, extra, start, end))
    if len(tracks[2]) + len(tracks[3]) > MAX_OBSTACLE_POINTS:
        raise _Unsure  # the item path names the obstacle where the sum passes the limit
    # pass 2, numpy over every point of every obstacle
    tables = {width: _table(points, width) for width, points in tracks.items()}
    _check_samples(tables[3], [(s, e) for kind, _, _, s, e in plans if kind == "trajectory"])
    # pass 3: the obstacles, by the same constructors as the item path, from equal values
    out = []
    for kind, radius, extra, start, end in plans:
        if kind == "trajectory":
            ob = MovingObstacle.from_samples(
                tables[3][start:end], radius=radius, loop=extra["loop"]
            )
        elif kind == "waypoints":
            ob = MovingObstacle.along_waypoints(
                tables[2][start:end],
                speed=extra["speed"],
                radius=radius,
                loop=extra["loop"],
                start_time=extra["start_time"],
            )
        else:
            ob = MovingObstacle.constant_velocity(
                extra["start"], extra["velocity"], radius=radius, start_time=extra["start_time"]
            )
        if extra["hull"] is not None:
            length, beam = extra["hull"]
            ob = dataclasses.replace(ob, vessel=True, length=length, beam=beam)
        if "name" in extra:
            ob = dataclasses.replace(ob, name=str(extra["name"]))
        out.append(ob)
    return tuple(out)


def _table(points: list[Any], width: int) -> np.ndarray:
    """``(N, width)`` floats of ``points`` (lists of plain finite numbers), within the
    limits of :func:`usvplan.sim._checks.points`; else :class:`_Unsure`."""
    if not points:
        return np.zeros((0, width))
    if {p.__class__ for p in points} != {list} or {len(p) for p in points} != {width}:
        raise _Unsure
    if not {v.__class__ for v in chain.from_iterable(points)} <= set(_PLAIN):
        raise _Unsure
    try:
        table = np.array(points, dtype=float)
    except OverflowError:  # an integer beyond float range
        raise _Unsure from None
    limits = np.array((MAX_TIME, MAX_COORDINATE, MAX_COORDINATE)[3 - width :])
    if not (np.abs(table) <= limits).all():  # also NaN and inf
        raise _Unsure
    return table


def _check_samples(table: np.ndarray, spans: list[tuple[int, int]]) -> None:
    """Times strictly increasing and speeds within MAX_SPEED inside every span of
    timed samples ``[t, x, y]`` (the checks of ``SampledTrajectory.parse``)."""
    if len(table) < 2:
        return
    inside = np.ones(len(table) - 1, dtype=bool)  # a step between two samples of one span
    inside[[s - 1 for s, _ in spans if s > 0]] = False
    dt = np.diff(table[:, 0])
    if not (dt[inside] > 0).all():
        raise _Unsure
    # the same elementwise operations as speeds_within_limit, so the same verdict
    step = np.hypot(*np.diff(table[:, 1:], axis=0).T) / np.where(inside, dt, 1.0)
    if not (step[inside] <= MAX_SPEED).all():
        raise _Unsure
