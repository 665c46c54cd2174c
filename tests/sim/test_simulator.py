"""Closed-loop runs: outcomes, safety, blocked cases, determinism, the paper case."""

from __future__ import annotations

import numpy as np
import pytest

from usvplan.errors import ScenarioError
from usvplan.sim.api import simulate
from usvplan.sim.simulator import FINAL_EVENTS

FAST = {
    "physics_dt": 0.1,
    "control_dt": 0.2,
    "time_limit": 80.0,
    "planner": "astar",
    "inflation_margin": 0.2,
    "vehicle": {"robot_radius": 0.25, "v_max": 1.0, "a_v_max": 0.5, "max_yaw_rate_deg": 45.0},
    "dwa": {
        "dt": 0.2,
        "predict_time": 4.0,
        "v_samples": 6,
        "omega_samples": 9,
        "stuck_time": 8.0,
        "sensing_range": 3.0,
        "safety_margin": 0.3,
    },
}


def final_events(result):
    return [e.kind for e in result.events if e.kind in FINAL_EVENTS]


def corridor(rows):
    return {"rows": rows, "resolution": 1.0}


def test_a_detour_away_from_the_goal_is_progress_not_stuck():
    # a wall between start and goal up to y = 12: the path climbs ~11 m away from the
    # goal's height before it turns; that takes longer than stuck_time at 1 m/s
    rows = ["." * 9] * 2 + ["....#...."] * 12
    sc = {**FAST, "map": corridor(rows), "start": [1.5, 0.5, 90], "goal": [7.5, 0.5]}
    sc["dwa"] = {**FAST["dwa"], "stuck_time": 5.0}
    res = simulate(sc)
    assert res.outcome == "reached"
    assert [e.kind for e in res.events] == ["reached"], res.events
    assert res.trace["y"].max() > 12.0  # it did go round the top of the wall


def test_open_water_reaches_goal_without_events():
    res = simulate(
        {**FAST, "map": corridor(["." * 12] * 5), "start": [0.5, 2.5, 0], "goal": [11.5, 2.5]}
    )
    assert res.outcome == "reached" and final_events(res) == ["reached"]
    assert res.trace["x"][-1] == pytest.approx(11.5, abs=0.31)
    assert np.all(res.trace["dist_static"] >= 0.1 - 1e-6)  # static_margin kept


@pytest.mark.parametrize("goal", [[13.5, 5.5], [13.5, 0.5]])
def test_goal_half_a_metre_from_the_map_edge_is_reached_promptly(goal):
    # The hull (0.25) plus static margin (0.1) fits 0.5 m from the edge. Rollouts
    # end at the goal (the run ends there) instead of running on into the edge, so
    # the approach is not slowed to a crawl: 13 m at 1 m/s (2 s to accelerate) take
    # about 16-18 s (before: 22-24 s, and timeouts in the Monte Carlo below).
    sc = {**FAST, "map": corridor(["." * 14] * 10), "start": [0.5, 5.5, 0], "goal": goal}
    res = simulate(sc)
    assert res.outcome == "reached"
    assert res.trace["t"][-1] < 19.0
    assert res.trace["dist_static"].min() >= 0.1 - 1e-3


def test_goal_too_close_to_the_map_is_an_error():
    sc = {**FAST, "map": corridor(["." * 14] * 10), "start": [0.5, 5.5, 0]}
    # 0.1 m from the edge + tolerance 0.1 < hull 0.25 + margin 0.1: unreachable
    with pytest.raises(ScenarioError, match=r"^goal: .*goal_tolerance"):
        simulate({**sc, "goal": [13.9, 5.5], "goal_tolerance": 0.1})
    # 0.1 + 0.3 >= 0.35: some point within the tolerance is drivable; it is reached
    assert simulate({**sc, "goal": [13.9, 5.5]}).outcome == "reached"


def test_rates_are_separate():
    res = simulate(
        {
            **FAST,
            "map": corridor(["." * 12] * 5),
            "start": [0.5, 2.5, 0],
            "goal": [11.5, 2.5],
            "physics_dt": 0.05,
            "control_dt": 0.25,
        }
    )
    t, cmd = res.trace["t"], res.trace["cmd_v"]
    changes = t[1:][np.diff(cmd) != 0]
    # a new command appears in the row after the control instant that computed it
    assert np.allclose(np.round((changes - 0.05) / 0.25), (changes - 0.05) / 0.25)
    assert np.allclose(np.diff(t), 0.05)


def test_start_next_to_the_shore_is_adjusted():
    rows = ["############", "............", "............", "............", "############"]
    res = simulate(
        {
            **FAST,
            "map": corridor(rows),
            "start": [0.5, 1.3, 0],
            "goal": [11.5, 2.5],
            "inflation_margin": 0.5,
        }
    )
    kinds = [e.kind for e in res.events]
    assert "start_adjusted" in kinds
    assert res.outcome == "reached"


def test_start_in_obstacle_is_an_error():
    with pytest.raises(ScenarioError, match=r"^start:"):
        simulate(
            {
                **FAST,
                "map": corridor(["#....", "....."]),
                "start": [0.5, 1.5, 0],
                "goal": [4.5, 0.5],
            }
        )


def test_no_path_is_an_outcome():
    rows = ["...#...", "...#...", "...#..."]
    res = simulate({**FAST, "map": corridor(rows), "start": [0.5, 1.5, 0], "goal": [6.5, 1.5]})
    assert res.outcome == "no_path" and final_events(res) == ["no_path"]
    # refused only after the margin was given up too: the wall leaves no passage at all
    assert res.events[-1].detail == (
        "no global path on the inflated map (astar: no_path from cell (0, 1) to cell (6, 1); "
        "inflation margin 0.2 m -> 0 m (hull only): astar: no_path from cell (0, 1) to cell "
        "(6, 1))"
    )


def test_safety_rules_are_relaxed_before_a_passage_is_refused():
    # the paper's rules refuse the one-cell gaps along the map's edge; the hull fits
    rows = ["..........", "....#.....", "....#.....", ".........."]
    sc = {**FAST, "map": corridor(rows), "start": [0.5, 0.5, 0], "goal": [9.5, 3.5]}
    assert [e.kind for e in simulate(sc).events] == ["reached"]  # astar: along the edge
    res = simulate({**sc, "planner": "improved_astar"})
    assert res.outcome == "reached"
    assert [(e.t, e.kind, e.detail) for e in res.events[:1]] == [
        (
            0.0,
            "margin_relaxed",
            "safety rules (a)-(c) relaxed "
            "(improved_astar: start and goal are not connected under rules (a)-(c))",
        )
    ]


def test_a_passage_only_the_hull_fits_is_driven_with_a_relaxed_margin():
    # a 1 m gap in a wall for a hull of radius 0.25 m: closed on the map inflated by
    # hull + margin (0.55 m > the gap's half-width 0.5 m), open for the hull alone; the
    # hull leaves 0.25 m of the half-width, less than twice the DWA's 0.3 m margin, so
    # the DWA keeps half of it
    rows = ["....#....", "....#....", ".........", "....#....", "....#...."]
    sc = {**FAST, "map": corridor(rows), "start": [0.5, 2.5, 0], "goal": [8.5, 2.5]}
    res = simulate({**sc, "inflation_margin": 0.3, "dwa": {**FAST["dwa"], "static_margin": 0.3}})
    kinds = [e.kind for e in res.events]
    assert kinds == ["margin_relaxed", "margin_relaxed", "reached"]
    assert res.events[0].detail.startswith("inflation margin 0.3 m -> 0 m (hull only)")
    assert res.events[1].detail.startswith("dwa.static_margin 0.3 m -> 0.125 m")
    assert res.summary()["min_dist_static_m"] >= 0.125 - 1e-3


def test_parked_obstacle_in_a_dead_end_channel_stops_and_gives_up():
    rows = ["#" * 16, "." * 16, "." * 16, "." * 16, "#" * 16]
    sc = {
        **FAST,
        "map": corridor(rows),
        "start": [0.5, 2.5, 0],
        "goal": [15.5, 2.5],
        "max_replans": 2,
        "obstacles": [{"radius": 1.5, "waypoints": [[8.0, 2.5]], "speed": 1.0}],
    }
    res = simulate(sc)
    kinds = [e.kind for e in res.events]
    assert res.outcome == "gave_up"
    assert "stuck" in kinds and ("replan_failed" in kinds or "replanned" in kinds)
    assert "collision" not in kinds
    assert res.trace["t"][-1] < sc["time_limit"]  # ended, no endless loop
    assert res.summary()["min_dist_moving_m"] >= 0.0


def test_parked_obstacle_in_open_water_is_passed():
    sc = {
        **FAST,
        "map": corridor(["." * 20] * 9),
        "start": [0.5, 4.5, 0],
        "goal": [19.5, 4.5],
        "obstacles": [{"radius": 1.0, "waypoints": [[10.0, 4.5]], "speed": 1.0}],
    }
    res = simulate(sc)
    assert res.outcome == "reached"
    assert "collision" not in [e.kind for e in res.events]
    # the safety margin, up to the acceleration ramp inside one control period
    assert res.summary()["min_dist_moving_m"] >= 0.3 - 1e-3


def test_usv_at_rest_gets_out_of_a_closing_discs_way():
    # a disc 2.5 m ahead closes head-on at 0.8 m/s on a USV starting from rest:
    # braking would wait for the hit; evading must avoid it
    sc = {
        **FAST,
        "map": corridor(["." * 20] * 20),
        "start": [10.0, 10.0, 0],
        "goal": [19.0, 10.0],
        "obstacles": [{"radius": 0.5, "velocity": [-0.8, 0.0], "start": [13.0, 10.0]}],
    }
    res = simulate(sc)
    kinds = [e.kind for e in res.events]
    assert kinds[0] == "evading" and "collision" not in kinds
    assert res.outcome == "reached"
    assert res.summary()["min_dist_moving_m"] > 0.1


def test_same_seed_same_trace_with_noise():
    sc = {
        **FAST,
        "map": corridor(["." * 14] * 7),
        "start": [0.5, 3.5, 0],
        "goal": [13.5, 3.5],
        "sensing_noise": 0.05,
        "obstacles": [{"radius": 0.5, "velocity": [0.0, 0.5], "start": [7.0, 0.0]}],
    }
    a, b = simulate(sc, seed=3), simulate(sc, seed=3)
    for col in a.trace:
        assert np.array_equal(a.trace[col], b.trace[col]), col
    c = simulate(sc, seed=4)
    assert not all(np.array_equal(a.trace[k], c.trace[k]) for k in a.trace)


def _random_scenario(seed: int) -> dict:
    rng = np.random.default_rng(seed)
    w, h = 14, 10
    occ = np.zeros((h, w), dtype=bool)
    for _ in range(rng.integers(2, 6)):
        x0, y0 = rng.integers(2, w - 3), rng.integers(0, h - 1)
        occ[y0 : y0 + rng.integers(1, 4), x0 : x0 + rng.integers(1, 3)] = True
    occ[:, :2] = False
    occ[:, -2:] = False
    sy, gy = int(rng.integers(1, h - 1)), int(rng.integers(1, h - 1))
    rows = ["".join("#" if c else "." for c in row) for row in occ[::-1]]
    obstacles = []
    for _ in range(rng.integers(1, 6)):
        # aimed to cross the straight start-goal line about when the USV gets there
        f = rng.uniform(0.25, 0.75)
        cross = np.array([0.5 + f * (w - 1), sy + 0.5 + f * (gy - sy)])
        speed = rng.uniform(0.2, 0.6)
        ang = rng.uniform(0, 2 * np.pi)
        vel = speed * np.array([np.cos(ang), np.sin(ang)])
        t_cross = f * (w - 1) / 0.9
        obstacles.append(
            {
                "radius": float(rng.uniform(0.2, 0.6)),
                "velocity": vel.tolist(),
                "start": (cross - vel * t_cross).tolist(),
            }
        )
    return {
        **FAST,
        "map": corridor(rows),
        "start": [0.5, sy + 0.5, float(rng.uniform(-90, 90))],
        "goal": [w - 0.5, gy + 0.5],
        "obstacles": obstacles,
        "time_limit": 60.0,
        "max_replans": 2,
        "seed": seed,
    }


def test_monte_carlo_no_static_collision_and_clear_endings():
    outcomes, moving_hits = [], []
    margin = FAST["dwa"].get("static_margin", 0.1)  # DWAParams' default
    for seed in range(220):
        res = simulate(_random_scenario(seed))
        finals = final_events(res)
        assert len(finals) == 1, (seed, finals)
        assert finals[-1] == res.events[-1].kind == res.outcome
        # the hull keeps the static margin from the map at every physics step (the
        # rollouts check a chord-enlarged threshold; 1 mm for the control period's ramp)
        assert res.trace["dist_static"].min() >= margin - 1e-3, seed
        assert not any(e.kind == "collision" and "map" in e.detail for e in res.events), seed
        if res.outcome == "collision":
            moving_hits.append(seed)
        outcomes.append(res.outcome)
    # The discs (0.2-0.6 m/s) are slower than the USV (1 m/s) and aimed at its route:
    # none may hit it (samples whose end leaves the USV in a disc's way are avoided,
    # V_a counts the map only). All 220 reach the goal; 204 did before the look-ahead
    # point was kept in sight of the USV (the rest timed out or gave up in pockets).
    assert moving_hits == []
    assert outcomes.count("reached") >= 0.98 * len(outcomes), outcomes


# Seeds of the 1000-seed Monte Carlo (benchmarks/monte_carlo.py) the escape manoeuvres
# fixed: 227 and 741 ran along the southern map edge into converging discs, slowed down
# with every sample trapped (no sample can turn round within the 4 s horizon from a
# straight run) and were hit standing still; with ``escape_manoeuvres`` the USV turns
# hard out of the discs' way (an ``evading`` episode). 455 stopped beside a block's
# corner, the samples from rest (one yaw rate each) all grazing it, and gave up; at rest
# for 2 s it now swings clear with a manoeuvre.
@pytest.mark.parametrize("seed", [227, 455, 741])
def test_monte_carlo_seeds_fixed_by_the_escape_manoeuvres(seed):
    res = simulate(_random_scenario(seed))
    assert res.outcome == "reached", (seed, [(e.t, str(e.kind)) for e in res.events])
    assert not any(e.kind == "collision" for e in res.events)
    assert res.trace["dist_moving"].min() > 0.0
    assert res.trace["dist_static"].min() >= FAST["dwa"].get("static_margin", 0.1) - 1e-3
    if seed != 455:
        assert any(e.kind == "evading" for e in res.events)


@pytest.mark.parametrize(
    ("seed", "outcome"), [(227, "collision"), (455, "gave_up"), (741, "collision")]
)
def test_without_escape_manoeuvres_the_monte_carlo_seeds_fail(seed, outcome):
    sc = _random_scenario(seed)
    sc["dwa"] = {**sc["dwa"], "escape_manoeuvres": False}
    assert simulate(sc).outcome == outcome


def test_paper_scenario_reaches_goal_safely():
    from usvplan.experiments._paths import scenario_path

    res = simulate(scenario_path("paper_dynamic.yaml"))
    s = res.summary()
    assert res.outcome == "reached" and not s["collision"]
    assert s["min_dist_moving_m"] >= res.scenario.dwa.safety_margin - 1e-3
    assert s["min_dist_static_m"] >= res.scenario.dwa.static_margin - 1e-3
    assert s["min_dist_moving_m"] < 1.5  # the obstacle really crosses the route
    assert any(e.kind == "reached" for e in res.events)


def test_cross_current_is_compensated():
    sc = {
        **FAST,
        "map": corridor(["." * 20] * 8),
        "start": [0.5, 4.0, 0],
        "goal": [19.5, 4.0],
        "current": [0.0, 0.15],
    }
    res = simulate(sc)
    assert res.outcome == "reached"
    assert np.max(np.abs(res.trace["v"])) == pytest.approx(0.15)  # sway from the current
    assert np.all(res.trace["dist_static"] >= 0.1 - 1e-3)
