"""Hypothesis strategies for hostile values: numbers as a file or a command line spells them."""

from __future__ import annotations

import math

from hypothesis import strategies as st

SPECIAL_TEXT = (
    "1e400",
    "-1e400",
    "inf",
    "-inf",
    "nan",
    "1" + "0" * 400,
    "-" + "9" * 400,
    "1e-320",
    "0",
    "-0",
    "-1",
    "1e308",
    "1e1",
    "0x10",
    "1_000",
    "",
    " ",
    "abc",
    "1,2",
    "１",  # a full-width digit
    "\x00",
)


def number_text() -> st.SearchStrategy[str]:
    """A number as a command line would carry it: ordinary, huge, tiny, inf, nan or no number."""
    return st.one_of(
        st.sampled_from(SPECIAL_TEXT),
        st.integers(-(10**30), 10**30).map(str),
        st.integers(-(10**500), 10**500).map(str),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.floats(-1e3, 1e3).map(lambda v: f"{v:g}"),
    )


def yaml_scalar(value: object) -> str:
    """``value`` in YAML flow syntax (``.inf``, ``.nan``, quoted strings)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, list):
        return "[" + ", ".join(yaml_scalar(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {yaml_scalar(v)}" for k, v in value.items()) + "}"
    return '"' + str(value).replace("\\", "\\\\").replace('"', '\\"') + '"'


def yaml_values(*, huge: bool = True) -> st.SearchStrategy[str]:
    """Hostile YAML values: huge integers, inf/nan, tiny floats, strings, lists, maps, null.

    ``huge=False`` keeps integers within float range (below 10^300).
    """
    bound = 10**500 if huge else 10**300
    atoms = st.one_of(
        st.integers(-bound, bound),
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([0, 1, -1, 1e-320, 1e308, 2**63, -(2**63) - 1, True, None]),
        st.text(max_size=8),
    )
    values = st.one_of(
        atoms,
        st.lists(atoms, max_size=4),
        st.dictionaries(st.sampled_from(["a", "x", "type"]), atoms, max_size=2),
    )
    raw_text = ["1e400", "'1e-5'", "~", "[]", "{}", "&a 1", "!!binary AA==", "1" + "0" * 299]
    raw = st.sampled_from(raw_text + (["1" + "0" * 400] if huge else []))
    return st.one_of(values.map(lambda v: "null" if v is None else yaml_scalar(v)), raw)
