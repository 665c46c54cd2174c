"""Thresholds that scale with the ships: the USV anchor, the ship floors, overrides, use."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.colregs import ColregsParams, Encounter, classify
from usvplan.colregs.cost import CostParams
from usvplan.colregs.judge import JudgeParams, TargetTrack, judge
from usvplan.colregs.log import OwnTrace, VesselTracks, colregs_report, verdict_columns
from usvplan.colregs.scaling import KNOT, NAUTICAL_MILE, manoeuvre_time, resolve, thresholds
from usvplan.errors import ParameterError

# the absolute defaults of the shipped USV tuning (ColregsParams, CostParams, JudgeParams
# and the critic's crossing_hold before the thresholds were derived)
USV_TUNING = {
    "risk_dcpa": 60.0, "safe_dcpa": 50.0, "act_dcpa": 40.0, "clear_range": 100.0,
    "domain_buffer": 20.0, "detect_range": 600.0, "risk_tcpa": 180.0, "act_tcpa": 75.0,
    "act_time": 90.0, "min_lead": 30.0, "crossing_hold": 60.0, "hold_time": 5.0,
    "pass_give": 0.0, "pass_stand": 0.0,
}  # fmt: skip


@pytest.mark.parametrize("speed", [0.8, 2.0])  # Imazu's slow and normal 10 m targets
def test_the_usv_scale_gets_exactly_the_shipped_tuning(speed):
    th = thresholds(4.0, 2.0, [10.0], [speed])
    got = {k: float(np.ravel(v)[0]) for k, v in th._asdict().items()}
    assert got == pytest.approx(USV_TUNING, rel=1e-12, abs=1e-12)


def test_a_ferry_keeps_a_mile_and_is_judged_at_half_a_mile():
    # 122 m at 10 kn meeting a 50 m ship at 10 kn: the lengths and the domain give less
    # than the open-sea mile, so the mile holds; the judge's half and quarter mile
    th = thresholds(122.0, 10 * KNOT, [50.0], [10 * KNOT])
    assert th.safe_dcpa[0] == pytest.approx(NAUTICAL_MILE)
    assert (th.pass_give, th.pass_stand) == pytest.approx((926.0, 463.0))
    # a 300 m target at 15 kn: twice the domain's starboard semi-axis, more than the mile
    big = thresholds(122.0, 10 * KNOT, [300.0], [15 * KNOT])
    assert big.safe_dcpa[0] > 1.2 * NAUTICAL_MILE
    # the floor fades in between 20 and 100 m of own length
    assert thresholds(20.0, 5.0, [1.0], [1.0]).pass_give == 0.0
    assert thresholds(60.0, 5.0, [1.0], [1.0]).pass_give == pytest.approx(463.0)


@settings(max_examples=60, deadline=None)
@given(
    length=st.floats(2.0, 400.0),
    speed=st.floats(0.5, 12.0),
    tgt=st.lists(st.tuples(st.floats(2.0, 400.0), st.floats(0.0, 12.0)), min_size=1,
                 max_size=4),
)  # fmt: skip
def test_times_in_manoeuvring_times_and_distances_in_passing_distances(length, speed, tgt):
    arr = np.array(tgt)
    th = thresholds(length, speed, arr[:, 0], arr[:, 1])
    tau = manoeuvre_time(length, speed)
    assert tau == pytest.approx(5.0 * length / speed)
    assert (th.risk_tcpa, th.act_tcpa, th.hold_time) == pytest.approx(
        (18 * tau, 7.5 * tau, tau / 2)
    )
    np.testing.assert_allclose(th.risk_dcpa, 1.2 * th.safe_dcpa)
    np.testing.assert_allclose(th.act_dcpa, 0.8 * th.safe_dcpa)
    # never less than five target lengths; a longer target never gets a smaller distance
    assert np.all(th.safe_dcpa >= 5.0 * arr[:, 0] - 1e-9)
    longer = thresholds(length, speed, arr[:, 0] * 1.5, arr[:, 1])
    assert np.all(longer.safe_dcpa >= th.safe_dcpa)
    # detection: the head-on closing speed for 5/6 of the risk horizon
    closing = speed + np.maximum(speed, arr[:, 1])
    np.testing.assert_allclose(th.detect_range, closing * th.risk_tcpa * 5 / 6)


def test_explicit_values_override_and_a_tactical_diameter_shortens_the_times():
    th = resolve(CostParams(safe_dcpa=80.0, act_tcpa=12.0), 2.0, [10.0, 30.0], [2.0, 2.0])
    assert th.safe_dcpa.tolist() == [80.0, 80.0] and th.act_tcpa == 12.0
    assert th.risk_dcpa.tolist() == [60.0, 180.0]  # still derived
    turning = resolve(ColregsParams(own_length=300.0, tactical_diameter=900.0), 15 * KNOT,
                      [300.0], [15 * KNOT])  # fmt: skip
    assert turning.risk_tcpa / 60 == pytest.approx(18 * 900 / (15 * KNOT) / 60)
    assert ColregsParams(own_speed=3.0).own_speed == 3.0
    with pytest.raises(ParameterError, match="own_speed"):
        ColregsParams(own_speed=-1.0)
    # the critic's parameters take the fields too (a YAML key: own_speed, safe_dcpa, ...)
    from usvplan.control.dwa.critics.colregs import ColregsCriticParams

    names = {f.name for f in dataclasses.fields(ColregsCriticParams)}
    assert {"own_speed", "tactical_diameter", "safe_dcpa", "risk_dcpa", "crossing_hold"} <= names


def test_classification_sees_each_targets_size():
    # two crossing vessels with the same 40 m DCPA: a 10 m one is a risk (60 m), a 6 m
    # one is not (36 m)
    own = (0.0, 0.0, math.pi / 2, 2.0)
    y0 = 150.0 + 40.0 * math.sqrt(2.0)  # westbound at own speed: DCPA = |x0 - y0| / sqrt 2
    start = [[150.0, y0], [150.0, y0]]
    kind, _ = classify(own, start, [math.pi, math.pi], [2.0, 2.0], tgt_length=[10.0, 6.0])
    assert [Encounter(k) for k in kind] == [Encounter.CROSSING, Encounter.NONE]


def _straight(t, x0, y0, vx, vy):
    return x0 + vx * t, y0 + vy * t


def test_the_judge_asks_half_a_mile_of_a_ship_and_nothing_of_a_usv():
    # own ship north, a ship coming south 700 m to port (a head-on by sectors); own
    # ship alters 25 deg to starboard for 10 s, early, and passes port to port about
    # 730 m off: a ship (150 m) fails on the half mile
    t = np.arange(0.0, 1200.0, 2.0)
    psi = np.where((t >= 100.0) & (t < 110.0), math.pi / 2 - math.radians(25.0), math.pi / 2)
    speed = 7.7
    x = np.cumsum(np.r_[0.0, speed * np.cos(psi[:-1]) * 2.0])
    y = np.cumsum(np.r_[0.0, speed * np.sin(psi[:-1]) * 2.0])
    tx, ty = _straight(t, -700.0, 9000.0, 0.0, -speed)
    target = TargetTrack("TS1", t, tx, ty, 150.0, 25.0)
    (ship,) = judge(t, x, y, psi, [target], JudgeParams(own_length=150.0, own_beam=25.0,
                                                        own_speed=speed))  # fmt: skip
    assert ship.rule == "head-on"
    least = f"passed at {ship.min_distance:.0f} m, under the 926 m of the rule"
    assert 700.0 < ship.min_distance < 926.0 and ship.reasons == (least,)
    # the same geometry for a 4 m boat among 10 m craft, shrunk to its scale: no
    # distance rule (the domain still counts)
    k = 4.0 / 150.0
    (boat,) = judge(t, x * k, y * k, psi, [TargetTrack("TS1", t, tx * k, ty * k, 10.0, 3.0)],
                    JudgeParams(own_length=4.0, own_beam=1.5, own_speed=speed * k))  # fmt: skip
    assert not any(r.startswith("passed at") for r in boat.reasons)


def test_report_warns_when_no_encounter_was_seen_inside_a_domain():
    # own ship at rest 15 m astern of a 10 m vessel that draws away: no risk of
    # collision (range opening), so no encounter, but own hull is inside its domain
    t = np.arange(0.0, 20.0, 0.5)
    own = OwnTrace(t, 0 * t, 0 * t, np.full_like(t, math.pi / 2), 0 * t, 4.0, 1.5, 2.0, 0.5)
    xy = np.stack([0 * t, 15.0 + 3.0 * t], -1)[:, None]  # faster than own 2 m/s
    ships = VesselTracks([3], xy, np.tile([[0.0, 3.0]], (len(t), 1, 1)), np.array([10.0]),
                         np.array([3.0]))  # fmt: skip
    on = colregs_report(own, ships, colregs_on=True)
    assert on["encounters"] == []
    (warning,) = on["warnings"]
    assert "no encounter was ever classified" in warning and "vessel(s) 3" in warning
    assert colregs_report(own, ships, colregs_on=False)["warnings"] == []
    cols = verdict_columns(on)
    assert cols["colregs_compliant"] is False and cols["colregs_warnings"] == 1
    assert cols["colregs_head_on"] == "" and cols["colregs_encounters"] == 0
    empty = VesselTracks([], np.zeros((len(t), 0, 2)), np.zeros((len(t), 0, 2)),
                         np.zeros(0), np.zeros(0))  # fmt: skip
    assert verdict_columns(colregs_report(own, empty, colregs_on=True))["colregs_compliant"] is None
