"""Event kinds: an enum whose members read, print and serialise as the plain strings."""

from __future__ import annotations

import csv
import io
import json
import re

import pytest

from usvplan.sim import simulator
from usvplan.sim.api import simulate
from usvplan.sim.events import EPISODES, FINAL_EVENTS, Event, EventKind


def test_a_kind_is_its_string_in_comparisons_text_json_and_csv():
    event = Event(2.0, "replanned", "12 points")
    assert event.kind is EventKind.REPLANNED
    assert event.kind == "replanned" and "replanned" == event.kind
    assert f"{event.kind}@{event.t:.2f}" == "replanned@2.00"
    assert json.dumps(event.to_dict()) == '{"t": 2.0, "kind": "replanned", "detail": "12 points"}'
    out = io.StringIO()
    csv.writer(out).writerow([event.kind])
    assert out.getvalue() == "replanned\r\n"
    assert {"replanned": 1}[event.kind] == 1  # the same hash as the string


def test_an_unknown_kind_is_refused_when_the_event_is_made():
    with pytest.raises(ValueError, match="'replaned' is not a valid EventKind"):
        Event(0.0, "replaned")


def test_the_enum_documents_exactly_the_kinds_there_are():
    named = set(re.findall(r"``([a-z_]+)``", EventKind.__doc__)) - {"outcome"}
    assert named == {str(k) for k in EventKind}
    assert set(FINAL_EVENTS) | set(EPISODES) <= set(EventKind)


def test_the_simulator_still_exports_the_event_names():
    assert simulator.Event is Event and simulator.FINAL_EVENTS is FINAL_EVENTS


def test_a_run_reports_enum_kinds_and_plain_strings_in_its_summary():
    sc = {
        "map": {"rows": ["." * 8] * 3, "resolution": 1.0},
        "start": [0.5, 1.5, 0.0],
        "goal": [6.5, 1.5],
        "planner": "astar",
        "time_limit": 30.0,
    }
    res = simulate(sc)
    assert [e.kind for e in res.events] == [EventKind.REACHED]
    summary = json.loads(json.dumps(res.summary()))
    assert summary["outcome"] == "reached"
    assert [e["kind"] for e in summary["events"]] == ["reached"]
