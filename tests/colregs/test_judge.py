"""The independent judge on hand-made traces with known verdicts."""

import math

import numpy as np
import pytest

from usvplan.colregs.judge import JudgeParams, TargetTrack, judge
from usvplan.errors import ParameterError

NORTH = math.pi / 2
T = np.arange(0.0, 300.0, 0.5)


def drive(start, psi0, speed, turns):
    """Own trace with heading steps: turns = [(t_from, t_to, delta_heading_rad)] ramps."""
    psi = np.full_like(T, psi0)
    for t0, t1, d in turns:
        psi += d * np.clip((T - t0) / (t1 - t0), 0, 1)
    xy = np.zeros((len(T), 2))
    xy[0] = start
    for k in range(1, len(T)):
        xy[k] = xy[k - 1] + speed * 0.5 * np.array([math.cos(psi[k - 1]), math.sin(psi[k - 1])])
    return xy[:, 0], xy[:, 1], psi


def straight_target(name, start, course, speed, turns=()):
    x, y, _ = drive(start, course, speed, turns)
    return TargetTrack(name, T, x, y, 10.0, 3.0)


def head_on():
    # collision course: both at the origin at t = 150 s
    return straight_target("B", (0.0, 300.0), -NORTH, 2.0)


def test_head_on_starboard_turn_in_time_is_compliant():
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [(20, 25, -math.radians(40)),
                                                   (170, 180, math.radians(40))])  # fmt: skip
    (v,) = judge(T, x, y, psi, [head_on()])
    assert v.rule == "head-on" and v.compliant, v.reasons
    assert v.passed_side == "port"
    assert v.course_change_deg == pytest.approx(40.0, abs=1e-6)
    assert 20 <= v.course_change_time <= 25 and v.domain_intrusion == 0.0
    assert v.min_distance > 60


def test_head_on_port_turn_is_not():
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [(20, 25, math.radians(40))])
    (v,) = judge(T, x, y, psi, [head_on()])
    assert v.rule == "head-on" and not v.compliant
    assert v.passed_side == "starboard"
    assert any("port" in r for r in v.reasons) and any("starboard to starboard" in r
                                                       for r in v.reasons)  # fmt: skip


def test_head_on_late_action_is_flagged():
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [(128, 131, -math.radians(60))])
    (v,) = judge(T, x, y, psi, [head_on()], JudgeParams(domain_scale=0.2))
    assert not v.compliant
    assert any(r.startswith("late") for r in v.reasons), v.reasons


def test_head_on_too_close_at_start_is_said_so_and_not_compliant():
    # collision 20 s ahead at the start (under the 30 s lead): even a turn at once
    # cannot be in time; the verdict names the set-up instead of "late"
    x, y, psi = drive((0.0, -40.0), NORTH, 2.0, [(0, 2, -math.radians(60))])
    target = straight_target("B", (0.0, 40.0), -NORTH, 2.0)
    (v,) = judge(T, x, y, psi, [target], JudgeParams(domain_scale=0.1))
    assert v.rule == "head-on" and not v.compliant
    assert any(r == "too close at start: the CPA 20 s ahead, under the 30 s lead"
               for r in v.reasons), v.reasons  # fmt: skip
    assert not any(r.startswith("late") for r in v.reasons)


def crossing_target(x0=300.0):
    # from the starboard side heading west at 2 m/s: at the origin at t = x0 / 2
    return straight_target("C", (x0, 0.0), math.pi, 2.0)


def test_crossing_give_way_passes_astern():
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [(20, 26, -math.radians(60)),
                                                   (120, 126, math.radians(60))])  # fmt: skip
    (v,) = judge(T, x, y, psi, [crossing_target()])
    assert v.rule == "crossing-give-way" and v.compliant, v.reasons
    assert v.crossed_ahead is False
    assert v.course_change_deg == pytest.approx(60.0, abs=1e-6)


def test_crossing_give_way_passing_ahead_is_not_compliant():
    # speeds up and turns to port to cross ahead of the stand-on vessel
    x, y, psi = drive((0.0, -300.0), NORTH, 3.0, [(20, 26, math.radians(30))])
    (v,) = judge(T, x, y, psi, [crossing_target(200.0)])  # collision at t = 100 s
    assert v.rule == "crossing-give-way" and not v.compliant
    assert v.crossed_ahead is True
    assert any("ahead" in r for r in v.reasons)


def test_crossing_stand_on_keeps_course_while_the_other_gives_way():
    # the target comes from the port side and turns to starboard to pass astern of us
    tgt = straight_target("D", (-300.0, 0.0), 0.0, 2.0, [(20, 26, -math.radians(60))])
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [])
    (v,) = judge(T, x, y, psi, [tgt])
    assert v.rule == "crossing-stand-on" and v.compliant, v.reasons
    # turning to port for it instead is a violation of rule 17(c)
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [(30, 35, math.radians(45))])
    (v,) = judge(T, x, y, psi, [tgt])
    assert not v.compliant and any("port side" in r for r in v.reasons)


def test_no_risk_and_bad_traces():
    far = straight_target("E", (500.0, 300.0), -NORTH, 2.0)
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [])
    (v,) = judge(T, x, y, psi, [far])
    assert v.rule == "none" and v.compliant
    with pytest.raises(ParameterError):
        judge(T[::-1], x, y, psi, [far])


def test_giving_way_to_one_vessel_supersedes_standing_on_for_another():
    from_port = straight_target("P", (-300.0, 0.0), 0.0, 2.0)  # own ship stands on for it
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [(20, 26, -math.radians(60)),
                                                   (120, 126, math.radians(60))])  # fmt: skip
    (alone,) = judge(T, x, y, psi, [from_port])
    assert alone.rule == "crossing-stand-on" and not alone.compliant
    assert any(r.startswith("did not stand on") for r in alone.reasons)
    both = judge(T, x, y, psi, [crossing_target(), from_port])
    assert [v.rule for v in both] == ["crossing-give-way", "crossing-stand-on"]
    assert all(v.compliant for v in both), [v.reasons for v in both]


def test_turning_back_after_crossing_astern_is_free():
    # a slow target heading west; own ship turns 45 deg to starboard, back to north,
    # crosses the target's track astern of it, then turns 70 deg to port toward its
    # route: the least range comes after that turn, which the judge does not count
    slow = straight_target("S", (75.0, 0.0), math.pi, 0.5)
    turns = [(10, 16, -math.radians(45)), (60, 66, math.radians(45))]
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [*turns, (165, 169, math.radians(70))])
    (v,) = judge(T, x, y, psi, [slow], JudgeParams(domain_scale=0.1))
    assert v.rule == "crossing-give-way" and v.crossed_ahead is False
    assert v.t_cpa > 169 and v.compliant, v.reasons
    assert v.course_change_deg == pytest.approx(45.0, abs=1e-6)
    # the same port turn before crossing the track is judged
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [*turns, (100, 104, math.radians(70))])
    (v,) = judge(T, x, y, psi, [slow], JudgeParams(domain_scale=0.1))
    assert any("port" in r for r in v.reasons), v.reasons


def test_crossing_astern_of_the_first_sample_counts_as_astern():
    # the same manoeuvre, but own ship crosses the target's line just behind the point
    # where its recorded track begins: still astern of it (the line it came along), so
    # the turn back toward the route after that is free
    turns = [(10, 16, -math.radians(45)), (60, 66, math.radians(45))]
    x, y, psi = drive((0.0, -300.0), NORTH, 2.0, [*turns, (165, 169, math.radians(70))])
    k = int(np.argmax(y >= 0.0))  # own ship crosses y = 0 here
    slow = straight_target("S", (x[k] - 5.0, 0.0), math.pi, 0.5)
    (v,) = judge(T, x, y, psi, [slow], JudgeParams(domain_scale=0.1))
    assert v.rule == "crossing-give-way" and v.crossed_ahead is False
    assert v.compliant, v.reasons
    assert v.course_change_deg == pytest.approx(45.0, abs=1e-6)
