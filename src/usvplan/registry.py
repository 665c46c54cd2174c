"""Explicit registries of named components (planners, smoothers, critics, ...).

A registry maps a name to ``"module:attribute"`` and imports the component only
when it is asked for, so the table is explicit (one line per component, no
if/elif chain, no import side effects) and cheap to load. A component class has
a class attribute ``Params`` (a :class:`~usvplan.params.Params` dataclass) and an
``__init__(self, params)``.

Examples
--------
>>> reg = Registry("thing", {"atomic": "usvplan._atomic:atomic_write"})
>>> reg.names()
['atomic']
>>> reg.get("nope")
Traceback (most recent call last):
...
usvplan.errors.UnknownComponent: unknown thing 'nope' (known: atomic)
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Mapping
from typing import Any, ClassVar

from usvplan.errors import ParameterError, UnknownComponent
from usvplan.params import Params, from_mapping

__all__ = ["Component", "Registry", "spec_params", "spec_type"]


class Component:
    """Base of a registered part: a ``name``, a ``Params`` dataclass (none by default) and
    ``__init__(params=None)`` (the defaults when ``None``); what a registry builds.

    >>> Component().params
    Component.Params()
    """

    name: ClassVar[str] = ""

    @dataclasses.dataclass(frozen=True)
    class Params(Params):
        pass

    def __init__(self, params: Any = None) -> None:
        self.params = params if params is not None else type(self).Params()


def spec_type(spec: Any) -> Any:
    """The component name of a spec: ``spec`` itself or ``spec["type"]`` (None if missing).

    Every spec is a name or a ``{"type": name, **params}`` mapping; this is the one place
    that tells the two apart.

    >>> spec_type("astar"), spec_type({"type": "jps", "diagonal": True}), spec_type({})
    ('astar', 'jps', None)
    """
    return spec.get("type") if isinstance(spec, Mapping) else spec


def spec_params(spec: Any) -> dict[str, Any]:
    """The parameters of a spec (everything but ``type``; ``{}`` for a bare name).

    >>> spec_params("astar"), spec_params({"type": "jps", "diagonal": True})
    ({}, {'diagonal': True})
    """
    if isinstance(spec, Mapping):
        return {k: v for k, v in spec.items() if k != "type"}
    return {}


class Registry:
    """Name -> lazily imported component."""

    def __init__(self, kind: str, entries: Mapping[str, str]) -> None:
        self.kind = kind
        self._entries: dict[str, Any] = dict(entries)

    def register(self, name: str, target: str | Any) -> None:
        """Add ``name``: a ``"module:attribute"`` string or the component itself.

        For components defined outside the package (a plug-in, a test); a name
        registered already raises :class:`~usvplan.errors.ParameterError`.

        >>> reg = Registry("thing", {})
        >>> reg.register("mine", dict)
        >>> reg.get("mine") is dict
        True
        """
        if not isinstance(name, str) or not name or name in self._entries:
            raise ParameterError(f"{self.kind} {name!r}: empty or registered already")
        self._entries[name] = target

    def unregister(self, name: str) -> None:
        """Remove ``name`` (a plug-in's clean-up); unknown names raise ``UnknownComponent``."""
        self.get(name)
        del self._entries[name]

    def names(self) -> list[str]:
        """Registered names, sorted."""
        return sorted(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def get(self, name: str) -> Any:
        """The component registered as ``name``."""
        if not isinstance(name, str) or name not in self._entries:
            known = ", ".join(self.names())
            raise UnknownComponent(f"unknown {self.kind} {name!r} (known: {known})")
        entry = self._entries[name]
        if not isinstance(entry, str):
            return entry
        module, _, attr = entry.partition(":")
        return getattr(importlib.import_module(module), attr)

    def make(
        self, spec: str | Mapping[str, Any], where: str | None = None, **overrides: Any
    ) -> Any:
        """Build a component from a name or a ``{"type": name, **params}`` mapping.

        ``overrides`` replace keys of ``spec``. Unknown or out-of-range parameters
        raise :class:`~usvplan.errors.ParameterError` naming ``where.key``.
        """
        where = where or self.kind
        if isinstance(spec, str):
            name, params = spec, {}
        elif isinstance(spec, Mapping):
            if "type" not in spec:
                raise ParameterError(f"{where}.type: missing (one of {', '.join(self.names())})")
            name = spec["type"]
            params = {k: v for k, v in spec.items() if k != "type"}
        else:
            raise ParameterError(f"{where}: expected a name or a mapping with 'type', got {spec!r}")
        params.update(overrides)
        cls = self.get(name)
        return cls(from_mapping(cls.Params, params, where))
