"""The strict YAML loader: duplicate keys are errors, everything else is safe_load."""

from __future__ import annotations

import pytest
import yaml
from hypothesis import given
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
