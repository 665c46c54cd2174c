"""The strict YAML loader: duplicate keys are errors, everything else is safe_load."""

from __future__ import annotations

import pytest
import yaml
from hypothesis import example, given
from hypothesis import strategies as st

from usvplan._yaml import DuplicateKeyError, load_yaml


@pytest.mark.parametrize(
    ("text", "key", "first", "again"),
    [
        ("a: 1\nb: 2\na: 3\n", "a", 1, 3),
        ("dwa:\n  dt: 0.1\n  alpha: 1\n  dt: 0.2\n", "dt", 2, 4),  # nested
        ("obstacles:\n  - {radius: 1, radius: 2}\n", "radius", 2, 2),  # flow, in a list
        ("1: a\n0x1: b\n", 1, 1, 2),  # equal after resolution
    ],
)
def test_duplicate_key_is_an_error_with_both_lines(text, key, first, again):
    with pytest.raises(DuplicateKeyError) as info:
        load_yaml(text)
    assert info.value.key == key
    assert str(info.value) == f"duplicate key {key!r} on line {again} (first on line {first})"
    assert isinstance(info.value, yaml.YAMLError)  # callers catch this


def test_merged_keys_may_be_overridden():
    text = "base: &b {dt: 0.1, alpha: 1}\ndwa:\n  <<: *b\n  dt: 0.2\n"
    assert load_yaml(text) == {"base": {"dt": 0.1, "alpha": 1}, "dwa": {"dt": 0.2, "alpha": 1}}


def test_other_errors_are_pyyaml_s():
    with pytest.raises(yaml.YAMLError):
        load_yaml("a: [1, 2\n")
    with pytest.raises(yaml.YAMLError):
        load_yaml("? [1, 2]\n: x\n")  # unhashable key: safe_load's own error
    with pytest.raises(yaml.YAMLError):
        load_yaml("!!python/object:os.system {}\n")  # still a safe loader


documents = st.recursive(
    st.none() | st.booleans() | st.integers() | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=20,
)


@given(documents)
def test_same_as_safe_load_without_duplicates(doc):
    text = yaml.safe_dump(doc)
    assert load_yaml(text) == yaml.safe_load(text)


# -- the builder of usvplan._yaml_build against PyYAML's own constructor ----------------
# spellings whose YAML 1.1 value differs from what float() / int() alone would give, or
# that take PyYAML's constructor (timestamps, explicit tags, merge keys, !!set, ...)
SPELLINGS = [
    "1", "-1", "+1", "0", "-0", "007", "-007", "0o7", "0x1F", "-0x1F", "0b101", "1_000",
    "0_10", "190:20:30", "1.5", "-1.5", "+1.5", "1.", ".5", "1.5e+3", "1.5E-3", "1e5",
    "1_0.5", "-0.0", ".inf", "-.Inf", "+.INF", ".nan", "1:30.5", "yes", "No", "TRUE", "off",
    "y", "~", "null", "Null", "", "2001-12-14t21:59:43.10-05:00", "2002-12-14", "'1.5'",
    '"007"', "!!str 12", "!!float 1", "!!int 12", "!!float '1_0'", "!!float ' 2.5 '",
    "!!int ' 010'", "!!int '0_10'", "!!int '+-5'", "!!float '+-5'", "!!float १२",
    "!!bool yes", "!!null x", "! 12", "abc", "'a b'", "१२", "=", "!!binary aGVsbG8=",
    "!!set {a, b}", "!!omap [a: 1]", "!unknown 1", "&a 3", "*a", "<<",
]  # fmt: skip

flow = st.recursive(
    st.sampled_from(SPELLINGS),
    lambda inner: (
        st.lists(inner, max_size=4).map(lambda xs: "[" + ", ".join(xs) + "]")
        | st.lists(st.tuples(st.sampled_from(SPELLINGS), inner), max_size=4).map(
            lambda kv: "{" + ", ".join(f"{k}: {v}" for k, v in kv) + "}"
        )
        | st.tuples(st.sampled_from(["&b ", "&c "]), inner).map("".join)
        | st.sampled_from(["*b", "*c", "{<<: *b, k: 1}", "{<<: [*b, *c]}"])
    ),
    max_leaves=12,
)


def _outcome(load, text):
    """A comparable result: the value's repr (``-0.0``, NaN and types included) and
    its aliasing, or the error's type and one-line text."""
    try:
        value = load(text)
    except (yaml.YAMLError, ValueError, KeyError) as exc:
        return type(exc).__name__, " ".join(str(exc).split())
    return "value", repr(value), _shared(value)


def _shared(value, seen=None):
    """Positions of the collections met more than once (anchors and aliases)."""
    seen = {} if seen is None else seen
    if isinstance(value, list | dict):
        if id(value) in seen:
            return [seen[id(value)]]
        seen[id(value)] = len(seen)
        items = value.values() if isinstance(value, dict) else value
        return [s for item in items for s in _shared(item, seen)]
    return []


def _pyyaml(text):
    from usvplan._yaml import _StrictLoader

    return yaml.load(text, Loader=_StrictLoader)  # the constructor load_yaml used before


@given(st.lists(st.tuples(st.sampled_from(SPELLINGS), flow), min_size=1, max_size=5))
@example(pairs=[(".nan", "1"), (".nan", "1")])  # one NaN object: a duplicate key
def test_values_and_errors_are_pyyaml_s(pairs):
    text = "".join(f"k{i}{key}: {value}\n" for i, (key, value) in enumerate(pairs))
    assert _outcome(load_yaml, text) == _outcome(_pyyaml, text)
    flow_text = "{" + ", ".join(f"{key}: {value}" for key, value in pairs) + "}"
    assert _outcome(load_yaml, flow_text) == _outcome(_pyyaml, flow_text)


@pytest.mark.parametrize("spelling", SPELLINGS)
def test_every_spelling_alone_and_in_a_list(spelling):
    for text in (f"a: {spelling}\n", f"- {spelling}\n- [{spelling}, x]\n", f"{spelling}\n"):
        assert _outcome(load_yaml, text) == _outcome(_pyyaml, text)
        if _outcome(_pyyaml, text)[0] == "value":  # no duplicate key: safe_load agrees
            assert _outcome(load_yaml, text) == _outcome(yaml.safe_load, text)


def test_an_alias_is_the_anchored_object_recursion_included():
    data = load_yaml("a: &x [1, {b: 2}]\nb: *x\nc: &r [*r]\n")
    assert data["a"] is data["b"] and data["a"][1] is data["b"][1]
    assert data["c"][0] is data["c"]


@pytest.mark.parametrize(
    ("text", "key", "first", "again"),
    [
        ("obstacles:\n  - {radius: 1}\n  - {radius: 2,\n     radius: 3}\n", "radius", 3, 4),
        ("a:\n  - - {x: 1}\n    - {y: 1, 'y': 2}\n", "y", 3, 3),  # quoted: the same key
        ("a: {1.0: x}\nb: {1: x, 1.0: y}\n", 1.0, 2, 2),  # 1 == 1.0, as for safe_load's dict
        ("a: {yes: 1, true: 2}\n", True, 1, 1),
    ],
)
def test_duplicate_keys_deep_in_flow_and_block_name_both_lines(text, key, first, again):
    with pytest.raises(DuplicateKeyError) as info:
        load_yaml(text)
    assert info.value.key == key
    assert str(info.value) == f"duplicate key {key!r} on line {again} (first on line {first})"
    assert _outcome(load_yaml, text) == _outcome(_pyyaml, text)


def test_counting_names_the_key_path_before_values_are_built():
    from usvplan._yaml import count_sequence_items

    seen = []
    text = b"obstacles:\n  - {trajectory: [[0, 1, 2], [1, 1, 2]]}\n  - &o {radius: 1}\n  - *o\n"
    data = count_sequence_items(text, lambda path, index: seen.append((path, index)))
    assert data == yaml.safe_load(text)
    # the alias (third obstacle) is the anchored node again: not composed, not counted
    assert seen == [
        (("obstacles",), 0),
        (("obstacles", 0, "trajectory"), 0),
        (("obstacles", 0, "trajectory"), 1),
        (("obstacles",), 1),
    ]
