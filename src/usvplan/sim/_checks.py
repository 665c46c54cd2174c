"""Checks of scenario values that name the key path in their error (``obstacles[2].speed``).

Numbers must be finite and within the bounds of :mod:`usvplan.limits` (a 400-digit
integer is refused here, not by an ``OverflowError`` deep in numpy).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from usvplan.errors import ScenarioError
from usvplan.limits import MAX_COORDINATE, MAX_SPEED, MAX_TIME

__all__ = [
    "_is_number",
    "_is_number_like",
    "_numbers",
    "_points",
    "_positive",
    "_shown",
    "_speeds_within_limit",
]


def _is_number(v: Any) -> bool:
    if isinstance(v, np.generic) and not isinstance(v, np.bool_):
        v = v.item()
    if not isinstance(v, int | float) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:  # a 400-digit integer: finite, but not a float
        return False


def _is_number_like(v: Any) -> bool:
    return isinstance(v, int | float | np.number) and not isinstance(v, bool)


def _shown(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 else f"{text[:12]}...({len(text)} characters)"


def _numbers(
    value: Any, where: str, n: int, limit: float = math.inf, unit: str = "m"
) -> tuple[float, ...]:
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != n:
        raise ScenarioError(f"{where}: expected a list of {n} numbers, got {_shown(value)}")
    for i, v in enumerate(value):
        if not _is_number(v):
            raise ScenarioError(f"{where}[{i}]: expected a finite number, got {_shown(v)}")
        if abs(float(v)) > limit:
            raise ScenarioError(
                f"{where}[{i}]: |{float(v):.6g}| is above {limit:g} [{unit}] (see docs/limits.md)"
            )
    return tuple(float(v) for v in value)


def _positive(
    item: Mapping[str, Any], key: str, where: str, unit: str, limit: float = math.inf
) -> float:
    v = item[key]
    if not _is_number(v):
        raise ScenarioError(f"{where}.{key}: expected a finite number, got {_shown(v)}")
    if v <= 0:
        raise ScenarioError(f"{where}.{key}: must be > 0 [{unit}], got {v!r}")
    if v > limit:
        raise ScenarioError(
            f"{where}.{key}: must be <= {limit:g} [{unit}], got {v!r} (see docs/limits.md)"
        )
    return float(v)


def _points(value: Any, where: str, width: int, min_len: int) -> np.ndarray:
    """``(N, width)`` points ``[x, y]`` or timed ``[t, x, y]`` within :mod:`usvplan.limits`.

    The count over all obstacles is bounded by the caller
    (:data:`~usvplan.limits.MAX_OBSTACLE_POINTS`) before this converts anything.
    """
    if isinstance(value, np.ndarray) and value.ndim == 2:
        value = value.tolist()
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) < min_len:
        raise ScenarioError(f"{where}: expected a list of at least {min_len} points")
    limits = (MAX_TIME, MAX_COORDINATE, MAX_COORDINATE) if width == 3 else (MAX_COORDINATE,) * 2
    out = np.array([_numbers(p, f"{where}[{i}]", width) for i, p in enumerate(value)])
    for k, limit in enumerate(limits):
        bad = np.flatnonzero(np.abs(out[:, k]) > limit)
        if bad.size:
            i = int(bad[0])
            raise ScenarioError(
                f"{where}[{i}][{k}]: |{out[i, k]:.6g}| is above {limit:g} (see docs/limits.md)"
            )
    return out


def _speeds_within_limit(samples: np.ndarray, where: str) -> None:
    """Refuse timed samples ``[t, x, y]`` between which the mover exceeds MAX_SPEED."""
    step = np.hypot(*np.diff(samples[:, 1:], axis=0).T) / np.diff(samples[:, 0])
    if step.size and not step.max() <= MAX_SPEED:
        i = int(np.argmax(step))
        raise ScenarioError(
            f"{where}[{i + 1}]: moves at {step[i]:.6g} m/s from the sample "
            f"before, above {MAX_SPEED:g} m/s (see docs/limits.md)"
        )
