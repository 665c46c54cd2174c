"""Params (coercion, ranges, infinities, unknown keys) and Registry (lazy make)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest
from hypothesis import given
from hypothesis import strategies as st

from usvplan.errors import ParameterError, UnknownComponent
from usvplan.params import Params, describe, from_mapping, param
from usvplan.registry import Registry


@dataclass(frozen=True)
class Demo(Params):
    speed: float = param(1.0, unit="m/s", low=0.0, doc="open-ended above")
    share: float = param(0.5, low=0.0, high=1.0, low_open=True, high_open=False, doc="(0, 1]")
    lower: float = param(0.0, high=5.0, high_open=True, doc="open-ended below, < 5")
    free: float = param(0.0, doc="no bounds")
    count: int = param(3, low=1, doc="an integer >= 1")
    flag: bool = param(False, doc="a switch")
    mode: str = param("a", choices=("a", "b"), doc="one of a, b")
    limit: float | None = param(None, low=0.0, low_open=True, doc="optional, > 0")
    pair: tuple[float, float] = param((0.0, 0.0), low=-1.0, high=1.0, doc="two items")
    many: tuple[int, ...] = param((), low=0, doc="any number of ints >= 0")


@dataclass(frozen=True)
class Ordered(Params):
    lo: float = param(0.0, doc="lower")
    hi: float = param(1.0, doc="upper")

    def _check(self) -> None:
        if self.lo > self.hi:
            raise ParameterError(f"lo {self.lo} > hi {self.hi}")


class Widget:
    """A registry component: class attribute Params, __init__(params)."""

    Params = Demo

    def __init__(self, params: Demo) -> None:
        self.params = params


REG = Registry("widget", {"w": f"{__name__}:Widget", "broken": "usvplan.nope_module:X"})


def test_int_becomes_float_and_integral_float_becomes_int():
    d = Demo(speed=2, count=4.0)
    assert type(d.speed) is float and d.speed == 2.0
    assert type(d.count) is int and d.count == 4


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("count", True, "count: expected int, got True"),
        ("speed", True, "speed: expected float, got True"),
        ("count", 2.5, "count: expected int, got 2.5"),
        ("count", "3", "count: expected int, got '3'"),
        ("flag", 1, "flag: expected true or false, got 1"),
        ("mode", 3, "mode: expected str, got 3"),
        ("mode", "c", "mode: expected one of a, b, got 'c'"),
        ("speed", None, "speed: must not be null"),
        ("speed", math.nan, "speed: must be a number, got NaN"),
        ("speed", 10**400, "speed: number too large"),
        ("count", 2**63, "count: outside the 64-bit integer range"),
        ("speed", -0.5, "speed: must be >= 0.0 [m/s], got -0.5"),
        ("share", 0.0, "share: must be > 0.0, got 0.0"),
        ("share", 1.5, "share: must be <= 1.0, got 1.5"),
        ("lower", 5.0, "lower: must be < 5.0, got 5.0"),
        ("limit", 0.0, "limit: must be > 0.0, got 0.0"),
        ("pair", (0.0, 0.0, 0.0), "pair: expected 2 items, got 3"),
        ("pair", (0.0, 2.0), "pair: must be <= 1.0, got 2.0"),
        ("pair", ("x", 0.0), "pair[0]: expected float, got 'x'"),
        ("pair", 0.5, "pair: expected tuple, got 0.5"),
        ("many", (1, -1), "many: must be >= 0, got -1"),
        ("many", (1, True), "many[1]: expected int, got True"),
    ],
)
def test_bad_values_name_the_field_and_the_rule(field, value, message):
    with pytest.raises(ParameterError) as err:
        Demo(**{field: value})
    assert str(err.value).startswith(message)


def test_good_edge_values_are_accepted():
    d = Demo(share=1.0, lower=-3.0, limit=None, pair=[1, -1], many=[0, 5, 7], flag=True)
    assert d.share == 1.0 and d.limit is None and d.flag is True
    assert d.pair == (1.0, -1.0) and all(type(v) is float for v in d.pair)
    assert d.many == (0, 5, 7)
    assert Demo(limit=2).limit == 2.0


@pytest.mark.parametrize(
    ("field", "value", "ok"),
    [
        ("speed", math.inf, True),  # low only: +inf is the open end
        ("speed", -math.inf, False),
        ("lower", -math.inf, True),  # high only: -inf is the open end
        ("lower", math.inf, False),
        ("free", math.inf, True),  # no bounds at all: both ends open
        ("free", -math.inf, True),
        ("share", math.inf, False),  # bounded on both sides: always finite
        ("limit", math.inf, True),
        ("pair", (math.inf, 0.0), False),
    ],
)
def test_infinity_only_on_an_open_ended_side(field, value, ok):
    if ok:
        assert getattr(Demo(**{field: value}), field) == value
    else:
        with pytest.raises(ParameterError, match=field):
            Demo(**{field: value})


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_range_check_agrees_with_the_declared_interval(x):
    inside = 0.0 < x <= 1.0
    if inside:
        assert Demo(share=x).share == x
    else:
        with pytest.raises(ParameterError, match="share"):
            Demo(share=x)


def test_from_mapping_rejects_unknown_keys_and_prefixes_where():
    with pytest.raises(ParameterError) as err:
        from_mapping(Demo, {"sped": 1}, "vehicle")
    assert str(err.value).startswith("vehicle.sped: unknown parameter (known: count, flag, ")
    with pytest.raises(ParameterError, match=r"^vehicle\.count: must be >= 1"):
        from_mapping(Demo, {"count": 0}, "vehicle")
    with pytest.raises(ParameterError, match=r"^vehicle: expected a mapping, got \[1\]"):
        from_mapping(Demo, [1], "vehicle")
    assert from_mapping(Demo, None) == Demo()
    assert from_mapping(Demo, {"speed": 3}).speed == 3.0


def test_cross_field_check_runs_on_both_paths():
    with pytest.raises(ParameterError, match=r"lo 2\.0 > hi 1\.0"):
        Ordered(lo=2)
    with pytest.raises(ParameterError, match=r"lo 2\.0 > hi 1\.0"):
        from_mapping(Ordered, {"lo": 2})


def test_to_dict_and_describe():
    d = Demo(pair=(0.5, -0.5))
    assert d.to_dict()["pair"] == [0.5, -0.5] and d.to_dict()["mode"] == "a"
    rows = {r["name"]: r for r in describe(Demo)}
    assert rows["speed"]["range"] == "[0.0, inf)" and rows["speed"]["unit"] == "m/s"
    assert rows["share"]["range"] == "(0.0, 1.0]"
    assert rows["lower"]["range"] == "(-inf, 5.0)"
    assert rows["mode"]["range"] == "{a, b}" and rows["free"]["range"] == ""


def test_mutable_defaults_are_refused():
    with pytest.raises(TypeError):
        param([1, 2], doc="a list")


def test_registry_make_from_name_mapping_and_overrides():
    assert REG.names() == ["broken", "w"] and "w" in REG and "x" not in REG
    assert REG.make("w").params == Demo()
    built = REG.make({"type": "w", "speed": 2, "mode": "b"}, count=7)
    assert (built.params.speed, built.params.mode, built.params.count) == (2.0, "b", 7)
    assert REG.make({"type": "w", "count": 2}, count=9).params.count == 9  # override wins


def test_registry_errors():
    with pytest.raises(UnknownComponent, match=r"unknown widget 'x' \(known: broken, w\)"):
        REG.make("x")
    with pytest.raises(UnknownComponent):
        REG.make({"type": 5})
    with pytest.raises(ParameterError, match=r"^cfg\.type: missing \(one of broken, w\)"):
        REG.make({"speed": 1}, where="cfg")
    with pytest.raises(ParameterError, match=r"^widget: expected a name or a mapping"):
        REG.make(3)
    with pytest.raises(ParameterError, match=r"^widget\.colour: unknown parameter"):
        REG.make({"type": "w", "colour": "red"})
    with pytest.raises(ModuleNotFoundError):  # a wrong table entry is a bug, not user input
        REG.get("broken")


# -- values from the command line, numpy and YAML's edges ---------------------------
def test_float_written_as_text_is_parsed():
    # `--param step_size=1e1`: YAML 1.1 reads 1e1 (no dot) as the string '1e1'
    d = from_mapping(Demo, {"speed": "1e1", "share": " 0.25 ", "limit": "2.5E-1"})
    assert (d.speed, d.share, d.limit) == (10.0, 0.25, 0.25)
    assert from_mapping(Demo, {"speed": "inf"}).speed == math.inf  # open-ended above
    for value, message in (
        ("abc", "speed: expected float, got 'abc'"),
        ("nan", "speed: must be a number, got NaN"),
        ("-1", "speed: must be >= 0.0 [m/s], got -1.0"),
    ):
        with pytest.raises(ParameterError) as info:
            from_mapping(Demo, {"speed": value})
        assert str(info.value) == message
    with pytest.raises(ParameterError, match=r"^share: must be <= 1.0, got inf"):
        from_mapping(Demo, {"share": "inf"})
    with pytest.raises(ParameterError, match=r"^count: expected int, got '3'"):
        from_mapping(Demo, {"count": "3"})  # integer fields take no text


def test_numpy_scalars_and_arrays_are_plain_values():
    import numpy as np

    d = from_mapping(
        Demo,
        {
            "speed": np.float32(2.5),
            "count": np.int64(7),
            "flag": np.bool_(True),
            "pair": np.array([0.5, -0.5]),
            "many": np.array([1, 2, 3]),
        },
    )
    assert (type(d.speed), type(d.count), type(d.flag)) == (float, int, bool)
    assert (d.speed, d.count, d.flag, d.pair, d.many) == (2.5, 7, True, (0.5, -0.5), (1, 2, 3))
    assert type(d.pair[0]) is float and type(d.many[0]) is int
    for field, value, message in (
        ("count", np.bool_(True), "count: expected int, got True"),
        ("flag", np.int64(1), "flag: expected true or false, got 1"),
        ("speed", np.float64("nan"), "speed: must be a number, got NaN"),
        ("pair", np.array([0.5, 2.0]), "pair: must be <= 1.0, got 2.0"),
        ("pair", np.array([0.5]), "pair: expected 2 items, got 1"),
    ):
        with pytest.raises(ParameterError) as info:
            from_mapping(Demo, {field: value})
        assert str(info.value) == message


def test_huge_integers_are_named_not_echoed():
    for field in ("speed", "count"):
        with pytest.raises(ParameterError) as info:
            from_mapping(Demo, {field: 10**400})
        assert str(info.value).startswith(f"{field}: ") and len(str(info.value)) < 120
