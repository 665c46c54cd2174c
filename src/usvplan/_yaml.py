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
``trajectory`` points) are counted in the parser's event stream, so that 200 000
obstacles are refused at the 10 001st, before any Python object is built
(:class:`usvplan.limits.ScenarioCounts`). PyYAML's C parser (libyaml,
``CSafeLoader``) is used where it is installed, with the same constructor and the
same duplicate-key check; the object tree is built with the cyclic garbage
collector paused (it would walk the growing tree again and again: 3x the time).

Examples
--------
>>> load_yaml("a: 1\\nb: {c: 2}")
{'a': 1, 'b': {'c': 2}}
>>> load_yaml("a: 1\\nb:\\n  c: 2\\na: 3")
Traceback (most recent call last):
...
usvplan._yaml.DuplicateKeyError: duplicate key 'a' on line 4 (first on line 1)
"""

from __future__ import annotations

import contextlib
import gc
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import yaml

from usvplan.errors import ScenarioError

__all__ = ["DuplicateKeyError", "count_sequence_items", "load_yaml", "read_yaml_file"]

# libyaml's parser where PyYAML was built with it (the wheels are), else PyYAML's own
_SafeBase: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_KEY = object()  # marks a mapping frame whose next node is a key

_MERGE_TAG = "tag:yaml.org,2002:merge"


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A mapping key given twice; ``str`` is one line naming the key and both lines."""

    def __init__(self, key: Any, first: yaml.Mark, again: yaml.Mark) -> None:
        super().__init__(None, first, f"found duplicate key {key!r}", again)
        self.key = key

    def __str__(self) -> str:
        first, again = self.context_mark.line + 1, self.problem_mark.line + 1
        return f"duplicate key {self.key!r} on line {again} (first on line {first})"


class _StrictLoader(_SafeBase):  # type: ignore[misc, valid-type]
    """``CSafeLoader`` (or ``SafeLoader``) whose mappings refuse duplicate keys."""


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


def load_yaml(text: str | bytes) -> Any:
    """Parse ``text`` like ``yaml.safe_load``, refusing a mapping key given twice.

    Raises
    ------
    yaml.YAMLError
        Bad YAML, or a duplicate key (:class:`DuplicateKeyError`).
    """
    with _collector_paused():
        return yaml.load(text, Loader=_StrictLoader)  # a SafeLoader: no arbitrary objects


@contextlib.contextmanager
def _collector_paused() -> Iterator[None]:
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def count_sequence_items(
    data: bytes, on_item: Callable[[tuple[Any, ...], int], None], depth: int = 3
) -> None:
    """Call ``on_item(path, index)`` for every item of every sequence at most ``depth``
    levels deep, from the parser's events (no object is built; libyaml where present).

    ``path`` holds the mapping keys (scalars; ``None`` for others) and sequence
    indices down to the sequence; an alias counts as one item. ``on_item`` may raise
    to stop the parse. YAML errors are raised as by :func:`load_yaml`.

    Examples
    --------
    >>> seen = []
    >>> count_sequence_items(b"a: [1, 2]\\nb: {c: [x]}\\n", lambda p, i: seen.append((p, i)))
    >>> seen
    [(('a',), 0), (('a',), 1), (('b', 'c'), 0)]
    """
    parser = _SafeBase(data)
    # one frame per open collection: [its path, is a sequence, next index or the key
    # whose value comes next (_KEY: a key comes next), counted?]
    frames: list[list[Any]] = []
    try:
        while parser.check_event():
            event = parser.get_event()
            if isinstance(event, yaml.CollectionEndEvent):
                frames.pop()
                continue
            if not isinstance(event, yaml.NodeEvent) or event.__class__ is yaml.NodeEvent:
                continue
            node_path: tuple[Any, ...] = ()
            counted = True
            if frames:
                frame_path, is_sequence, slot, counted = frames[-1]
                if is_sequence:
                    if counted and len(frame_path) <= depth:
                        on_item(frame_path, slot)
                    node_path = (*frame_path, slot)
                    frames[-1][2] = slot + 1
                elif slot is _KEY:  # this node is a key
                    scalar = isinstance(event, yaml.ScalarEvent)
                    frames[-1][2] = event.value if scalar else None
                    node_path, counted = (*frame_path, None), False  # inside a complex key
                else:
                    node_path = (*frame_path, slot)
                    frames[-1][2] = _KEY
            if isinstance(event, yaml.CollectionStartEvent):
                is_seq = isinstance(event, yaml.SequenceStartEvent)
                frames.append([node_path, is_seq, 0 if is_seq else _KEY, counted])
    finally:
        parser.dispose()


def read_yaml_file(path: str | os.PathLike[str], *, bounded: bool = True) -> Any:
    """:func:`load_yaml` of a UTF-8 scenario-like file, every failure to parse a
    :class:`ScenarioError` that names the file in one line (a missing or unreadable
    file stays an ``OSError``).

    With ``bounded`` (the default) a file above
    :data:`~usvplan.limits.MAX_SCENARIO_BYTES` is refused from its size, and the
    lists of :class:`~usvplan.limits.ScenarioCounts` are counted before the
    objects are built: a refusal names the key and the limit.
    """
    from usvplan.limits import ScenarioCounts, check_file_size

    where = os.fspath(path)
    try:
        if bounded:
            check_file_size(path, "MAX_SCENARIO_BYTES")
        data = Path(path).read_bytes()
        data.decode("utf-8")  # libyaml would accept Latin-1 bytes of a UTF-16 guess
        if bounded:
            count_sequence_items(data, ScenarioCounts())
        return load_yaml(data)
    except yaml.YAMLError as exc:
        if "maximum nesting depth" in str(exc):  # libyaml's own guard (1000 levels)
            raise ScenarioError(f"{where}: not valid YAML: nested too deeply") from None
        raise ScenarioError(f"{where}: not valid YAML: {' '.join(str(exc).split())}") from None
    except RecursionError:  # PyYAML recurses once per nesting level
        raise ScenarioError(f"{where}: not valid YAML: nested too deeply") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{where}: not a UTF-8 text file (byte {exc.start})") from None
