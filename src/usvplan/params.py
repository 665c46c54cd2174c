"""Parameters declared once: frozen dataclasses whose fields carry unit, range and doc.

Every planner, smoother, vehicle and controller has one parameter class built with
:func:`param` fields and derived from :class:`Params`. The CLI, the YAML loader
and the benchmark sweeps all read the same declaration through
:func:`from_mapping` and :func:`describe`, so a range is written in one place.

Examples
--------
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Demo(Params):
...     speed: float = param(1.0, unit="m/s", low=0.0, doc="cruise speed")
...     mode: str = param("a", choices=("a", "b"), doc="mode")
>>> Demo(speed=2).speed
2.0
>>> from_mapping(Demo, {"speed": 3}, where="vehicle").speed
3.0
>>> from_mapping(Demo, {"sped": 3}, where="vehicle")
Traceback (most recent call last):
...
usvplan.errors.ParameterError: vehicle.sped: unknown parameter (known: mode, speed)
>>> round(from_mapping(Demo, {"speed": "4 kn"}).speed, 4)  # a marine unit, unit m/s
2.0578
>>> Demo(speed=-1.0)
Traceback (most recent call last):
...
usvplan.errors.ParameterError: speed: must be >= 0.0 [m/s], got -1.0
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
import types
import typing
from collections.abc import Mapping
from typing import Any

import numpy as np

from usvplan.errors import ParameterError

__all__ = ["Params", "describe", "from_mapping", "param", "validate"]

_INT64_MIN, _INT64_MAX = -(2**63), 2**63 - 1


def param(
    default: Any,
    *,
    doc: str,
    unit: str = "",
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    choices: tuple[Any, ...] | None = None,
) -> Any:
    """Declare a parameter field with its unit, range and meaning.

    ``low``/``high`` bound the value (closed unless ``low_open``/``high_open``);
    ``choices`` lists the allowed values of a string parameter. ``None`` is only
    accepted where the annotation allows it and is never range-checked. NaN is
    never accepted. Infinity is accepted only on an open-ended side: ``+inf`` where
    ``high`` is None (e.g. an unlimited time budget), ``-inf`` where ``low`` is None;
    a parameter bounded on both sides is always finite.
    """
    meta = {
        "doc": doc,
        "unit": unit,
        "low": low,
        "high": high,
        "low_open": low_open,
        "high_open": high_open,
        "choices": choices,
    }
    if isinstance(default, list | dict | set):
        raise TypeError("mutable defaults are not allowed; use a tuple")
    return dataclasses.field(default=default, metadata=meta)


class Params:
    """Mixin for frozen parameter dataclasses: validates and coerces on creation."""

    def __post_init__(self) -> None:
        validate(self)
        self._check()

    def _check(self) -> None:
        """Cross-field checks; override and raise :class:`ParameterError`."""

    def to_dict(self) -> dict[str, Any]:
        """Return the parameters as a plain dict (tuples become lists)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            out[f.name] = list(value) if isinstance(value, tuple) else value
        return out


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    # once per class: evaluating the string annotations took 0.7 ms per instance,
    # 7 s for the 10 000 obstacles of a scenario
    return typing.get_type_hints(cls)


def _allowed_types(annotation: Any) -> tuple[tuple[type, ...], bool]:
    """Return (concrete types, allows None) of a field annotation."""
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        members = typing.get_args(annotation)
        allows_none = type(None) in members
        concrete: list[type] = []
        for member in members:
            if member is not type(None):
                concrete.extend(_allowed_types(member)[0])
        return tuple(concrete), allows_none
    if origin is tuple:
        return (tuple,), False
    return (annotation,), False


def _short(value: Any) -> str:
    """``repr`` of a value, a 400-digit integer shown by its size."""
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:12]}...({len(text)} characters)"


def _from_text(name: str, value: str) -> Any:
    """A float field's number written as text: YAML 1.1 reads ``1e1`` (no dot) as a
    string, so ``--param step_size=1e1`` arrives as ``'1e1'``. Integer fields take
    no text (a count is written as digits, which YAML reads as an int)."""
    try:
        return float(value.strip())
    except ValueError:
        raise ParameterError(f"{name}: expected float, got {_short(value)}") from None


def _coerce(name: str, value: Any, annotation: Any) -> Any:
    kinds, allows_none = _allowed_types(annotation)
    if isinstance(value, np.generic):  # np.float32(2.0), np.int64(3), np.bool_(True)
        value = value.item()
    elif isinstance(value, np.ndarray) and value.ndim == 1 and tuple in kinds:
        value = value.tolist()  # a pair given as an array
    if isinstance(value, str) and str not in kinds and float in kinds:
        value = _from_text(name, value)
    if value is None:
        if allows_none:
            return None
        raise ParameterError(f"{name}: must not be null")
    if bool in kinds:
        if isinstance(value, bool):
            return value
        if kinds == (bool,):
            raise ParameterError(f"{name}: expected true or false, got {_short(value)}")
    if float in kinds and isinstance(value, int | float) and not isinstance(value, bool):
        try:
            value = float(value)
        except OverflowError:  # an int beyond float range, e.g. 10**400 from YAML
            raise ParameterError(f"{name}: number too large, got {_short(value)}") from None
        if math.isnan(value):
            raise ParameterError(f"{name}: must be a number, got NaN")
        return value
    if int in kinds and not isinstance(value, bool):
        if isinstance(value, float) and value.is_integer() and float not in kinds:
            value = int(value)
        if isinstance(value, int):
            if not _INT64_MIN <= value <= _INT64_MAX:  # numpy and numba kernels use int64
                raise ParameterError(
                    f"{name}: outside the 64-bit integer range, got {_short(value)}"
                )
            return int(value)
    if str in kinds and isinstance(value, str):
        return value
    if tuple in kinds and isinstance(value, list | tuple):
        tuple_type = next(a for a in _flatten(annotation) if typing.get_origin(a) is tuple)
        args = typing.get_args(tuple_type)
        if not args:
            return tuple(value)
        if len(args) == 2 and args[1] is Ellipsis:  # tuple[T, ...]: any length
            items = [args[0]] * len(value)
        else:  # tuple[A, B]: exactly these
            if len(value) != len(args):
                raise ParameterError(f"{name}: expected {len(args)} items, got {len(value)}")
            items = list(args)
        return tuple(
            v if item is Any else _coerce(f"{name}[{i}]", v, item)
            for i, (v, item) in enumerate(zip(value, items, strict=True))
        )
    expected = " or ".join(k.__name__ for k in kinds) + (" or null" if allows_none else "")
    raise ParameterError(f"{name}: expected {expected}, got {_short(value)}")


_WITH_UNIT = re.compile(r"\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*[A-Za-z][A-Za-z/]*\s*$")


def _with_unit(name: str, value: Any, unit: str) -> Any:
    """A length or speed written with a marine unit (``"0.5 nm"``, ``"2 cables"``,
    ``"10 kn"``; :mod:`usvplan.marine`) as the number in the field's unit, m or m/s;
    anything else unchanged (a plain number in text is read by :func:`_coerce`)."""
    if not isinstance(value, str) or unit not in ("m", "m/s") or not _WITH_UNIT.match(value):
        return value
    from usvplan.marine import parse_length, parse_speed

    return parse_length(value, name) if unit == "m" else parse_speed(value, name)


def _flatten(annotation: Any) -> list[Any]:
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        return [a for a in typing.get_args(annotation)]
    return [annotation]


def validate(obj: Any, where: str = "") -> None:
    """Coerce and range-check every field of a :class:`Params` instance in place.

    Raises
    ------
    ParameterError
        Naming the field (prefixed by ``where``), the expected range and the value.
    """
    hints = _hints(type(obj))
    prefix = f"{where}." if where else ""
    for f in dataclasses.fields(obj):
        name = prefix + f.name
        value = _with_unit(name, getattr(obj, f.name), f.metadata.get("unit", ""))
        value = _coerce(name, value, hints[f.name])
        object.__setattr__(obj, f.name, value)
        meta = f.metadata
        if value is None or not meta:
            continue
        choices = meta.get("choices")
        if choices is not None and value not in choices:
            allowed = ", ".join(map(str, choices))
            raise ParameterError(f"{name}: expected one of {allowed}, got {_short(value)}")
        unit = f" [{meta['unit']}]" if meta.get("unit") else ""
        values = value if isinstance(value, tuple) else (value,)
        for v in values:
            if not isinstance(v, int | float) or isinstance(v, bool):
                continue
            low, high = meta.get("low"), meta.get("high")
            if low is not None and (v <= low if meta["low_open"] else v < low):
                op = ">" if meta["low_open"] else ">="
                raise ParameterError(f"{name}: must be {op} {low}{unit}, got {v!r}")
            if high is not None and (v >= high if meta["high_open"] else v > high):
                op = "<" if meta["high_open"] else "<="
                raise ParameterError(f"{name}: must be {op} {high}{unit}, got {v!r}")
            # inf only where the range is open-ended on that side (see param())
            if isinstance(v, float) and math.isinf(v) and (high if v > 0 else low) is not None:
                raise ParameterError(f"{name}: must be finite, got {v!r}")


def from_mapping(cls: type, mapping: Mapping[str, Any] | None, where: str = "") -> Any:
    """Build parameter class ``cls`` from a mapping, rejecting unknown keys.

    Parameters
    ----------
    cls : type
        A frozen dataclass derived from :class:`Params`.
    mapping : Mapping or None
        Keys are field names; ``None`` gives the defaults.
    where : str
        Dotted location used in error messages, e.g. ``"planner"``.
    """
    if mapping is None:
        mapping = {}
    prefix = f"{where}." if where else ""
    if not isinstance(mapping, Mapping):
        raise ParameterError(f"{where or 'parameters'}: expected a mapping, got {_short(mapping)}")
    known = {f.name for f in dataclasses.fields(cls)}
    for key in mapping:
        if key not in known:
            names = ", ".join(sorted(known))
            raise ParameterError(f"{prefix}{key}: unknown parameter (known: {names})")
    obj = cls.__new__(cls)
    for f in dataclasses.fields(cls):
        object.__setattr__(obj, f.name, mapping.get(f.name, f.default))
    validate(obj, where)
    obj._check()
    return obj


def describe(cls: type) -> list[dict[str, Any]]:
    """List the declared parameters of ``cls``: name, default, unit, range, doc.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class P(Params):
    ...     w: float = param(1.5, low=1.0, doc="heuristic weight")
    >>> describe(P)[0]["range"]
    '[1.0, inf)'
    """
    rows = []
    for f in dataclasses.fields(cls):
        meta = f.metadata
        if meta.get("choices"):
            rng = "{" + ", ".join(map(str, meta["choices"])) + "}"
        elif meta.get("low") is not None or meta.get("high") is not None:
            lo = "-inf" if meta.get("low") is None else meta["low"]
            hi = "inf" if meta.get("high") is None else meta["high"]
            rng = ("(" if meta.get("low_open") or meta.get("low") is None else "[") + f"{lo}, {hi}"
            rng += ")" if meta.get("high_open") or meta.get("high") is None else "]"
        else:
            rng = ""
        rows.append(
            {
                "name": f.name,
                "default": f.default,
                "unit": meta.get("unit", ""),
                "range": rng,
                "doc": meta.get("doc", ""),
            }
        )
    return rows
