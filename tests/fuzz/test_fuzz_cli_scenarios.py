"""Hostile scenario YAML text through ``usvplan simulate`` (the loader; the run is stubbed).

Every key of the schema gets hostile values (400-digit integers, inf/nan, strings,
lists, maps). The simulation itself is replaced by a stub: a scenario the loader
accepts counts as accepted (its cost is bounded by the loader's limits, which the
subprocess cases of ``test_issue_kinds.py`` check under a memory limit). The stub
raises through the command's output folder, which must then leave nothing behind.
"""

from __future__ import annotations

import pytest
from _promises import CASES, check_files, check_streams, snapshot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import yaml_values

from usvplan.cli.main import main

FUZZ = settings(
    max_examples=250, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

BASE = {
    "map": '{rows: ["......", "......", "......"]}',
    "start": "[0.5, 1.5, 0]",
    "goal": "[5.5, 1.5]",
    "time_limit": "20",
}
TOP = ("map", "start", "goal", "goal_tolerance", "time_limit", "physics_dt", "control_dt",
       "inflation_margin", "seed", "sensing_noise", "max_replans", "stamp_obstacles", "current",
       "planner", "name", "colour")  # fmt: skip
VEHICLE = ("robot_radius", "v_min", "v_max", "max_yaw_rate_deg", "a_v_max", "max_yaw_accel_deg")
DWA = ("dt", "predict_time", "v_samples", "omega_samples", "alpha", "clearance_cap",
       "sensing_range", "safety_margin", "lookahead", "stuck_time", "stuck_progress")  # fmt: skip
OBSTACLE = ("radius", "velocity", "start", "start_time", "waypoints", "speed", "loop",
            "trajectory", "name")  # fmt: skip
MOTION = {"velocity": "[0.1, 0]", "start": "[3, 2]"}


class _Accepted(BaseException):
    """Raised by the stub in place of the simulation."""


def _stub(*args, **kwargs):
    raise _Accepted


@pytest.fixture
def stubbed(monkeypatch):
    monkeypatch.setattr("usvplan.sim.api.simulate", _stub)


def _text(section: str, key: str, value: str) -> str:
    doc = dict(BASE)
    if section == "top":
        doc[key] = value
    elif section == "obstacle":
        obstacle = {"radius": "0.5", **MOTION, key: value}
        doc["obstacles"] = "[{" + ", ".join(f"{k}: {v}" for k, v in obstacle.items()) + "}]"
    else:
        doc[section] = "{" + f"{key}: {value}" + "}"
    return "".join(f"{k}: {v}\n" for k, v in doc.items())


KEYS = st.one_of(
    st.tuples(st.just("top"), st.sampled_from(TOP)),
    st.tuples(st.just("vehicle"), st.sampled_from(VEHICLE)),
    st.tuples(st.just("dwa"), st.sampled_from(DWA)),
    st.tuples(st.just("obstacle"), st.sampled_from(OBSTACLE)),
)


@FUZZ
@given(where=KEYS, value=yaml_values(huge=False))
def test_scenario_values(inputs, capsys, stubbed, where, value):
    """Every key, any value within float range: accepted, or refused in one line."""
    _check_scenario(inputs, capsys, where, value)


@settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    where=KEYS,
    value=st.integers(10**309, 10**500).map(str) | st.integers(-(10**500), -(10**309)).map(str),
)
def test_scenario_huge_integers(inputs, capsys, stubbed, where, value):
    """A 400-digit integer as ``radius``, ``start_time`` or any number: one line, no overflow."""
    _check_scenario(inputs, capsys, where, value)


def _check_scenario(inputs, capsys, where, value) -> None:
    folder = inputs / "scenario"
    folder.mkdir(exist_ok=True)
    (folder / "s.yaml").write_text(_text(*where, value))
    before = snapshot(folder)
    try:
        status = main(["simulate", str(folder / "s.yaml"), "--out", str(folder / "run")])
    except SystemExit as exc:
        status = exc.code
    except _Accepted:
        status = 1  # accepted by the loader; the stub aborted the run: nothing may remain
    out, err = capsys.readouterr()
    check_streams(status, out, err)
    check_files(before, snapshot(folder), status)
    CASES["scenario yaml values"] += 1
