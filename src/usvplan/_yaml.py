"""YAML input that refuses a key given twice in one mapping.

PyYAML's ``safe_load`` keeps the last of two equal keys without a word, so a
scenario with ``dwa:`` written twice silently loses the first block: a wrong
answer, not an error. :func:`load_yaml` is ``safe_load`` with one more check. Its
error, :class:`DuplicateKeyError`, is a ``yaml.YAMLError`` whose message is one
line naming the key and both of its lines; every caller already turns that into
its own typed error. Keys brought in by a merge (``<<: *anchor``) may be
overridden, as YAML intends.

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

import os
from pathlib import Path
from typing import Any

import yaml

from usvplan.errors import ScenarioError

__all__ = ["DuplicateKeyError", "load_yaml", "read_yaml_file"]

_MERGE_TAG = "tag:yaml.org,2002:merge"


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A mapping key given twice; ``str`` is one line naming the key and both lines."""

    def __init__(self, key: Any, first: yaml.Mark, again: yaml.Mark) -> None:
        super().__init__(None, first, f"found duplicate key {key!r}", again)
        self.key = key

    def __str__(self) -> str:
        first, again = self.context_mark.line + 1, self.problem_mark.line + 1
        return f"duplicate key {self.key!r} on line {again} (first on line {first})"


class _StrictLoader(yaml.SafeLoader):
    """``SafeLoader`` whose mappings refuse duplicate keys."""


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


def load_yaml(text: str) -> Any:
    """Parse ``text`` like ``yaml.safe_load``, refusing a mapping key given twice.

    Raises
    ------
    yaml.YAMLError
        Bad YAML, or a duplicate key (:class:`DuplicateKeyError`).
    """
    return yaml.load(text, Loader=_StrictLoader)  # a SafeLoader: no arbitrary objects


def read_yaml_file(path: str | os.PathLike[str]) -> Any:
    """:func:`load_yaml` of a UTF-8 file, every failure to parse a :class:`ScenarioError`
    that names the file in one line (a missing or unreadable file stays an ``OSError``).
    """
    where = os.fspath(path)
    try:
        return load_yaml(Path(path).read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{where}: not valid YAML: {' '.join(str(exc).split())}") from None
    except RecursionError:  # PyYAML recurses once per nesting level
        raise ScenarioError(f"{where}: not valid YAML: nested too deeply") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{where}: not a UTF-8 text file (byte {exc.start})") from None
