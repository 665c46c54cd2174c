"""Passage mode of the DWA (issue 23): braking samples, V_a on the run to the first contact,
the route's critics, and a generated passage world that stalled before and now gets through."""

from __future__ import annotations

import math

import numpy as np
import pytest

from usvplan import simulate
from usvplan.control.dwa._kernels.structs import SampleSet
from usvplan.control.dwa.controller import DWA, DWAParams
from usvplan.control.dwa.generator import TrajectoryGenerator, _horizon_binds, _with_braking
from usvplan.control.dwa.params import paper_critics, passage_critics
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams
from usvplan.worlds.clutter import CLUTTER_SETS, clutter_world

VEH = VehicleParams(robot_radius=0.2, v_max=0.5, a_v_max=0.5, omega_max=1.5, a_omega_max=6.0)


def channel(width: float, length: float = 4.0, res: float = 0.01) -> tuple[GridMap, float]:
    """A straight channel ``width`` [m] wide along x between two walls; its centre line y."""
    rows = round(width / res)
    occ = np.zeros((rows + 20, round(length / res)), dtype=bool)
    occ[:10], occ[10 + rows :] = True, True
    return GridMap(occ, resolution=res), 0.1 + width / 2


def test_braking_sample_runs_the_discrete_stopping_distance_then_rests():
    grid = GridMap(np.zeros((200, 400), dtype=bool), resolution=0.05)
    gen = TrajectoryGenerator(DWAParams(), VEH, grid, 0.1, (0.0, 0.0))
    base = SampleSet(np.array([0.5, 0.0, 0.0, 0.5]), np.zeros(4), np.zeros(4), 0.5)
    samples = _with_braking(base, VEH.a_v_max)
    assert samples.surge.tolist() == [0.5, 0.0, 0.0, 0.5, 0.5]
    assert samples.accel.tolist() == [0.0, 0.0, 0.0, 0.0, -0.5]
    ro = gen.roll(State(5.0, 5.0, 0.0, 0.5), samples, ObstacleSnapshot.empty(), np.array([50.0, 5]))
    xs = ro.result.xs[:, 4] - 5.0
    # 0.5, 0.45, ..., 0.05 m/s for one 0.1 s step each: 0.1 * 0.05 * 55 m, then at rest
    assert xs[-1] == pytest.approx(0.275, abs=1e-12)
    np.testing.assert_allclose(xs[11:], 0.275, atol=1e-12)
    np.testing.assert_allclose(np.diff(xs[:11]), 0.1 * (0.5 - 0.05 * np.arange(10)), atol=1e-12)
    assert ro.result.xs[-1, 3] - 5.0 == pytest.approx(1.5)  # the constant-speed twin runs on


def test_va_on_the_run_admits_speed_beside_a_close_wall():
    """In a channel 1 cm a side wider than the hull, the paper's V_a (the least gap) caps
    the speed at sqrt(2 * 0.01 * 0.5) = 0.1 m/s; counting the run ahead, it does not."""
    assert math.sqrt(2 * 0.01 * VEH.a_v_max) == pytest.approx(0.1)
    grid, y = channel(0.42)
    state = State(1.0, y, 0.0, 0.3)
    got = {}
    for how in ("gap", "stopping"):
        p = DWAParams(static_margin=0.005, va_distance=how)
        ro = TrajectoryGenerator(p, VEH, grid, 0.1, (0.0, 0.0)).generate(
            state, math.inf, ObstacleSnapshot.empty(), np.array([3.8, y])
        )
        straight = (ro.samples.yaw_rate == 0.0) & (ro.samples.accel == 0.0)
        assert ro.screening.feasible[straight & (ro.samples.surge == 0.35)].all()
        got[how] = ro.samples.surge[ro.screening.admissible]
    assert not got["gap"].size  # the window is 0.25-0.35 m/s, the cap 0.1 m/s
    assert got["stopping"].max() == pytest.approx(0.35)


def test_horizon_binds_only_without_movers_and_when_no_top_speed_sample_is_clear():
    grid, y = channel(0.42, length=1.0)  # the channel's end wall lies 0.3 m ahead
    grid = grid.with_occupancy(np.pad(grid.occupancy, ((0, 0), (0, 5)), constant_values=True))
    gen = TrajectoryGenerator(DWAParams(static_margin=0.005), VEH, grid, 0.1, (0.0, 0.0))
    goal = np.array([0.9, y])
    ro = gen.generate(State(0.7, y, 0.0, 0.2), math.inf, ObstacleSnapshot.empty(), goal)
    assert _horizon_binds(ro)
    mover = ObstacleSnapshot(np.array([[0.5, y]]), np.zeros((1, 2)), np.array([0.05]))
    ro = gen.generate(State(0.7, y, 0.0, 0.2), math.inf, mover, goal)
    assert not _horizon_binds(ro)
    open_water = GridMap(np.zeros((100, 100), dtype=bool), resolution=0.05)
    gen = TrajectoryGenerator(DWAParams(), VEH, open_water, 0.1, (0.0, 0.0))
    ro = gen.generate(State(1.0, 2.5, 0.0, 0.2), math.inf, ObstacleSnapshot.empty(), goal)
    assert not _horizon_binds(ro)


def test_relaxed_margin_switches_to_the_passage_set_unless_told_otherwise():
    grid, _ = channel(0.42)
    dwa = DWA(DWAParams(), VEH, grid, control_period=0.1)
    assert [c.name for c in dwa.critics] == [c["type"] for c in paper_critics(dwa.params)]
    dwa.relax_static_margin(0.01)
    assert [c.name for c in dwa.critics] == [c["type"] for c in passage_critics(dwa.params)]
    assert dwa.params.va_distance == "stopping" and not dwa.params.braking_samples
    assert dwa.generator.params.va_distance == "stopping" and dwa.static_margin == 0.01
    off = DWA(DWAParams(passage_mode=False), VEH, grid, control_period=0.1)
    off.relax_static_margin(0.01)
    assert [c.name for c in off.critics] == [c["type"] for c in paper_critics(off.params)]
    assert not off.params.braking_samples and off.params.va_distance == "gap"
    own = DWA(DWAParams(), VEH, grid, control_period=0.1, critics=["heading", "velocity"])
    own.relax_static_margin(0.01)
    assert [c.name for c in own.critics] == ["heading", "velocity"]  # the scenario's own list
    assert own.params.va_distance == "stopping"


def test_a_passage_world_that_stalled_now_gets_through_and_runs_repeat():
    """World 12 of seed 1 of the passages set: the DWA without passage mode stops in a bend
    of the passage (the look-ahead point pulled back to 0.1 m ahead, no sample under way
    clear over its horizon), is stuck, replans the same route and times out; with it, the
    vessel reaches the goal, as close to the map as its relaxed margin allows and no closer."""
    world = clutter_world(np.random.default_rng([1, 12]), CLUTTER_SETS["passages"])
    scenario = {**world.scenario, "map": world.grid}
    before = simulate({**scenario, "dwa": {"passage_mode": False}})
    assert before.outcome == "timeout"
    assert [e.kind for e in before.events].count("stuck") >= 1
    after = simulate(scenario)
    s = after.summary()
    assert after.outcome == "reached" and not s["collision"]
    relaxed = [e for e in after.events if e.kind == "margin_relaxed" and "dwa" in e.detail]
    assert len(relaxed) == 1 and "-> 0.01 m" in relaxed[0].detail
    assert s["min_dist_static_m"] >= 0.01 - 1e-3
    again = simulate(scenario)
    for column in ("x", "y", "psi", "u", "cmd_v", "cmd_omega"):
        np.testing.assert_array_equal(again.trace[column], after.trace[column])
