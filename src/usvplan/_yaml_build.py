"""The values of a composed YAML node tree, as PyYAML's ``SafeConstructor`` builds them.

PyYAML's constructor is Python even under libyaml, and pays for its generality on
every node: a memo and a recursion guard per node, a generator per collection, a
method lookup and ``construct_scalar`` per scalar. For the scenarios of issue 23
(10 000 obstacles) that is 1.3 s of CPU per MB. :func:`build` builds the same
values in one recursive pass over the collections: plain strings are taken as they
are, floats and decimal integers by one call of ``float`` / ``int`` (the cases
where that call gives what the YAML 1.1 rules give; every other scalar goes to
the loader's own constructor of its tag), mappings with the duplicate-key check
of :class:`DuplicateKeyError`. An anchored node met again by an alias is the same
object, as with PyYAML (recursive documents included).

A document with anything else -- a merge key ``<<``, a ``=`` value key, ``!!set``,
``!!omap``, ``!!pairs``, a tag without a safe constructor, a collection as a key --
is built by the loader's own constructor instead (:class:`_Unusual`), so that its
result and its errors are PyYAML's.
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

__all__ = ["DuplicateKeyError", "build"]

_STR = "tag:yaml.org,2002:str"
_FLOAT = "tag:yaml.org,2002:float"
_INT = "tag:yaml.org,2002:int"
_NULL = "tag:yaml.org,2002:null"
_BOOL = "tag:yaml.org,2002:bool"
_SEQ = "tag:yaml.org,2002:seq"
_MAP = "tag:yaml.org,2002:map"
# scalar tags whose safe constructor is a plain function of the node's text (the
# collection tags' constructors are generators and stay with PyYAML)
_SCALAR_TAGS = frozenset(
    {_STR, _FLOAT, _INT, _NULL, _BOOL, "tag:yaml.org,2002:timestamp", "tag:yaml.org,2002:binary"}
)
_BOOLS = yaml.constructor.SafeConstructor.bool_values


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A mapping key given twice; ``str`` is one line naming the key and both lines."""

    def __init__(self, key: Any, first: yaml.Mark, again: yaml.Mark) -> None:
        super().__init__(None, first, f"found duplicate key {key!r}", again)
        self.key = key

    def __str__(self) -> str:
        first, again = self.context_mark.line + 1, self.problem_mark.line + 1
        return f"duplicate key {self.key!r} on line {again} (first on line {first})"


class _Unusual(Exception):
    """Raised inside :func:`build`: the document needs PyYAML's full constructor."""


def build(loader: Any, root: Any) -> Any:
    """The value of node ``root`` composed by ``loader`` (a safe PyYAML loader whose
    mapping constructor refuses duplicate keys), equal to
    ``loader.construct_document(root)``.

    Raises
    ------
    DuplicateKeyError
        A mapping key given twice (naming both lines).
    yaml.YAMLError
        What PyYAML's constructor raises for the document (e.g. an unknown tag).
    """
    try:
        return _Builder(loader).value(root)
    except _Unusual:
        return loader.construct_document(root)  # the nodes are untouched: build only reads


class _Builder:
    """One document's pass; ``memo`` maps ``id(node)`` of each collection to its value
    (the nodes live as long as the builder: ids are not reused meanwhile)."""

    def __init__(self, loader: Any) -> None:
        self.loader = loader
        self.constructors = type(loader).yaml_constructors
        self.memo: dict[int, Any] = {}

    def value(self, node: Any) -> Any:
        if node.__class__ is ScalarNode:
            return self.scalar(node)
        return self.collection(node)

    def scalar(self, node: Any) -> Any:
        tag, text = node.tag, node.value
        if tag == _STR:
            return text
        try:
            if tag == _FLOAT:
                # PyYAML: sign * float(text without '_', lowered, sign stripped); one
                # float() call gives the same wherever it succeeds (float() accepts
                # single '_' between digits, any case, a sign and surrounding blanks);
                # '.inf', '1:30.5' and the like raise here and go to PyYAML
                return float(text)
            if tag == _INT:
                digits = text[1:] if text[:1] in ("-", "+") else text
                # a leading 0 is octal (or 0b / 0x) in YAML 1.1, decimal for int()
                if digits[:1] != "0" or len(digits) == 1:
                    return int(text)
            elif tag == _NULL:
                return None
            elif tag == _BOOL:
                return _BOOLS[text.lower()]
        except (ValueError, KeyError):
            pass  # PyYAML's constructor of the tag decides (and words its error)
        if tag not in _SCALAR_TAGS:
            raise _Unusual
        return self.constructors[tag](self.loader, node)

    def collection(self, node: Any) -> Any:
        memo, key = self.memo, id(node)
        if key in memo:  # an alias of a node built before (or being built: recursion)
            return memo[key]
        if node.__class__ is SequenceNode and node.tag == _SEQ:
            items: list[Any] = []
            memo[key] = items
            append, scalar, collection = items.append, self.scalar, self.collection
            for item in node.value:
                if item.__class__ is ScalarNode:
                    # the commonest scalars inline: a call less per number and word
                    if item.tag == _FLOAT:
                        try:
                            append(float(item.value))
                            continue
                        except ValueError:
                            pass
                    elif item.tag == _STR:
                        append(item.value)
                        continue
                    append(scalar(item))
                else:
                    append(collection(item))
            return items
        if node.__class__ is MappingNode and node.tag == _MAP:
            return self.mapping(node, key)
        raise _Unusual  # !!set, !!omap, !!pairs, a tag of its own, a scalar's tag

    def mapping(self, node: Any, key: int) -> dict[Any, Any]:
        out: dict[Any, Any] = {}
        self.memo[key] = out
        # every key first, then the values: the duplicate reported is the one PyYAML's
        # order finds (a mapping's own keys before those of the mappings inside it)
        for key_node, value_node in node.value:
            if key_node.__class__ is not ScalarNode:
                raise _Unusual  # a collection as a key: PyYAML's error (unhashable)
            tag = key_node.tag
            if tag == _STR:
                name = key_node.value
            elif tag not in _SCALAR_TAGS:
                raise _Unusual  # a merge key '<<', a '=' value key, a tag of its own
            else:
                name = self.scalar(key_node)
            if name in out:
                raise DuplicateKeyError(name, _first_mark(self, node, name), key_node.start_mark)
            out[name] = value_node  # replaced below (values only: the dict keeps its size)
        for name, value_node in out.items():
            if value_node.__class__ is ScalarNode:
                out[name] = value_node.value if value_node.tag == _STR else self.scalar(value_node)
            else:
                out[name] = self.collection(value_node)
        return out


def _first_mark(builder: _Builder, node: Any, name: Any) -> yaml.Mark:
    """Where the key equal to ``name`` first appears in mapping ``node`` (an error path)."""
    for key_node, _ in node.value:
        # `is` as the dict's own lookup: PyYAML gives every '.nan' its one NaN object,
        # which a dict finds again though it equals nothing
        found = builder.scalar(key_node)
        if found is name or found == name:
            return key_node.start_mark
    raise AssertionError("a duplicate key has a first occurrence")  # pragma: no cover
