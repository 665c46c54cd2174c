"""Checks of scenario values that name the key path in their error (``obstacles[2].speed``)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from usvplan.errors import ScenarioError

__all__ = ["_is_number", "_numbers", "_points", "_positive"]


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _numbers(value: Any, where: str, n: int) -> tuple[float, ...]:
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != n:
        raise ScenarioError(f"{where}: expected a list of {n} numbers, got {value!r}")
    for i, v in enumerate(value):
        if not _is_number(v):
            raise ScenarioError(f"{where}[{i}]: expected a finite number, got {v!r}")
    return tuple(float(v) for v in value)


def _positive(item: Mapping[str, Any], key: str, where: str, unit: str) -> float:
    v = item[key]
    if not _is_number(v):
        raise ScenarioError(f"{where}.{key}: expected a finite number, got {v!r}")
    if v <= 0:
        raise ScenarioError(f"{where}.{key}: must be > 0 [{unit}], got {v!r}")
    return float(v)


def _points(value: Any, where: str, width: int, min_len: int) -> np.ndarray:
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) < min_len:
        raise ScenarioError(f"{where}: expected a list of at least {min_len} points")
    return np.array([_numbers(p, f"{where}[{i}]", width) for i, p in enumerate(value)])
