"""Checks of scenario values that name the key path in their error (``obstacles[2].speed``).

Numbers must be finite and within the bounds of :mod:`usvplan.limits` (a 400-digit
integer is refused here, not by an ``OverflowError`` deep in numpy).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from usvplan.errors import ScenarioError
from usvplan.limits import MAX_COORDINATE, MAX_ROLLOUT_POINTS, MAX_SPEED, MAX_TIME, check_count

if TYPE_CHECKING:
    from usvplan.control.dwa.controller import DWAParams
    from usvplan.sim.settings import SimSettings

__all__ = [
    "check_work",
    "is_number",
    "is_number_like",
    "numbers",
    "points",
    "positive",
    "shown",
    "speeds_within_limit",
]


def check_work(settings: SimSettings, controller_params: Any, n_obstacles: int) -> None:
    """Refuse a run whose memory would exceed :mod:`usvplan.limits` before it starts
    (the DWA's rollouts, when the controller is the DWA, and the trace)."""
    from usvplan.control.dwa.params import DWAParams

    if isinstance(controller_params, DWAParams):
        _check_rollouts(controller_params)
    physics = math.ceil(settings.time_limit / settings.physics_dt)
    check_count(
        "obstacles",
        physics * n_obstacles,
        "MAX_TRACK_VALUES",
        f"obstacle positions in the trace ({n_obstacles} obstacles x {physics} physics steps)",
    )


def _check_rollouts(dwa: DWAParams) -> None:
    ratio = dwa.predict_time / dwa.dt
    if not math.isfinite(ratio):
        raise ScenarioError(
            f"dwa.predict_time: {dwa.predict_time} s over dt {dwa.dt} s is not a finite "
            f"number of rollout steps (at most {MAX_ROLLOUT_POINTS} poses; see docs/limits.md)"
        )
    steps = math.ceil(ratio)
    samples = 3 + (dwa.v_samples + 1) * (dwa.omega_samples + 2)  # docs/simulation.md, dwa
    formula = "3 + (v_samples + 1) x (omega_samples + 2)"
    if dwa.braking_samples:  # a braking copy of every constant-speed sample under way
        samples += dwa.v_samples * (dwa.omega_samples + 2)
        formula = "3 + (2 v_samples + 1) x (omega_samples + 2), braking_samples"
    check_count(
        "dwa",
        samples * steps,
        "MAX_ROLLOUT_POINTS",
        f"rollout poses per control step ({samples} samples = {formula}, x {steps} steps = "
        "ceil(predict_time / dt))",
    )


def is_number(v: Any) -> bool:
    """A real number (not bool, numpy scalars included) finite as a float."""
    if isinstance(v, np.generic) and not isinstance(v, np.bool_):
        v = v.item()
    if not isinstance(v, int | float) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:  # a 400-digit integer: finite, but not a float
        return False


def is_number_like(v: Any) -> bool:
    """A number of any size, finite or not (not bool)."""
    return isinstance(v, int | float | np.number) and not isinstance(v, bool)


def shown(v: Any) -> str:
    """``repr`` of a value for a message; a 400-digit integer shown by its size."""
    text = repr(v)
    return text if len(text) <= 40 else f"{text[:12]}...({len(text)} characters)"


def numbers(
    value: Any, where: str, n: int, limit: float = math.inf, unit: str = "m"
) -> tuple[float, ...]:
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != n:
        raise ScenarioError(f"{where}: expected a list of {n} numbers, got {shown(value)}")
    for i, v in enumerate(value):
        if not is_number(v):
            raise ScenarioError(f"{where}[{i}]: expected a finite number, got {shown(v)}")
        if abs(float(v)) > limit:
            raise ScenarioError(
                f"{where}[{i}]: |{float(v):.6g}| is above {limit:g} [{unit}] (see docs/limits.md)"
            )
    return tuple(float(v) for v in value)


def positive(
    item: Mapping[str, Any], key: str, where: str, unit: str, limit: float = math.inf
) -> float:
    v = item[key]
    if isinstance(v, str) and unit in ("m", "m/s"):  # "10 kn", "0.5 nm" (usvplan.marine)
        from usvplan.marine import parse_length, parse_speed

        try:
            v = (
                parse_length(v, f"{where}.{key}")
                if unit == "m"
                else parse_speed(v, f"{where}.{key}")
            )
        except ValueError as exc:
            raise ScenarioError(str(exc)) from None
    if not is_number(v):
        raise ScenarioError(f"{where}.{key}: expected a finite number, got {shown(v)}")
    if v <= 0:
        raise ScenarioError(f"{where}.{key}: must be > 0 [{unit}], got {v!r}")
    if v > limit:
        raise ScenarioError(
            f"{where}.{key}: must be <= {limit:g} [{unit}], got {v!r} (see docs/limits.md)"
        )
    return float(v)


def points(value: Any, where: str, width: int, min_len: int) -> np.ndarray:
    """``(N, width)`` points ``[x, y]`` or timed ``[t, x, y]`` within :mod:`usvplan.limits`.

    The count over all obstacles is bounded by the caller
    (:data:`~usvplan.limits.MAX_OBSTACLE_POINTS`) before this converts anything.
    """
    if isinstance(value, np.ndarray) and value.ndim == 2:
        value = value.tolist()
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) < min_len:
        raise ScenarioError(f"{where}: expected a list of at least {min_len} points")
    limits = (MAX_TIME, MAX_COORDINATE, MAX_COORDINATE) if width == 3 else (MAX_COORDINATE,) * 2
    out = np.array([numbers(p, f"{where}[{i}]", width) for i, p in enumerate(value)])
    for k, limit in enumerate(limits):
        bad = np.flatnonzero(np.abs(out[:, k]) > limit)
        if bad.size:
            i = int(bad[0])
            raise ScenarioError(
                f"{where}[{i}][{k}]: |{out[i, k]:.6g}| is above {limit:g} (see docs/limits.md)"
            )
    return out


def speeds_within_limit(samples: np.ndarray, where: str) -> None:
    """Refuse timed samples ``[t, x, y]`` between which the mover exceeds MAX_SPEED."""
    step = np.hypot(*np.diff(samples[:, 1:], axis=0).T) / np.diff(samples[:, 0])
    if step.size and not step.max() <= MAX_SPEED:
        i = int(np.argmax(step))
        raise ScenarioError(
            f"{where}[{i + 1}]: moves at {step[i]:.6g} m/s from the sample "
            f"before, above {MAX_SPEED:g} m/s (see docs/limits.md)"
        )
