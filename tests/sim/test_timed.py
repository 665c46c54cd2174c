"""planner: sipp in the closed loop: a timed path the DWA follows in time (usvplan.sim.timed)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.control.tracking import TimedTracker
from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.planning.sipp import SIPPParams
from usvplan.sim.api import simulate
from usvplan.sim.obstacles import MovingObstacle
from usvplan.sim.timed import KnownTracks, TimedRoute
from usvplan.snapshot import ObstacleSnapshot

VESSEL = {"robot_radius": 0.2, "v_max": 0.5, "max_yaw_rate_deg": 90.0, "max_yaw_accel_deg": 360.0}


def _sweeper(x: float, speed: float, phase: float) -> dict:
    """A 0.5 m disc sweeping up and down across y = 4 at ``x`` (between y = 1 and 7)."""
    period = 2 * 6.0 / speed
    ts = np.linspace(0.0, period, 49)
    ys = 4.0 + 3.0 * np.sin(2 * math.pi * (ts / period) + phase)
    # a triangle wave is the same sweep at constant speed; a sine is smooth enough here
    return {
        "name": f"sweeper{x:g}",
        "radius": 0.5,
        "trajectory": [[float(t), x, float(y)] for t, y in zip(ts, ys, strict=True)],
        "loop": True,
    }


def _crossing(planner, phases=(0.0, 2.0)) -> dict:
    return {
        "map": {"rows": ["." * 120] * 80, "resolution": 0.1},
        "start": [1.05, 4.05, 0.0],
        "goal": [11.05, 4.05],
        "goal_tolerance": 0.5,
        "time_limit": 90.0,
        "vehicle": VESSEL,
        "planner": planner,
        "dwa": {"safety_margin": 0.1},
        "obstacles": [_sweeper(4.0, 1.5, phases[0]), _sweeper(8.0, 2.0, phases[1])],
    }


@pytest.mark.parametrize("phases", [(0.0, 2.0), (1.0, 4.0), (3.0, 0.5)])
def test_the_vessel_times_its_crossings_of_two_sweeping_discs(phases):
    # Two discs 3 and 4 times faster than the vessel sweep across its route; with their
    # tracks known the timed path waits for each gap, and the vessel follows it in time.
    result = simulate(_crossing({"type": "sipp", "futures": "known"}, phases))
    s = result.summary()
    assert s["outcome"] == "reached"
    assert s["min_dist_moving_m"] > 0.0
    assert any(e.kind == "replanned" and e.detail.startswith("timed") for e in result.events)


def test_the_speed_asked_for_is_zero_in_a_wait_and_the_pace_after_it():
    # A straight timed path with a 4 s wait in the middle.
    grid = GridMap(np.zeros((40, 120), bool), resolution=0.1)
    tr = TimedTracker(grid, 1.0, False, 0.3, 2.0, window=10_000)
    tr.reset_timed(np.array([[1.05, 2.0], [4.05, 2.0], [4.05, 2.0], [8.05, 2.0]]),
                   np.array([0.0, 7.5, 11.5, 21.5]))  # fmt: skip
    # it faces the way on: the point 1 m (arc) on, to a densified point (a quarter cell)
    assert tr.lookahead_point(4.05, 2.0, 7.5) == pytest.approx([5.05, 2.0], abs=0.025)
    assert tr.speed_cap(4.05, 2.0, 7.5) == pytest.approx(0.0)
    assert tr.speed_cap(4.05, 2.0, 10.5) == pytest.approx(0.5 * 0.4)  # 0.5 m/s for 1 s of 2


@settings(max_examples=60, deadline=None)
@given(
    speed=st.floats(0.1, 3.0),
    heading=st.floats(-math.pi, math.pi),
    t=st.floats(0.0, 4.0),
    lead=st.floats(0.5, 3.0),
)
def test_on_schedule_the_speed_asked_for_is_the_plans(speed, heading, t, lead):
    grid = GridMap(np.zeros((200, 200), bool), resolution=0.1)
    tr = TimedTracker(grid, 1.0, False, 0.3, lead, window=10_000)
    a = np.array([10.0, 10.0])
    d = np.array([math.cos(heading), math.sin(heading)])
    length = speed * 8.0
    tr.reset_timed(np.stack([a, a + length * d]), np.array([0.0, 8.0]))
    here = a + speed * t * d
    tr.lookahead_point(*here, t)
    # the densified point nearest to the vessel is at most a quarter cell off
    assert tr.speed_cap(*here, t) == pytest.approx(speed, abs=0.075 / lead)


def test_known_tracks_are_the_obstacles_true_future():
    ob = MovingObstacle.along_waypoints([(0, 0), (4, 0), (4, 3)], speed=2.0, radius=0.5)
    snap = ObstacleSnapshot(np.zeros((1, 2)), np.zeros((1, 2)), np.array([0.5]), t=1.0)
    pred = KnownTracks([ob]).predict(snap, 0.5, 4)
    assert pred[:, 0].tolist() == [[2.0, 0.0], [3.0, 0.0], [4.0, 0.0], [4.0, 1.0], [4.0, 2.0]]


def test_replans_when_off_the_plan_and_at_the_period():
    grid = GridMap(np.zeros((60, 60), bool), resolution=0.1)
    p = SIPPParams(futures="known", replan_period=3.0, replan_offset=0.5)
    route = TimedRoute(p, grid, [], 0.2, 0.5, 60.0)
    snap = ObstacleSnapshot.empty()
    start, goal = np.array([0.55, 3.05]), np.array([5.55, 3.05])
    assert route.due(0.0, start, snap) == "no timed path yet"
    plan, note = route.replan(0.0, start, goal, snap)
    assert plan is not None and note == ""
    assert plan.times[-1] == pytest.approx(5.0 / 0.45)  # a straight row at 0.9 v_max
    assert route.due(1.0, start + np.array([0.45, 0.0]), snap) == ""
    assert route.due(1.0, start + np.array([0.45, 0.6]), snap) == "0.60 m off the timed path"
    assert route.due(3.0, start + np.array([1.35, 0.0]), snap) == "period"


def test_closed_loop_parameters_are_checked():
    with pytest.raises(ParameterError, match="futures"):
        SIPPParams(futures="psychic")
    with pytest.raises(ParameterError, match="cruise"):
        SIPPParams(cruise=1.5)


def test_a_generated_arena_as_written_is_crossed_on_its_timed_path():
    # 14 discs at up to 4x the vessel's speed (medium): the arena's own keys (sipp on the
    # known tracks) cross it without touching a disc
    from usvplan.worlds.dynamic import dynamic_world

    w = dynamic_world(np.random.default_rng(1))
    assert (w.meta["difficulty"], w.meta["movers"]) == ("medium", 14)
    result = simulate({**w.scenario, "map": w.grid})
    assert result.outcome == "reached"
    assert result.summary()["min_dist_moving_m"] > 0.0


def _predicted_route(**kw) -> TimedRoute:
    from usvplan.prediction.predictors import ConstantVelocity

    grid = GridMap(np.zeros((60, 80), bool), resolution=0.1)
    p = SIPPParams(futures="predicted", **kw)
    return TimedRoute(p, grid, [], 0.2, 0.5, 60.0, ConstantVelocity())


@settings(max_examples=40, deadline=None)
@given(
    growth=st.floats(0.0, 1.0),
    accel=st.floats(0.0, 1.0),
    cap=st.floats(0.0, 3.0),
    horizon=st.floats(0.5, 12.0),
    base=st.sampled_from([0.0, 0.3]),
)
def test_a_predicted_disc_grows_with_the_prediction_age_up_to_the_cap(
    growth, accel, cap, horizon, base
):
    route = _predicted_route(
        growth=growth,
        growth_accel=accel,
        growth_cap=cap,
        prediction_horizon=horizon,
        growth_base=base,
    )
    snap = ObstacleSnapshot(np.array([[3.0, 2.0]]), np.array([[1.0, -0.5]]), np.array([0.5]))
    route.predictor.observe(snap)
    mv = route._movers(0.0, snap, 50.0)
    n = math.ceil(horizon / 0.25)
    t = 0.25 * np.arange(n + 1)
    np.testing.assert_allclose(mv.times[:-1], t)
    assert mv.times[-1] == pytest.approx(t[-1] + 1e-3)  # then it leaves the map
    np.testing.assert_allclose(
        mv.positions[0, :-1], np.array([3.0, 2.0]) + np.outer(t, [1.0, -0.5])
    )
    grown = np.minimum(base + growth * t + 0.5 * accel * t**2, max(cap, base))
    np.testing.assert_allclose(mv.radii[0], 0.5 + np.append(grown, grown[-1]))
    assert mv.positions[0, -1, 1] < 0.0  # below the map's lower edge


def test_a_mover_that_leaves_its_predicted_disc_is_a_replan_and_a_failure_is_retried_soon():
    route = _predicted_route(
        growth=1.0, growth_accel=0.0, growth_cap=1.5, replan_drift=0.3, predicted_period=1.0
    )  # growth_base 0: the disc as observed at first
    start, goal = np.array([0.55, 4.55]), np.array([7.55, 4.55])
    snap = ObstacleSnapshot(np.array([[7.5, 0.5]]), np.zeros((1, 2)), np.array([0.3]))
    route.predictor.observe(snap)
    assert route.replan(0.0, start, goal, snap)[0] is not None

    def due(t, dy):
        moved = ObstacleSnapshot(np.array([[7.5, 0.5 + dy]]), np.zeros((1, 2)), snap.radii, t=t)
        return route.due(t, start + np.array([0.45 * t, 0.0]), moved)

    # at 0.2 s the disc has grown by 0.2 m: replan_drift (0.3 m) is the bar
    assert due(0.2, 0.29) == ""
    assert due(0.2, 0.31) == "a mover 0.31 m off its prediction"
    # at 0.8 s it has grown by 0.8 m: the mover is still inside its predicted disc at 0.79
    assert due(0.8, 0.79) == ""
    assert due(0.8, 0.81) == "a mover 0.81 m off its prediction"
    # the period with predicted movers is predicted_period (here 1 s), not replan_period (3 s)
    assert due(1.0, 0.0) == "period"
    # 7 m to go with 3 s left: no plan; tried again after retry_period (0.5 s)
    fresh = _predicted_route()
    fresh.predictor.observe(snap)
    assert fresh.replan(57.0, start, goal, snap)[0] is None
    assert fresh.due(57.4, start, snap) == ""
    assert fresh.due(57.5, start, snap) == "no timed path yet"


@pytest.mark.parametrize("goal_x", [19.5, 19.2, 18.8])
def test_with_no_movers_the_timed_route_reaches_the_goal_at_cruise(goal_x):
    # a regression: the empty snapshot said t = 0, so the timed-path critic held the
    # vessel where the plan was at t = 0; and a plan from inside the goal's cell was the
    # vessel's own point alone, so it stopped just outside the tolerance
    sc = {
        "map": {"rows": ["." * 20] * 5},
        "start": [0.5, 2.5, 0.0],
        "goal": [goal_x, 2.5],
        "planner": "sipp",
        "time_limit": 60.0,
    }
    res = simulate(sc)
    assert res.outcome == "reached", res.events[-3:]
    # 1 m/s top speed, 0.5 m/s^2: the crossing takes the distance at cruise plus the
    # speed-up, well under twice the time at full speed
    assert res.trace["t"][-1] < 2.0 * (goal_x - 0.5)


def test_the_empty_snapshot_keeps_its_time():
    assert ObstacleSnapshot.empty(7.5).t == 7.5
    assert ObstacleSnapshot.empty().t == 0.0


def test_a_replayed_loop_is_planned_to_the_pattern_horizon_with_the_predictors_bound():
    """A disc on a circle seen for more than a lap is replayed (track_memory vouches for
    it: its own error bound, to ``pattern_horizon``); a straight mover beside it is
    grown by the route's growth and leaves the plan after ``prediction_horizon``."""
    from usvplan.prediction.memory import TrackMemory

    grid = GridMap(np.zeros((60, 80), bool), resolution=0.1)
    p = SIPPParams(futures="predicted", prediction_horizon=4.0, pattern_horizon=10.0)
    memory = TrackMemory(TrackMemory.Params(replay_error=0.2, replay_growth=0.1))
    route = TimedRoute(p, grid, [], 0.2, 0.5, 60.0, memory)
    for k in range(80):  # the unit circle at 1 rad/s, 8 s: more than a lap
        t = 0.1 * k
        snap = ObstacleSnapshot(
            np.array([[3.0 + math.cos(t), 3.0 + math.sin(t)], [0.5 + 0.2 * t, 1.0]]),
            np.array([[-math.sin(t), math.cos(t)], [0.2, 0.0]]),
            np.array([0.5, 0.4]),
            t=t,
        )
        memory.observe(snap)
    mv = route._movers(snap.t, snap, 50.0)
    t = 0.25 * np.arange(41)  # to 10 s, with one knot 1 ms after 4 s
    np.testing.assert_allclose(mv.times, np.concatenate([t[:17], [4.001], t[17:], [10.001]]))
    looped = snap.t + mv.times[:-1]
    circle = np.column_stack([3.0 + np.cos(looped), 3.0 + np.sin(looped)])
    np.testing.assert_allclose(mv.positions[0, :-1], circle, atol=2e-3)
    np.testing.assert_allclose(mv.radii[0, :17], 0.5 + 0.2 + 0.1 * t[:17])
    # the straight mover: the route's growth (0.3 m/s up to the 0.6 m cap), gone after 4 s
    np.testing.assert_allclose(mv.radii[1, :17], 0.4 + np.minimum(0.3 * t[:17], 0.6))
    assert (mv.positions[1, 17:, 1] < 0.0).all() and (mv.positions[1, :17, 1] == 1.0).all()
