"""The COLREGs critic inside the DWA: scenario keys, snapshot, closed loop judged, summary.

The closed-loop runs are Imazu cases (``usvplan.experiments.imazu.vessel_scenario``)
with the real DWA; the verdicts come from the independent judge
(``usvplan.colregs.judge``), which shares no code with the critic's cost.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import usvplan
from usvplan.control.dwa.critics import CRITICS, CriticContext
from usvplan.control.dwa.critics.colregs import ColregsCritic
from usvplan.control.dwa.generator import Trajectories
from usvplan.errors import ScenarioError
from usvplan.experiments.imazu import judge_case, vessel_scenario
from usvplan.sim.obstacles import ObstacleSet
from usvplan.sim.scenario import Scenario
from usvplan.snapshot import ObstacleSnapshot

BASE = {
    "map": {"rows": ["." * 20] * 20, "resolution": 10.0},
    "start": [100.0, 10.0, 90.0],
    "goal": [100.0, 190.0],
    "planner": "astar",
}


def scenario(**kw):
    return {**BASE, **kw}


def vessel(**kw):
    return {"velocity": [0.0, -2.0], "start": [100.0, 190.0], "kind": "vessel", "length": 10.0,
            **kw}  # fmt: skip


# -- scenario keys ------------------------------------------------------------------
@pytest.mark.parametrize(
    ("data", "message"),
    [
        (scenario(obstacles=[vessel(kind="ship")]), r"^obstacles\[0\]\.kind: expected one of"),
        (scenario(obstacles=[vessel(length=-1)]), r"^obstacles\[0\]\.length: must be > 0"),
        (
            scenario(obstacles=[vessel(beam="wide")]),
            r"^obstacles\[0\]\.beam: expected a number with a unit \(m, km, nm",
        ),
        (scenario(obstacles=[vessel(draught=2.0)]), r"^obstacles\[0\]\.draught: unknown key"),
        (
            scenario(obstacles=[{"radius": 2.0, "velocity": [0, 1], "start": [0, 0], "length": 5}]),
            r"^obstacles\[0\]\.length: only for kind: vessel",
        ),
        (
            scenario(obstacles=[{"kind": "vessel", "velocity": [0, 1], "start": [0, 0]}]),
            r"^obstacles\[0\]\.length: missing",
        ),
        (scenario(colregs="yes"), r"^colregs: expected true or false"),
        (scenario(colregs=True, vehicle={"length": 0.0}), r"^vehicle\.length: must be > 0"),
        (
            scenario(dwa={"critics": [{"type": "colregs", "safe_dcpa": -5.0}]}),
            r"^dwa\.critics\[0\]\.safe_dcpa",
        ),
        (
            scenario(colregs=True, dwa={"critics": [{"type": "colregs", "own_beam": 0}]}),
            r"^dwa\.critics\[0\]\.own_beam",
        ),
        (
            scenario(dwa={"critics": [{"type": "colregs", "safe_dcpa_nm": "far"}]}),
            r"^dwa\.critics\[0\]\.safe_dcpa_nm: expected a finite number",
        ),
        (
            scenario(dwa={"critics": [{"type": "colregs", "safe_dcpa_nm": 1, "safe_dcpa": 9}]}),
            r"^dwa\.critics\[0\]\.safe_dcpa_nm: give safe_dcpa or safe_dcpa_nm, not both",
        ),
    ],
)
def test_bad_colregs_keys_raise_typed_errors_with_key_paths(data, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_dict(data)


def test_nautical_miles_and_knots_at_the_edge():
    critic = {"type": "colregs", "safe_dcpa_nm": 0.5, "own_speed_kn": 10, "risk_tcpa": 600}
    sc = Scenario.from_dict(scenario(colregs=True, dwa={"critics": [critic]}))
    (spec,) = [c for c in sc.critic_specs if isinstance(c, dict) and c["type"] == "colregs"]
    assert spec["safe_dcpa"] == 926.0 and spec["own_speed"] == pytest.approx(5.1444, abs=1e-4)
    assert spec["risk_tcpa"] == 600 and "safe_dcpa_nm" not in spec


def test_vessel_obstacle_and_snapshot_carry_the_hull():
    sc = Scenario.from_dict(scenario(obstacles=[vessel(beam=3.0), {"radius": 1.0,
                            "velocity": [1.0, 0.0], "start": [0.0, 50.0]}]))  # fmt: skip
    ob = sc.obstacles[0]
    assert (ob.vessel, ob.length, ob.beam, ob.radius) == (True, 10.0, 3.0, 5.0)
    assert (sc.obstacles[1].vessel, sc.obstacles[1].length) == (False, 0.0)
    snap = ObstacleSet(sc.obstacles).snapshot(2.0)
    assert snap.vessel.tolist() == [True, False]
    assert snap.length.tolist() == [10.0, 0.0]
    assert snap.beam.tolist() == [3.0, 0.0]
    assert snap.t == 2.0
    assert snap.positions[0].tolist() == [100.0, 186.0]
    default_beam = Scenario.from_dict(scenario(obstacles=[vessel()])).obstacles[0]
    assert default_beam.beam == pytest.approx(10.0 / 3.0)
    discs = ObstacleSet(sc.obstacles[1:]).snapshot(1.0)
    assert discs.vessel is None and discs.t == 1.0


def test_colregs_true_adds_the_critic_with_own_hull():
    sc = Scenario.from_dict(scenario(colregs=True, vehicle={"length": 4.0, "beam": 1.5}))
    names = [c if isinstance(c, str) else c["type"] for c in sc.critic_specs]
    assert names == ["heading", "clearance", "velocity", "time", "progress", "smoothness",
                     "colregs"]  # fmt: skip
    dwa = sc.make_controller()
    (critic,) = [c for c in dwa.critics if c.name == "colregs"]
    assert isinstance(critic, ColregsCritic)
    assert (critic.params.own_length, critic.params.own_beam, critic.weight) == (4.0, 1.5, 2.0)
    # listed explicitly: its weight is kept and it is not added twice
    sc2 = Scenario.from_dict(scenario(colregs=True, dwa={"critics": [
        {"type": "heading"}, {"type": "colregs", "weight": 3.0}]}))  # fmt: skip
    assert [c["type"] for c in sc2.critic_specs] == ["heading", "colregs"]
    (c2,) = [c for c in sc2.make_controller().critics if c.name == "colregs"]
    # own hull from the disc by default: 2 robot_radius by robot_radius (0.1 m)
    assert (c2.weight, c2.params.own_length, c2.params.own_beam) == (3.0, 0.2, 0.1)
    assert Scenario.from_dict(scenario()).critic_specs is None


# -- the critic alone ---------------------------------------------------------------
def _fan(psi0=math.pi / 2, u=2.0, n_steps=20, dt=0.5):
    omega = np.radians(np.linspace(-15.0, 15.0, 13))
    times = dt * np.arange(n_steps + 1)
    psi = psi0 + times[:, None] * omega[None]
    xs = np.vstack([np.zeros((1, omega.size)), np.cumsum(u * dt * np.cos(psi[:-1]), axis=0)])
    ys = np.vstack([np.zeros((1, omega.size)), np.cumsum(u * dt * np.sin(psi[:-1]), axis=0)])
    end = np.column_stack([xs[-1], ys[-1], psi[-1]])
    return Trajectories(np.full(omega.size, u), omega, end, np.full(omega.size, 50.0),
                        np.full(omega.size, 10.0), None, xs, ys, times, None, None, None,
                        psi0)  # fmt: skip


def _ctx(snap, psi=math.pi / 2, u=2.0):
    return CriticContext(x=0.0, y=0.0, psi=psi, target=np.array([0.0, 40.0]), v_max=2.0,
                         horizon=10.0, robot_radius=2.0, reach=20.0, u=u,
                         obstacles=snap)  # fmt: skip


@settings(max_examples=30, deadline=None)
@given(
    x=st.floats(-300, 300), y=st.floats(-300, 300), heading=st.floats(-math.pi, math.pi),
    speed=st.floats(0.0, 3.0),
)  # fmt: skip
def test_discs_are_not_vessels_and_scores_are_in_range(x, y, heading, speed):
    vel = speed * np.array([[math.cos(heading), math.sin(heading)]])
    disc = ObstacleSnapshot(np.array([[x, y]]), vel, np.array([5.0]))
    critic = CRITICS.make("colregs")
    critic.prepare(_ctx(disc))
    assert critic.score(_ctx(disc), _fan()).tolist() == [1.0] * 13
    ship = ObstacleSnapshot(np.array([[x, y]]), vel, np.array([5.0]), np.array([True]),
                            np.array([10.0]), np.array([3.0]))  # fmt: skip
    critic.prepare(_ctx(ship))
    s = critic.score(_ctx(ship), _fan())
    finite = s[np.isfinite(s)]
    assert np.all(np.isneginf(s) | np.isfinite(s))
    assert np.all((finite > 0.0) & (finite <= 1.0))


def test_head_on_vetoes_port_and_keeps_its_classification():
    snap = ObstacleSnapshot(np.array([[0.0, 200.0]]), np.array([[0.0, -2.0]]), np.array([5.0]),
                            np.array([True]), np.array([10.0]), np.array([3.0]), t=0.0)  # fmt: skip
    critic = CRITICS.make({"type": "colregs", "own_length": 4.0, "own_beam": 1.5})
    critic.prepare(_ctx(snap))
    s = critic.score(_ctx(snap), _fan())
    omega = np.radians(np.linspace(-15.0, 15.0, 13))
    assert np.all(np.isneginf(s[omega > math.radians(1.0)]))  # every port turn
    assert int(np.argmax(s)) < 6  # the best sample turns to starboard
    # 20 s later own ship has turned 40 deg to starboard: the encounter stays head-on
    later = ObstacleSnapshot(np.array([[0.0, 160.0]]), np.array([[0.0, -2.0]]), np.array([5.0]),
                             np.array([True]), np.array([10.0]), np.array([3.0]),
                             t=20.0)  # fmt: skip
    critic.prepare(_ctx(later, psi=math.radians(50.0)))
    assert [(r.kind.name, r.role.name) for r in critic.tracker.records] == [("HEAD_ON", "GIVE_WAY")]
    assert critic.tracker.active(0) is not None


def test_risk_is_seen_at_the_top_speed_while_getting_under_way():
    # a crossing from starboard on a collision course at 2 m/s (both at (0, 200) at
    # 100 s): at the present 0.3 m/s the straight-line DCPA is 170 m (no risk), at the
    # top speed (v_max = 2 m/s) it is 0 - the critic's tracker sees the encounter
    snap = ObstacleSnapshot(np.array([[200.0, 200.0]]), np.array([[-2.0, 0.0]]),
                            np.array([5.0]), np.array([True]), np.array([10.0]),
                            np.array([3.0]), t=0.0)  # fmt: skip
    critic = CRITICS.make({"type": "colregs", "own_length": 4.0, "own_beam": 1.5})
    critic.prepare(_ctx(snap, u=0.3))
    assert [(r.kind.name, r.role.name) for r in critic.tracker.records] == [
        ("CROSSING", "GIVE_WAY")
    ]


# -- closed loop, judged --------------------------------------------------------------
@pytest.fixture(scope="module")
def runs():
    cache = {}

    def get(case, colregs):
        if (case, colregs) not in cache:
            result = usvplan.simulate(vessel_scenario(case, colregs))
            cache[case, colregs] = (result, judge_case(case, result))
        return cache[case, colregs]

    return get


def test_head_on_alters_to_starboard_and_passes_port_to_port(runs):
    result, (v,) = runs(1, True)
    assert result.outcome == "reached"
    assert v.rule == "head-on" and v.compliant, v.reasons
    assert v.course_change_deg >= 20.0 and v.passed_side == "port"
    assert v.domain_intrusion == 0.0
    # the DWA with discs only (the baseline) does enter the domain: the critic matters
    _, (off,) = runs(1, False)
    assert off.domain_intrusion > 0.0


def test_crossing_give_way_passes_astern(runs):
    result, (v,) = runs(2, True)
    assert result.outcome == "reached"
    assert v.rule == "crossing-give-way" and v.compliant, v.reasons
    assert v.crossed_ahead is False
    assert v.course_change_deg >= 20.0 and v.domain_intrusion == 0.0


def test_overtaking_keeps_out_of_the_domain(runs):
    result, (v,) = runs(3, True)
    assert result.outcome == "reached"
    assert v.rule == "overtaking" and v.compliant, v.reasons
    assert v.domain_intrusion == 0.0 and v.min_distance > 20.0


def test_stand_on_never_turns_to_port_for_the_vessel_on_its_port_side(runs):
    # Imazu 10: give way to TS1 (starboard), stand on for TS2 (port side). The
    # starboard turn opens the range to TS2 and the tracker ends that encounter early;
    # the port veto holds until TS2 is abaft and opening, so the turn back to the
    # route does not come to port of the course at the start before the CPA.
    result, verdicts = runs(10, True)
    assert result.outcome == "reached"
    by_name = {v.target: v for v in verdicts}
    assert by_name["TS2"].rule == "crossing-stand-on" and by_name["TS2"].compliant, by_name[
        "TS2"
    ].reasons
    assert all(v.compliant for v in verdicts), [v.reasons for v in verdicts]


def test_summary_lists_the_encounters(runs):
    result, (v,) = runs(1, True)
    (enc,) = result.summary()["encounters"]
    assert (enc["vessel"], enc["type"], enc["role"]) == (0, "head_on", "give_way")
    # detected as the ship gets under way; the CPA then lies ahead, near the start's 150 s
    assert 0.0 <= enc["t_start"] <= 10.0
    assert enc["dcpa_at_detection"] < 60.0 and 140.0 < enc["tcpa_at_detection"] <= 180.0
    # the manoeuvre: a starboard turn of the judge's size, long before the CPA
    assert enc["manoeuvre_deg"] == pytest.approx(v.course_change_deg, abs=3.0)
    assert enc["manoeuvre_t_s"] < v.t_cpa - 60.0
    assert enc["min_range"] == pytest.approx(v.min_distance, abs=0.5)
    disc_only = usvplan.simulate(scenario(obstacles=[{"radius": 1.0, "velocity": [1.0, 0.0],
                                                      "start": [0.0, 100.0]}]))  # fmt: skip
    assert disc_only.summary()["encounters"] == []


def test_summary_carries_the_judges_verdicts(runs):
    # summary.json has the judge's verdict on every vessel (the same as judging the
    # run from outside), and no warning when the encounter was classified
    result, (v,) = runs(1, True)
    summary = result.summary()
    (seen,) = summary["colregs"]["verdicts"]
    assert summary["colregs"]["compliant"] is True and summary["warnings"] == []
    assert (seen["rule"], seen["compliant"]) == ("head-on", True)
    assert seen["min_distance"] == pytest.approx(v.min_distance, abs=1e-3)
    off = runs(1, False)[0].summary()["colregs"]
    assert off["compliant"] is False and off["verdicts"][0]["domain_intrusion"] > 0.0


def test_vessel_worlds_are_valid_scenarios_with_vessels(tmp_path):
    from usvplan.colregs.encounters import write_vessel_worlds

    paths = write_vessel_worlds(2, 7, tmp_path, colregs=True)
    assert len(paths) == 6  # 2 of each kind
    for path in paths:
        sc = Scenario.from_yaml(path)
        (ob,) = sc.obstacles
        assert ob.vessel and 6.0 <= ob.length <= 20.0  # 0.6-2 x the 10 m target
        assert ob.beam == pytest.approx(ob.length / 3.5, abs=0.01)
        assert sc.critic_specs[-1]["type"] == "colregs"
        assert (sc.critic_specs[-1]["own_length"], sc.critic_specs[-1]["own_beam"]) == (4.0, 1.5)


def test_reproduce_imazu_writes_the_table_and_the_figure(tmp_path, monkeypatch):
    from usvplan.cli.main import main
    from usvplan.experiments import imazu

    monkeypatch.setattr(imazu, "QUICK_CASES", (4,))
    assert main(["reproduce", "imazu", "--quick", "--out", str(tmp_path), "--no-progress"]) == 0
    folder = tmp_path / "imazu"
    md = (folder / "imazu_table.md").read_text()
    assert md.startswith("COLREGs off: 1 cases, 0 collisions")
    rows = (folder / "imazu_table.csv").read_text().splitlines()
    assert rows[0] == ",".join(imazu.COLUMNS)
    assert [r.split(",")[:3] for r in rows[1:]] == [["4", "False", "reached"],
                                                    ["4", "True", "reached"]]  # fmt: skip
    assert (folder / "imazu_tracks.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    runs = json.loads((folder / "imazu_runs.json").read_text())
    assert [r["encounters"][0]["role"] for r in runs] == ["stand_on", "stand_on"]


def test_a_vessel_on_its_route_is_given_way_to_after_its_course_change():
    # a vessel on a two-leg route: westbound across own bow (no risk: DCPA about 250 m),
    # then at its waypoint it turns south onto own track, head-on. The encounter starts
    # at the turn, own ship alters to starboard then, passes port to port, outside the
    # domain, and reaches the goal.
    sc = vessel_scenario(1, True)
    sc["obstacles"] = [{"name": "TS1", "kind": "vessel", "length": 10.0, "beam": 3.0,
                        "radius": 5.0, "speed": 2.0,
                        "waypoints": [[600.0, 650.0], [400.0, 650.0], [400.0, 0.0]]}]  # fmt: skip
    result = usvplan.simulate(sc)
    summary = result.summary()
    assert result.outcome == "reached"
    (enc,) = summary["encounters"]
    assert (enc["type"], enc["role"]) == ("head_on", "give_way")
    assert 100.0 <= enc["t_start"] <= 106.0  # the waypoint is reached at t = 100 s
    assert enc["t_start"] <= enc["manoeuvre_t_s"] <= enc["t_start"] + 5.0
    (verdict,) = summary["colregs"]["verdicts"]
    # the starboard alteration comes after the turn and before the CPA; (the judge reads
    # the situation at its window's start, when the vessel was still crossing clear: its
    # rule is "none", a limit of the judge for vessels that change course)
    assert verdict["course_change_deg"] >= 20.0 and 100.0 <= verdict["course_change_time"] < 120
    assert verdict["domain_intrusion"] == 0.0 and verdict["passed_side"] == "port"
    assert verdict["min_distance"] > 50.0
