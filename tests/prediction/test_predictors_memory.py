"""The track-memory predictor, and what every registered predictor must do."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.errors import ParameterError
from usvplan.prediction.memory import TrackMemory
from usvplan.prediction.predictors import PREDICTORS, ConstantTurn
from usvplan.snapshot import ObstacleSnapshot


def circle_snapshot(centre, radius, rate, phase, t):
    """A disc on a circle (counter-clockwise for ``rate > 0``) at time ``t``."""
    a = phase + rate * t
    pos = np.array([[centre[0] + radius * math.cos(a), centre[1] + radius * math.sin(a)]])
    vel = np.array([[-radius * rate * math.sin(a), radius * rate * math.cos(a)]])
    return ObstacleSnapshot(pos, vel, np.array([0.5]), t=t)


def feed(preds, snapshots):
    for snap in snapshots:
        for pred in preds:
            pred.observe(snap)
    return snap


circles = st.tuples(
    st.floats(-20, 20),
    st.floats(-20, 20),
    st.floats(1.0, 8.0),  # radius [m]
    st.floats(0.5, 2.0),  # speed [m/s]
    st.sampled_from([1.0, -1.0]),  # counter-clockwise or clockwise
    st.floats(-math.pi, math.pi),
    st.sampled_from([0.1, 0.2, 0.25]),  # control period [s]
)


@settings(max_examples=40, deadline=None)
@given(circles, st.floats(0.05, 0.95))
def test_a_disc_on_a_circle_is_predicted_exactly_after_one_lap(c, extra):
    cx, cy, radius, speed, sense, phase, period = c
    rate = sense * speed / radius
    lap = 2.0 * math.pi / abs(rate)
    pred = TrackMemory()
    steps = math.ceil((1.0 + extra) * lap / period)  # a lap and a part, off the sampling
    snap = feed(
        [pred], [circle_snapshot((cx, cy), radius, rate, phase, k * period) for k in range(steps)]
    )
    assert pred.match(snap)[0] is not None
    dt, n = 0.2, math.ceil(1.5 * lap / 0.2)  # further than one more lap
    track = pred.predict(snap, dt, n)
    truth = np.array(
        [
            circle_snapshot((cx, cy), radius, rate, phase, snap.t + k * dt).positions[0]
            for k in range(n + 1)
        ]
    )
    np.testing.assert_allclose(track[:, 0], truth, atol=1e-6)


def test_before_its_first_lap_a_disc_on_a_circle_is_predicted_by_constant_turn():
    memory, turn = TrackMemory(), ConstantTurn()
    # 3 m radius at 1 m/s: a lap takes 6 pi s, seen for 15 s
    snap = feed(
        [memory, turn], [circle_snapshot((0, 0), 3.0, 1 / 3, 0.0, 0.1 * k) for k in range(150)]
    )
    assert memory.match(snap) == [None]
    np.testing.assert_array_equal(memory.predict(snap, 0.25, 40), turn.predict(snap, 0.25, 40))


def test_a_straight_mover_falls_back_to_constant_velocity():
    vel = np.array([[1.0, -0.5], [0.0, 0.3]])
    start = np.array([[0.0, 0.0], [5.0, 5.0]])
    pred = TrackMemory()
    snaps = [
        ObstacleSnapshot(start + 0.1 * k * vel, vel, np.ones(2), t=0.1 * k) for k in range(400)
    ]
    snap = feed([pred], snaps)
    assert pred.match(snap) == [None, None]
    np.testing.assert_allclose(pred.predict(snap, 0.2, 50), snap.predict(10.0, 0.2), atol=1e-12)


def test_a_mover_that_leaves_its_loop_falls_back_to_constant_turn():
    # a lap and a half on a circle of 2 m at 1 m/s, then on along the tangent (straight)
    memory, turn = TrackMemory(), ConstantTurn()
    rate, t_off = 0.5, 1.5 * 4.0 * math.pi
    for k in range(round((t_off + 3.0) / 0.1) + 1):
        t = 0.1 * k
        snap = circle_snapshot((0, 0), 2.0, rate, 0.0, min(t, t_off))
        if t > t_off:
            pos = snap.positions + (t - t_off) * snap.velocities
            snap = ObstacleSnapshot(pos, snap.velocities, np.array([0.5]), t=t)
        feed([memory, turn], [snap])
        if t_off < t < t_off + 0.15:  # still near the circle: replayed
            assert memory.match(snap)[0] is not None
    assert memory.match(snap) == [None]  # 3 m down the tangent, 2.1 m off the circle
    np.testing.assert_array_equal(memory.predict(snap, 0.25, 20), turn.predict(snap, 0.25, 20))


def test_the_memory_is_capped_and_a_lap_longer_than_it_is_not_replayed():
    pred = TrackMemory(TrackMemory.Params(max_samples=50))
    turn = ConstantTurn()
    # a lap of 2 pi s seen every 0.1 s: 63 samples a lap, more than 50
    snap = feed([pred, turn], [circle_snapshot((0, 0), 1.0, 1.0, 0.0, 0.1 * k) for k in range(200)])
    times, pos, vel = pred.record()
    assert times.shape == (50,) and pos.shape == (50, 1, 2) and vel.shape == (50, 1, 2)
    np.testing.assert_allclose(times, 0.1 * np.arange(150, 200))
    assert pred.match(snap) == [None]
    np.testing.assert_array_equal(pred.predict(snap, 0.25, 20), turn.predict(snap, 0.25, 20))
    # with room for a lap it is replayed
    roomy = TrackMemory(TrackMemory.Params(max_samples=80))
    feed([roomy], [circle_snapshot((0, 0), 1.0, 1.0, 0.0, 0.1 * k) for k in range(200)])
    assert roomy.match(snap)[0] is not None
    with pytest.raises(ParameterError, match="max_samples"):
        PREDICTORS.make({"type": "track_memory", "max_samples": 1_000_000})


def test_a_new_set_of_discs_or_time_going_back_starts_a_new_record():
    pred = TrackMemory()
    feed([pred], [circle_snapshot((0, 0), 1.0, 1.0, 0.0, 0.1 * k) for k in range(100)])
    two = ObstacleSnapshot(np.zeros((2, 2)), np.ones((2, 2)), np.ones(2), t=10.0)
    pred.observe(two)
    assert pred.record()[0].tolist() == [10.0]
    pred.observe(circle_snapshot((0, 0), 1.0, 1.0, 0.0, 5.0))
    assert pred.record()[0].tolist() == [5.0]
    pred.observe(circle_snapshot((0, 0), 1.0, 1.0, 0.0, 5.0))  # the same instant again
    assert pred.record()[0].tolist() == [5.0]


def racetrack_snapshot(t, side=2.0, speed=1.0):
    """A disc at ``speed`` on a racetrack: straights of ``side`` joined by half circles
    of radius ``side / pi`` (each part takes ``side / speed``), from (0, -r) at t = 0."""
    r = side / math.pi
    part, u = divmod(speed * t / side, 1.0)
    part = int(part) % 4
    if part in (0, 2):
        sign = 1.0 if part == 0 else -1.0
        pos = [side * (u if part == 0 else 1.0 - u), -sign * r]
        vel = [sign * speed, 0.0]
    else:
        a = math.pi * u + (-0.5 * math.pi if part == 1 else 0.5 * math.pi)
        cx = side if part == 1 else 0.0
        pos = [cx + r * math.cos(a), r * math.sin(a)]
        vel = [-speed * math.sin(a), speed * math.cos(a)]
    return ObstacleSnapshot(np.array([pos]), np.array([vel]), np.array([0.5]), t=t)


@pytest.mark.parametrize("seen", [100, 113, 137])  # a lap is 8 s, 80 samples
def test_a_racetrack_is_replayed_exactly_where_constant_turn_is_metres_off(seen):
    memory, turn = TrackMemory(), ConstantTurn()
    snap = feed([memory, turn], [racetrack_snapshot(0.1 * k) for k in range(seen)])
    dt, n = 0.2, 60  # 12 s, a lap and a half
    truth = np.array([racetrack_snapshot(snap.t + k * dt).positions[0] for k in range(n + 1)])
    np.testing.assert_allclose(memory.predict(snap, dt, n)[:, 0], truth, atol=1e-6)
    assert np.max(np.hypot(*(turn.predict(snap, dt, n)[:, 0] - truth).T)) > 1.0


def _with_a_flickering_track(snap, k):
    """``snap``'s disc as track 7, with a second track (an id new every 30 steps) that
    comes and goes every few steps, in front of it or behind it."""
    if k % 4 == 3:
        return ObstacleSnapshot(
            snap.positions, snap.velocities, snap.radii, t=snap.t, ids=np.array([7])
        )
    other = np.array([[50.0 + k, -50.0]])
    pos = np.vstack([other, snap.positions]) if k % 2 else np.vstack([snap.positions, other])
    vel = (
        np.vstack([[1.0, 0.0], snap.velocities])
        if k % 2
        else np.vstack([snap.velocities, [1.0, 0.0]])
    )
    ids = np.array([100 + k // 30, 7]) if k % 2 else np.array([7, 100 + k // 30])
    return ObstacleSnapshot(pos, vel, np.full(2, 0.5), t=snap.t, ids=ids)


def test_with_identities_a_track_keeps_its_history_while_others_come_and_go():
    """A tracker's snapshots (``ids``): the number and order of the tracks change every
    step; the disc on a circle (track 7) is still predicted by its turn before a lap
    and replayed after one, exactly as if it were alone."""
    rate, period = 0.5, 0.1
    lap = 2.0 * math.pi / rate
    alone, memory, turn = TrackMemory(), TrackMemory(), ConstantTurn()
    for k in range(round(1.3 * lap / period)):
        snap = circle_snapshot((2.0, 1.0), 2.0, rate, 0.3, k * period)
        mixed = _with_a_flickering_track(snap, k)
        alone.observe(snap)
        memory.observe(mixed)
        turn.observe(mixed)
        row = int(np.flatnonzero(mixed.ids == 7)[0])
        if k > 20:  # the window's oldest snapshot holds track 7: the circle's turn rate
            assert turn.turn_rates(mixed)[row] == pytest.approx(rate, rel=1e-6)
    assert alone.match(snap)[0] is not None
    hit = memory.match(mixed)[row]
    assert hit is not None and hit == pytest.approx(alone.match(snap)[0])
    np.testing.assert_allclose(
        memory.predict(mixed, 0.25, 60)[:, row], alone.predict(snap, 0.25, 60)[:, 0], atol=1e-9
    )
    bound = memory.error_bound(np.array([0.0, 10.0]))
    assert np.isfinite(bound[row]).all() and np.isnan(bound[1 - row]).all()


def test_a_track_unseen_for_part_of_its_lap_is_not_replayed():
    rate, period = 0.5, 0.1
    lap = 2.0 * math.pi / rate
    memory = TrackMemory()
    for k in range(round(1.3 * lap / period)):
        snap = circle_snapshot((0.0, 0.0), 2.0, rate, 0.0, k * period)
        if 40 <= k < 60:  # out of view (behind an island) for 2 s of the lap
            snap = ObstacleSnapshot(
                np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), t=snap.t, ids=np.zeros(0, int)
            )
        else:
            snap = ObstacleSnapshot(
                snap.positions, snap.velocities, snap.radii, t=snap.t, ids=np.array([3])
            )
        memory.observe(snap)
    assert memory.match(snap) == [None]
    memory.predict(snap, 0.25, 8)
    assert memory.error_bound(np.array([1.0])) is None  # nothing vouched for


@settings(max_examples=60, deadline=None)
@given(
    gaps=st.lists(st.tuples(st.integers(0, 250), st.integers(1, 30)), max_size=4),
    speed=st.floats(0.5, 2.0),
)
def test_a_track_seen_with_gaps_is_predicted_finite_and_replayed_only_when_its_lap_is_whole(
    gaps, speed
):
    """A tracker's track on a circle, unseen for random stretches: every prediction is
    finite (a match read a sample the track was unseen at: NaN, found in a closed loop
    with detections), and where it is replayed its lap since the match was seen whole."""
    rate, period = speed / 2.0, 0.1
    hidden = {k for start, length in gaps for k in range(start, start + length)}
    memory = TrackMemory()
    for k in range(round(1.5 * 2.0 * math.pi / rate / period)):
        snap = circle_snapshot((0.0, 0.0), 2.0, rate, 0.0, k * period)
        seen = k not in hidden
        snap = ObstacleSnapshot(
            snap.positions[:seen], snap.velocities[:seen], snap.radii[:seen], t=snap.t,
            ids=np.array([5])[:seen],
        )  # fmt: skip
        memory.observe(snap)
        if seen and k % 5 == 0:
            track = memory.predict(snap, 0.25, 48)
            assert np.isfinite(track).all()
            hit = memory.match(snap)[0]
            if hit is not None:
                t, pos, _ = memory.record()
                assert np.isfinite(pos[t >= hit[0] - period, 0]).all()


def test_a_match_next_to_a_gap_in_the_record_is_no_match_not_nan():
    """The case a closed loop with detections hit (a NaN prediction, refused by SIPP):
    the nearest recorded pass starts right after a stretch the track was unseen, the
    sample before it (seen, but at a heading off the circle's: not a near sample) is the
    search's lower end, and the foot of the present point lies before it. The search's
    finite difference at that end reads the unseen sample: NaN. No replay then."""
    rate, period = 0.5, 0.1  # 2 m circle at 1 m/s: a lap of 4 pi s
    memory = TrackMemory()
    for k in range(155):  # to t = 15.4 s: the foot one lap back at 2.83 s
        snap = circle_snapshot((0.0, 0.0), 2.0, rate, 0.0, k * period)
        if 20 <= k <= 28:
            snap = ObstacleSnapshot(
                np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), t=snap.t, ids=np.zeros(0, int)
            )
        else:
            vel = snap.velocities
            if k == 29:  # turned 0.5 rad off the circle's heading
                c, s = math.cos(0.5), math.sin(0.5)
                vel = vel @ np.array([[c, s], [-s, c]])
            snap = ObstacleSnapshot(snap.positions, vel, snap.radii, t=snap.t, ids=np.array([5]))
        memory.observe(snap)
    assert memory.match(snap) == [None]
    assert np.isfinite(memory.predict(snap, 0.25, 48)).all()
