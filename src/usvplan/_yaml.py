"""YAML input that refuses a key given twice in one mapping.

PyYAML's ``safe_load`` keeps the last of two equal keys without a word, so a
scenario with ``dwa:`` written twice silently loses the first block: a wrong
answer, not an error. :func:`load_yaml` is ``safe_load`` with one more check. Its
error, :class:`DuplicateKeyError`, is a ``yaml.YAMLError`` whose message is one
line naming the key and both of its lines; every caller already turns that into
its own typed error. Keys brought in by a merge (``<<: *anchor``) may be
overridden, as YAML intends.

Files are bounded before they are parsed (:func:`read_yaml_file`): a file larger
than :data:`usvplan.limits.MAX_SCENARIO_BYTES` is refused from its size, and the
lists that the scenario limits bound (``obstacles``, their ``waypoints`` and
``trajectory`` points) are counted while the node tree is composed, so that
200 000 obstacles are refused at the 10 001st, before the rest is read and before
any value is built (:class:`usvplan.limits.ScenarioCounts`).

Speed: PyYAML's C parser (libyaml, ``CSafeLoader``) composes the node tree where
it is installed, with a shorter tag resolver (:meth:`_FastLoader.resolve`, the
same implicit resolvers); the values are then built by
:func:`usvplan._yaml_build.build`, which gives what PyYAML's ``SafeConstructor``
gives in one pass without its per-node bookkeeping and leaves every rarer
document (merge keys, ``!!set``, ``!!omap``, unknown tags, non-scalar keys) to
PyYAML's own constructor. The cyclic garbage collector is paused meanwhile (it
would walk the growing tree again and again: 3x the time).

Examples
--------
>>> load_yaml("a: 1\\nb: {c: 2}")
{'a': 1, 'b': {'c': 2}}
>>> load_yaml("a: 1\\nb:\\n  c: 2\\na: 3")
Traceback (most recent call last):
...
usvplan._yaml_build.DuplicateKeyError: duplicate key 'a' on line 4 (first on line 1)
"""

from __future__ import annotations

import contextlib
import gc
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import yaml
from yaml.nodes import ScalarNode, SequenceNode

from usvplan._yaml_build import DuplicateKeyError, build
from usvplan.errors import ScenarioError

__all__ = ["DuplicateKeyError", "count_sequence_items", "load_yaml", "read_yaml_file"]

# libyaml's parser where PyYAML was built with it (the wheels are), else PyYAML's own
_SafeBase: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_MERGE_TAG = "tag:yaml.org,2002:merge"
_STR_TAG = "tag:yaml.org,2002:str"
_SEQ_TAG = "tag:yaml.org,2002:seq"
_MAP_TAG = "tag:yaml.org,2002:map"


class _StrictLoader(_SafeBase):  # type: ignore[misc, valid-type]
    """``CSafeLoader`` (or ``SafeLoader``) whose mappings refuse duplicate keys: the
    constructor :func:`usvplan._yaml_build.build` hands the rarer documents to."""


def _construct_mapping(loader: _StrictLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    seen: dict[Any, yaml.Mark] = {}
    for key_node, _ in node.value:
        if key_node.tag == _MERGE_TAG:
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            first = seen.get(key)
        except TypeError:  # unhashable: construct_mapping reports it
            continue
        if first is not None:
            raise DuplicateKeyError(key, first, key_node.start_mark)
        seen[key] = key_node.start_mark
    return loader.construct_mapping(node, deep=True)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)

# SafeLoader's implicit resolvers by first character ('' for the empty scalar), as
# tuples; the generic resolve() concatenates two lists for every scalar. Its wildcard
# and path resolvers are empty for the safe loaders, which _FastLoader relies on.
_IMPLICIT = {c: tuple(r) for c, r in _StrictLoader.yaml_implicit_resolvers.items()}
_GENERIC_RESOLVE = None in _IMPLICIT or bool(_StrictLoader.yaml_path_resolvers)


class _FastLoader(_StrictLoader):
    """:class:`_StrictLoader` whose tag resolution is that of ``Resolver.resolve`` in
    fewer steps, remembered for up to :data:`_REMEMBERED` distinct plain scalars
    (libyaml calls it from C for every node: it was a third of the time to compose;
    keys and many values recur, ``radius`` once per obstacle)."""

    def __init__(self, stream: str | bytes) -> None:
        super().__init__(stream)
        self._tags: dict[str, str] = {}

    def resolve(self, kind: type, value: Any, implicit: Any) -> str:
        if _GENERIC_RESOLVE:  # wildcard or path resolvers (not the safe loaders'): theirs
            return super().resolve(kind, value, implicit)
        if kind is not ScalarNode:
            return _SEQ_TAG if kind is SequenceNode else _MAP_TAG
        if not implicit[0]:  # quoted (or tagged '!'): a string
            return _STR_TAG
        tag = self._tags.get(value)
        if tag is None:
            tag = _STR_TAG
            for candidate, regexp in _IMPLICIT.get(value[:1], ()):
                if regexp.match(value):
                    tag = candidate
                    break
            if len(self._tags) < _REMEMBERED:
                self._tags[value] = tag
        return tag


_REMEMBERED = 65536  # distinct plain scalars whose tag a loader keeps (a few MB at most)


class _CountingLoader(_FastLoader):
    """:class:`_FastLoader` that calls ``on_item(path, index)`` for every item of every
    sequence at most ``depth`` levels deep while libyaml composes the tree (through
    the resolver's descend/ascend hooks, which it calls around every node).

    ``path`` holds the mapping keys (scalars; ``None`` for others) and sequence
    indices down to the sequence; nothing inside a complex key is counted, nor an
    alias (libyaml hands back the anchored node without composing, or resolving,
    anything: the lists it makes long are checked by the scenario's own checks after
    loading, at no cost of parsing). ``on_item`` may raise to stop the parse.
    """

    def __init__(
        self, data: bytes, on_item: Callable[[tuple[Any, ...], int], None], depth: int
    ) -> None:
        super().__init__(data)
        self._on_item, self._depth = on_item, depth
        # the position of each node on the way down from the root: its index in a
        # sequence, its key node in a mapping, None for a key (and for the root)
        self._positions: list[Any] = []
        self._sequence: Any = None  # the sequence of the last item counted ...
        self._sequence_path: tuple[Any, ...] | None = None  # ... and its path

    def descend_resolver(self, current_node: Any, current_index: Any) -> None:
        positions = self._positions
        positions.append(current_index)
        # positions: the root, then the sequence's path (at most depth long), then the item
        if current_index.__class__ is int and len(positions) <= self._depth + 2:
            if current_node is not self._sequence:  # a new sequence: once per sequence
                self._sequence = current_node
                self._sequence_path = _path(positions[1:-1])
            if self._sequence_path is not None:
                self._on_item(self._sequence_path, current_index)

    def ascend_resolver(self) -> None:
        self._positions.pop()


def _path(positions: list[Any]) -> tuple[Any, ...] | None:
    """Keys and indices of ``positions``; None inside a key (not counted)."""
    out: list[Any] = []
    for position in positions:
        if position is None:
            return None
        if position.__class__ is int:
            out.append(position)
        else:
            out.append(position.value if isinstance(position, ScalarNode) else None)
    return tuple(out)


def load_yaml(text: str | bytes) -> Any:
    """Parse ``text`` like ``yaml.safe_load``, refusing a mapping key given twice.

    Raises
    ------
    yaml.YAMLError
        Bad YAML, or a duplicate key (:class:`DuplicateKeyError`).
    """
    return _load(_FastLoader(text))


def count_sequence_items(
    data: bytes, on_item: Callable[[tuple[Any, ...], int], None], depth: int = 3
) -> Any:
    """:func:`load_yaml` of ``data`` that calls ``on_item(path, index)`` for every
    item of every sequence at most ``depth`` levels deep while the node tree is
    composed, before any value is built (see :class:`_CountingLoader`).

    Examples
    --------
    >>> seen = []
    >>> count_sequence_items(b"a: [1, 2]\\nb: {c: [x]}\\n", lambda p, i: seen.append((p, i)))
    {'a': [1, 2], 'b': {'c': ['x']}}
    >>> seen
    [(('a',), 0), (('a',), 1), (('b', 'c'), 0)]
    """
    return _load(_CountingLoader(data, on_item, depth))


def _load(loader: _FastLoader) -> Any:
    """The single document of ``loader``, built by :func:`usvplan._yaml_build.build`
    with the collector paused."""
    try:
        with _collector_paused():
            node = loader.get_single_node()
            return None if node is None else build(loader, node)
    finally:
        loader.dispose()


@contextlib.contextmanager
def _collector_paused() -> Iterator[None]:
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def read_yaml_file(path: str | os.PathLike[str], *, bounded: bool = True) -> Any:
    """:func:`load_yaml` of a UTF-8 scenario-like file, every failure to parse a
    :class:`ScenarioError` that names the file in one line (a missing or unreadable
    file stays an ``OSError``).

    With ``bounded`` (the default) a file above
    :data:`~usvplan.limits.MAX_SCENARIO_BYTES` is refused from its size, and the
    lists of :class:`~usvplan.limits.ScenarioCounts` are counted while the
    node tree is composed, before any value is built: a refusal names the key and the limit.
    """
    from usvplan.limits import ScenarioCounts, check_file_size

    where = os.fspath(path)
    try:
        if bounded:
            check_file_size(path, "MAX_SCENARIO_BYTES")
        data = Path(path).read_bytes()
        data.decode("utf-8")  # libyaml would accept Latin-1 bytes of a UTF-16 guess
        return count_sequence_items(data, ScenarioCounts()) if bounded else load_yaml(data)
    except yaml.YAMLError as exc:
        if "maximum nesting depth" in str(exc):  # libyaml's own guard (1000 levels)
            raise ScenarioError(f"{where}: not valid YAML: nested too deeply") from None
        raise ScenarioError(f"{where}: not valid YAML: {' '.join(str(exc).split())}") from None
    except RecursionError:  # the constructors recurse once per nesting level
        raise ScenarioError(f"{where}: not valid YAML: nested too deeply") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{where}: not a UTF-8 text file (byte {exc.start})") from None
