"""Hostile scenario input: a typed error naming the key, work bounded before it starts."""

from __future__ import annotations

import copy
import math
import resource
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import usvplan
from usvplan import limits
from usvplan.errors import ParameterError, ScenarioError
from usvplan.planning.base import Budget
from usvplan.planning.registry import PLANNERS
from usvplan.sim.scenario import Scenario
from usvplan.sim.simulator import FINAL_EVENTS

BASE = {
    "map": {"rows": ["......", "......", "......"]},
    "start": [0.5, 1.5, 0],
    "goal": [5.5, 1.5],
    "planner": "astar",
    "vehicle": {"v_max": 0.5},
    "time_limit": 60,
    "control_dt": 0.2,
    "obstacles": [
        {"radius": 0.2, "velocity": [0.1, 0], "start": [0, 2.5]},
        {"radius": 0.2, "waypoints": [[1, 0.5], [2, 0.5]], "speed": 0.2},
        {"radius": 0.2, "trajectory": [[0, 4, 0.5], [5, 4, 2.5]]},
    ],
}
HUGE = 10**400


def _with(path: tuple, value: object) -> dict:
    data = copy.deepcopy(BASE)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


# (where in the scenario, value, text the message starts with)
HOSTILE = [
    (("time_limit",), HUGE, "time_limit: number too large"),
    (("goal_tolerance",), math.inf, "goal_tolerance: must be <="),
    (("sensing_noise",), math.inf, "sensing_noise: must be <="),
    (("inflation_margin",), HUGE, "inflation_margin: number too large"),
    (("current",), [math.inf, 0], "current: must be <= 1000.0 [m/s], got inf"),
    (("current",), [HUGE, 0], "current[0]: number too large"),
    (("seed",), -1, "seed: must be >= 0"),
    (("seed",), HUGE, "seed: outside the 64-bit integer range"),
    (("max_replans",), 10**12, "max_replans: must be <="),
    (("physics_dt",), 1e-9, "time_limit / physics_dt: 60.0 s at 1e-09 s is 6e+10"),
    (("start",), [0.5, 1.5, 1e300], "start[2]: 1e+300 degrees of heading, at most 3600"),
    (("start",), [HUGE, 1.5, 0], "start[0]: expected a finite number"),
    (("start",), [1e300, 1.5, 0], "start[0]: |1e+300| is above 1e+08"),
    (("goal",), [math.nan, 1.5], "goal[0]: expected a finite number"),
    (("dwa",), {"dt": 1e-6}, "dwa: 1269000000 rollout poses per control step (423 samples"),
    (
        ("dwa",),
        {"predict_time": 1e6},
        "dwa: 4230000000 rollout poses per control step (423 samples",
    ),
    (("dwa",), {"predict_time": math.inf}, "dwa.predict_time: expected a finite number, got inf"),
    (("vehicle",), {"v_max": HUGE}, "vehicle.v_max: number too large"),
    (("obstacles", 0, "radius"), HUGE, "obstacles[0].radius: expected a finite number"),
    (("obstacles", 0, "radius"), 1e300, "obstacles[0].radius: must be <= 1e+08"),
    (("obstacles", 0, "velocity"), [1e9, 0], "obstacles[0].velocity[0]: |1e+09| is above 1000"),
    (("obstacles", 0, "start_time"), HUGE, "obstacles[0].start_time: must be a number in"),
    (("obstacles", 0, "start_time"), math.inf, "obstacles[0].start_time: must be a number in"),
    (("obstacles", 1, "speed"), math.inf, "obstacles[1].speed: expected a finite number"),
    (("obstacles", 1, "waypoints"), [[0, HUGE]], "obstacles[1].waypoints[0][1]: expected a"),
    (("obstacles", 2, "trajectory"), [[HUGE, 0, 0]], "obstacles[2].trajectory[0][0]: expected"),
    (("obstacles", 2, "trajectory"), [[1e300, 0, 0]], "obstacles[2].trajectory[0][0]: |1e+300|"),
    (
        ("obstacles", 2, "trajectory"),
        [[0, 0, 0], [1e-9, 5, 0]],
        "obstacles[2].trajectory[1]: moves at 5e+09 m/s",
    ),
    (("obstacles",), [{"radius": 0.1, "velocity": [0, 0], "start": [0, 0]}] * 10_001, "obstacles:"),
]


@pytest.mark.parametrize(("path", "value", "message"), HOSTILE, ids=[h[2][:40] for h in HOSTILE])
def test_hostile_value_names_the_key(path, value, message):
    with pytest.raises(ValueError) as info:
        Scenario.from_dict(_with(path, value))
    assert isinstance(info.value, ScenarioError | ParameterError)
    assert str(info.value).startswith(message), str(info.value)
    assert len(str(info.value)) < 400  # a 400-digit number is not echoed whole


def test_track_memory_is_bounded_before_the_run():
    # 2 000 obstacles over 12 000 physics steps would keep 24 million positions
    many = [{"radius": 0.1, "velocity": [0, 0], "start": [0, 0]}] * 2_000
    data = _with(("obstacles",), many)
    data["time_limit"] = 600
    with pytest.raises(ScenarioError, match=r"^obstacles: 2400\d+ obstacle positions"):
        Scenario.from_dict(data)


def test_valid_numeric_forms_are_accepted():
    data = _with(("start",), np.array([0.5, 1.5, 0.0]))
    data["goal"] = (np.float32(5.5), np.int64(1))
    data["goal_tolerance"] = np.float32(0.25)
    data["seed"] = np.int64(7)
    data["current"] = np.array([0.01, 0.0])
    sc = Scenario.from_dict(data)
    assert sc.start == (0.5, 1.5, 0.0) and sc.goal == (5.5, 1.0)
    assert sc.goal_tolerance == pytest.approx(0.25) and sc.seed == 7
    assert sc.settings.current == (0.01, 0.0)
    bad = _with(("seed",), True)
    with pytest.raises(ScenarioError, match=r"^seed: expected int, got True"):
        Scenario.from_dict(bad)


def test_one_sample_trajectory_is_a_stationary_obstacle():
    data = _with(("obstacles",), [{"radius": 0.3, "trajectory": [[2.0, 3.0, 2.5]]}])
    sc = Scenario.from_dict(data)
    ob = sc.obstacles[0]
    np.testing.assert_array_equal(ob.position([0.0, 2.0, 50.0]), [[3.0, 2.5]] * 3)
    np.testing.assert_array_equal(ob.velocity(10.0), [0.0, 0.0])
    looped = _with(("obstacles",), [{"radius": 0.3, "trajectory": [[0, 3, 2.5]], "loop": True}])
    np.testing.assert_array_equal(Scenario.from_dict(looped).obstacles[0].position(7.5), [3, 2.5])
    res = usvplan.simulate(data)
    assert res.outcome in FINAL_EVENTS
    assert np.isfinite(res.trace["dist_moving"]).all()


def test_simulate_seed_is_checked():
    with pytest.raises(ParameterError, match=r"^seed: must be >= 0"):
        usvplan.simulate(BASE, seed=-1)
    with pytest.raises(ParameterError, match=r"^seed: expected int"):
        usvplan.simulate(BASE, seed=1.5)


def test_budget_from_a_mapping_or_refused():
    grid = np.zeros((5, 5), bool)
    res = usvplan.plan(grid, (0, 0), (4, 4), budget={"max_expansions": 1})
    assert res.status.value == "budget_spent"
    assert usvplan.plan(grid, (0, 0), (4, 4), budget={"max_seconds": 10}).status.value == "found"
    for bad, message in ((5, "budget: expected a Budget"), ({"max_secs": 1}, "budget.max_secs")):
        with pytest.raises(ParameterError, match=f"^{message}"):
            usvplan.plan(grid, (0, 0), (4, 4), budget=bad)
    planner = PLANNERS.make("rrt")
    with pytest.raises(ParameterError, match=r"^budget: expected"):
        planner.plan(grid, (0, 0), (4, 4), budget=2.5)
    assert Budget.coerce(None) is None


# -- random mutations of a valid scenario --------------------------------------
_PATHS = [
    ("time_limit",),
    ("physics_dt",),
    ("control_dt",),
    ("goal_tolerance",),
    ("sensing_noise",),
    ("inflation_margin",),
    ("seed",),
    ("max_replans",),
    ("current", 0),
    ("start", 0),
    ("start", 2),
    ("goal", 1),
    ("obstacles", 0, "radius"),
    ("obstacles", 0, "velocity", 0),
    ("obstacles", 0, "start_time"),
    ("obstacles", 1, "speed"),
    ("obstacles", 1, "waypoints", 0, 1),
    ("obstacles", 2, "trajectory", 1, 0),
    ("vehicle", "v_max"),
    ("vehicle", "max_yaw_rate_deg"),
]
_VALUES = st.one_of(
    st.sampled_from([0, -1, 1e-300, 1e-9, 1e300, HUGE, -HUGE, 2**63, math.inf, -math.inf]),
    st.just(math.nan),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.booleans(),
    st.text(max_size=5),
    st.none(),
    st.lists(st.floats(-10, 10), max_size=3),
)


def _set(data: dict, path: tuple, value: object) -> None:
    node = data
    for key in path[:-1]:
        node = node[key]
    if isinstance(node, list):
        node[path[-1]] = value
    else:
        node[path[-1]] = value


@given(mutations=st.lists(st.tuples(st.sampled_from(_PATHS), _VALUES), min_size=1, max_size=3))
@settings(max_examples=300, deadline=None)
def test_random_mutations_are_refused_by_key_or_stay_bounded(mutations):
    data = copy.deepcopy(BASE)
    data["current"] = [0.0, 0.0]
    for path, value in mutations:
        _set(data, path, value)
    try:
        sc = Scenario.from_dict(data)
    except ValueError as exc:
        assert isinstance(exc, ScenarioError | ParameterError), repr(exc)
        # the key path, or for a cross-field rule the other key, names a mutated key
        assert any(path[0] in str(exc) for path, _ in mutations), str(exc)
        return
    # accepted: the run's size is within the limits, every number finite
    st_ = sc.settings
    assert st_.time_limit / st_.physics_dt <= limits.MAX_PHYSICS_STEPS
    assert all(math.isfinite(v) and abs(v) <= limits.MAX_SPEED for v in st_.current)
    assert math.isfinite(st_.goal_tolerance) and math.isfinite(st_.sensing_noise)
    assert all(math.isfinite(v) for v in sc.start) and abs(sc.start[2]) <= math.radians(3600)
    for ob in sc.obstacles:
        assert np.isfinite(ob.position([0.0, st_.time_limit])).all()


@given(mutations=st.lists(st.tuples(st.sampled_from(_PATHS), _VALUES), min_size=1, max_size=2))
@settings(max_examples=30, deadline=None)
def test_accepted_mutations_run_to_a_final_event(mutations):
    # what the loader accepts runs: a final event, a finite trace (short runs only:
    # time_limit and the step counts are already bounded by the loader)
    data = copy.deepcopy(BASE)
    data["current"] = [0.0, 0.0]
    for path, value in mutations:
        _set(data, path, value)
    try:
        sc = Scenario.from_dict(data)
    except ValueError:
        return
    if sc.settings.time_limit / sc.settings.physics_dt > 4_000 or sc.settings.time_limit > 120:
        return
    try:
        res = usvplan.simulate(sc)
    except ScenarioError as exc:  # start / goal outside the map or blocked: named
        assert str(exc).split(":")[0] in ("start", "goal"), str(exc)
        return
    assert res.outcome in FINAL_EVENTS
    for column in ("t", "x", "y", "psi", "u", "r"):
        assert np.isfinite(res.trace[column]).all(), column


def test_refusals_need_no_memory():
    # 800 000 obstacles (the case) and dwa.dt = 1e-6 are refused in a process
    # limited to 1.5 GB of address space: the check comes before any allocation
    code = textwrap.dedent(
        """
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (1_500_000_000, 1_500_000_000))
        from usvplan.sim.scenario import Scenario
        base = {"map": {"rows": ["...."]}, "start": [0.5, 0.5, 0], "goal": [3.5, 0.5],
                "planner": "astar"}
        for extra in ({"obstacles": [{"radius": 0.1, "velocity": [0, 0], "start": [0, 0]}]
                       * 800_000}, {"dwa": {"dt": 1e-6}}, {"dwa": {"predict_time": 1e6}}):
            try:
                Scenario.from_dict({**base, **extra})
            except ValueError as exc:
                print(str(exc).split(":")[0])
        """
    )
    assert resource.RLIMIT_AS  # the limit exists on this platform
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=600, check=True
    )
    assert out.stdout.split() == ["obstacles", "dwa", "dwa"], out.stderr


def test_traffic_template_numbers_are_checked_before_any_file_is_read():
    from usvplan.traffic.scenario import traffic_scenario

    template = {
        "coast": {"bounds_deg": [1.0, 103.0, 1.5, 104.0], "resolution": 500},
        "ais": {"file": "absent.csv"},
        "start_latlon": [1.2, 103.5, 0],
        "goal_latlon": [1.3, 103.6],
    }
    for key, value, message in (
        ("start_latlon", [HUGE, 103.5, 0], "start_latlon[0]: expected a finite number"),
        ("start_latlon", [1.2, math.nan, 0], "start_latlon[1]: expected a finite number"),
        ("goal_latlon", [95.0, 103.6], "goal_latlon[0]: latitude must be in [-90, 90]"),
        ("goal_latlon", [1.0, 400.0], "goal_latlon[1]: longitude must be in [-180, 180]"),
        ("coast", {"bounds_deg": [1, 103, 1.5, 104], "resolution": HUGE}, "coast.resolution:"),
    ):
        bad = {**template, key: value}
        with pytest.raises(ScenarioError) as info:
            traffic_scenario(bad)
        assert str(info.value).startswith(message) and len(str(info.value)) < 200


def test_montecarlo_disc_count_is_bounded_before_any_run():
    from usvplan.maps.grid import GridMap
    from usvplan.sim.montecarlo import crossing_scenario, run_batch

    grid = GridMap(np.zeros((20, 20), bool))
    rng = np.random.default_rng(0)
    a, b = np.array([2.0, 2.0]), np.array([18.0, 18.0])
    with pytest.raises(ScenarioError, match=r"^max_discs: 100000000 discs per run, at most 10000"):
        crossing_scenario({}, grid, a, b, rng, max_discs=100_000_000)
    with pytest.raises(ScenarioError, match=r"^max_discs: 100000000 discs per run"):
        run_batch(grid, {}, 1, rng, max_discs=100_000_000)
    with pytest.raises(ScenarioError, match=r"^count: 2000000 runs, at most 1e\+06"):
        run_batch(grid, {}, 2_000_000, rng)
    sc = crossing_scenario({}, grid, a, b, rng, max_discs=10_000)  # the limit itself is fine
    assert len(sc["obstacles"]) <= 10_000
