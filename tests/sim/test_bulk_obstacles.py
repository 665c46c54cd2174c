"""The obstacles list checked all at once (usvplan.sim._bulk_obstacles) gives what the
item-by-item path gives, and leaves every doubtful list to it (its messages)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import usvplan.sim._bulk_obstacles as bulk_module
from usvplan.errors import ScenarioError
from usvplan.sim._bulk_obstacles import bulk_obstacles
from usvplan.sim.scenario import _obstacles

number = st.floats(-50, 50, allow_nan=False) | st.integers(-50, 50)
positive = st.floats(0.01, 20) | st.integers(1, 20)


def _samples(n: int) -> st.SearchStrategy:
    steps = st.lists(st.tuples(st.floats(0.5, 5), number, number), min_size=n, max_size=n)
    return steps.map(
        lambda rows: [[float(sum(r[0] for r in rows[: i + 1])), x, y] for i, (_, x, y) in
                      enumerate(rows)]
    )  # fmt: skip


common = st.fixed_dictionaries(
    {"radius": positive},
    optional={"name": st.text(max_size=4) | st.none() | st.integers(), "kind": st.just("disc")},
)
vessel = st.fixed_dictionaries(
    {"kind": st.just("vessel"), "length": positive}, optional={"beam": positive, "radius": positive}
)
trajectory = st.fixed_dictionaries(
    {"trajectory": st.integers(1, 5).flatmap(_samples)}, optional={"loop": st.booleans()}
)
velocity = st.fixed_dictionaries(
    {"velocity": st.lists(number, min_size=2, max_size=2),
     "start": st.lists(number, min_size=2, max_size=2)},
    optional={"start_time": st.floats(0, 100) | st.integers(0, 100)},
)  # fmt: skip
waypoints = st.fixed_dictionaries(
    {"waypoints": st.lists(st.lists(number, min_size=2, max_size=2), min_size=1, max_size=5),
     "speed": positive},
    optional={"loop": st.booleans(), "start_time": st.floats(0, 100)},
)  # fmt: skip
item = st.tuples(common | vessel, trajectory | velocity | waypoints).map(
    lambda parts: {**parts[0], **parts[1]}
)


def _item_by_item(items):
    with pytest.MonkeyPatch.context() as m:
        m.setattr(bulk_module, "bulk_obstacles", lambda items: None)
        return _obstacles(items)


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        for field in dataclasses.fields(x):
            u, v = getattr(x, field.name), getattr(y, field.name)
            if isinstance(u, np.ndarray):
                assert u.dtype == v.dtype and np.array_equal(u, v), field.name
            else:
                assert type(u) is type(v) and u == v, field.name


@settings(max_examples=60, deadline=None)
@given(items=st.lists(item, max_size=8))
def test_plain_lists_take_the_bulk_path_and_give_the_same_obstacles(items):
    assert bulk_obstacles(items) is not None
    _same(_obstacles(items), _item_by_item(items))


GOOD = {"radius": 0.1, "trajectory": [[0.0, 3.25, 0.75], [1.0, 3.5, 0.75]]}
# (the 124th item, the message of the item path): each refused by its key path
BAD = [
    ({**GOOD, "radius": -1}, "obstacles[123].radius: must be > 0 [m], got -1"),
    ({**GOOD, "radius": True}, "obstacles[123].radius: expected a finite number, got True"),
    ({**GOOD, "radius": 1e9}, "obstacles[123].radius: must be <= 1e+08 [m]"),
    ({**GOOD, "trajectory": [[1.0, 0, 0], [1.0, 0, 0]]},
     "obstacles[123].trajectory: times must be strictly increasing"),
    ({**GOOD, "trajectory": [[0.0, 0, 0], [1.0, 5000, 0]]},
     "obstacles[123].trajectory[1]: moves at 5000 m/s"),
    ({**GOOD, "trajectory": [[0.0, 0, 0], [1.0, "1", 0]]},
     "obstacles[123].trajectory[1][1]: expected a finite number, got '1'"),
    ({**GOOD, "trajectory": [[0.0, 0, 0], [1.0, False, 0]]},
     "obstacles[123].trajectory[1][1]: expected a finite number, got False"),
    ({**GOOD, "trajectory": [[0.0, 0, 0], [1.0, 10**400, 0]]},
     "obstacles[123].trajectory[1][1]: expected a finite number, got 100000000000"),
    ({**GOOD, "trajectory": [[0.0, 0, 0], [1.0, 2e8, 0]]},
     "obstacles[123].trajectory[1][1]: |2e+08| is above 1e+08"),
    ({**GOOD, "trajectory": [[0.0, 0, 0], [1.0, 0]]},
     "obstacles[123].trajectory[1]: expected a list of 3 numbers"),
    ({**GOOD, "trajectory": []}, "obstacles[123].trajectory: expected a list of at least 1"),
    ({**GOOD, "loop": "yes"}, "obstacles[123].loop: expected true or false, got 'yes'"),
    ({**GOOD, "speed": 1}, "obstacles[123].speed: unknown key for a trajectory obstacle"),
    ({"trajectory": GOOD["trajectory"]}, "obstacles[123].radius: missing"),
    ({**GOOD, "velocity": [1, 0]}, "obstacles[123]: give exactly one of"),
    ({"radius": 1, "velocity": [1, 0]}, "obstacles[123].start: missing"),
    ({"radius": 1, "velocity": [2000, 0], "start": [0, 0]},
     "obstacles[123].velocity[0]: |2000| is above 1000 [m/s]"),
    ({"radius": 1, "velocity": [1, 0], "start": [0, 0], "start_time": -1},
     "obstacles[123].start_time: must be a number in [0, 1e+06] [s], got -1"),
    ({"radius": 1, "waypoints": [[0, 0], [1, 1]], "speed": 0},
     "obstacles[123].speed: must be > 0 [m/s], got 0"),
    ({"radius": 1, "waypoints": [[0, 0], [1, float("nan")]], "speed": 1},
     "obstacles[123].waypoints[1][1]: expected a finite number, got nan"),
    ({**GOOD, "kind": "ship"}, "obstacles[123].kind: expected one of disc, vessel"),
    ({**GOOD, "kind": "vessel"}, "obstacles[123].length: missing"),
    ({**GOOD, "length": 3}, "obstacles[123].length: only for kind: vessel"),
    ("radius", "obstacles[123]: expected a mapping"),
]  # fmt: skip


@pytest.mark.parametrize(("bad", "message"), BAD, ids=[m for _, m in BAD])
def test_a_bad_item_leaves_the_list_to_the_item_path_and_its_message(bad, message):
    items = [dict(GOOD) for _ in range(300)]
    items[123] = bad
    assert bulk_obstacles(items) is None
    with pytest.raises(ScenarioError) as info:
        _obstacles(items)
    assert str(info.value).startswith(message)
    with pytest.raises(ScenarioError) as again:
        _item_by_item(items)
    assert str(info.value) == str(again.value)


@pytest.mark.parametrize(
    "unusual",
    [
        {**GOOD, "trajectory": np.array(GOOD["trajectory"])},  # arrays from Python
        {"radius": "0.1 cables", "waypoints": [[0, 0], [1, 0]], "speed": "2 kn"},  # units
        {**GOOD, "radius": np.float64(0.1)},
        {**GOOD, "trajectory": [tuple(p) for p in GOOD["trajectory"]]},
    ],
)
def test_an_unusual_but_valid_item_is_accepted_by_the_item_path(unusual):
    items = [dict(GOOD), unusual]
    assert bulk_obstacles(items) is None
    _same(_obstacles(items), _item_by_item(items))


def test_the_points_limit_names_the_obstacle_where_the_sum_passes_it(monkeypatch):
    from usvplan import limits

    monkeypatch.setattr("usvplan.sim.scenario.MAX_OBSTACLE_POINTS", 3)
    monkeypatch.setattr(bulk_module, "MAX_OBSTACLE_POINTS", 3)
    monkeypatch.setitem(limits.REASONS, "MAX_OBSTACLE_POINTS", (3, "", "a test's limit"))
    items = [dict(GOOD), dict(GOOD)]
    assert bulk_obstacles(items) is None
    with pytest.raises(ScenarioError, match=r"obstacles\[1\]: 4 points over all obstacles"):
        _obstacles(items)
