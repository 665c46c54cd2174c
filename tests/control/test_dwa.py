"""DWA: never a colliding sample, braking when all are blocked, trigger, goal."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from usvplan.control.dwa._kernels.structs import ObstacleArrays, SampleSet
from usvplan.control.dwa.controller import DWA, DWAParams
from usvplan.control.dwa.recovery.fallbacks import escape_at_end
from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams, step

VEH = VehicleParams(robot_radius=0.3, v_max=1.0, omega_max=0.8, a_v_max=0.5, a_omega_max=2.0)
PARAMS = DWAParams(dt=0.1, predict_time=2.0, v_samples=8, omega_samples=9)


def fine_min_gaps(
    grid, state, v, w, snap, horizon, acc=0.0, v_top=0.0, sub=20, dt=0.1, goal=None, need=0.0
):
    """Independent check: pose on a 20x finer time grid, exact distances from GridMap.

    The speed is ``v``, growing by ``acc`` [m/s^2] up to ``v_top`` once per ``dt``
    (as the rollout of an accelerating sample). With ``goal``, the run ends at the first
    rollout step inside the goal disc when braking from there fits in the map's gap
    beyond ``need``: the map gap of that end is the gap there less the braking distance
    (distances are 1-Lipschitz along the straight brake).
    """
    n = round(horizon / dt) * sub
    s = State(state.x, state.y, state.psi)
    static, moving = math.inf, math.inf
    for k in range(1, n + 1):
        speed = min(v_top, v + acc * dt * ((k - 1) // sub)) if acc > 0 else v
        s = step(s, speed, w, dt / sub)
        t = k * dt / sub
        gap = float(grid.clearance([s.x, s.y]))
        if (
            goal is not None
            and k % sub == 0
            and math.dist((s.x, s.y), goal) <= PARAMS.goal_tolerance
        ):
            brake = speed * speed / (2.0 * VEH.a_v_max)
            if gap - need >= brake:
                return min(static, gap - brake), moving
        static = min(static, gap)
        if len(snap):
            pos = snap.positions + t * snap.velocities
            d = np.hypot(pos[:, 0] - s.x, pos[:, 1] - s.y) - snap.radii
            moving = min(moving, float(d.min()))
    return static, moving


def random_scene(seed):
    rng = np.random.default_rng(seed)
    occ = rng.random((14, 14)) < 0.12
    grid = GridMap(occ, resolution=0.5)
    free = np.argwhere(grid.clearance_field > 0.9)
    if len(free) == 0:
        return None
    cy, cx = free[rng.integers(len(free))]
    x, y = grid.cell_to_world([cx, cy])
    m = int(rng.integers(0, 6))
    ang = rng.uniform(0, 2 * math.pi, m)
    dist = rng.uniform(1.3, 3.0, m)
    pos = np.column_stack([x + dist * np.cos(ang), y + dist * np.sin(ang)])
    vel = rng.normal(0, 0.5, (m, 2))
    snap = ObstacleSnapshot(pos, vel, rng.uniform(0.1, 0.5, m))
    state = State(x, y, rng.uniform(-math.pi, math.pi), rng.uniform(0, 1.0), 0.0, 0.0)
    goal = grid.cell_to_world(np.argwhere(~occ)[rng.integers((~occ).sum())][::-1])
    return grid, state, snap, goal


@given(seed=st.integers(0, 10_000))
@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_never_chooses_a_colliding_sample(seed):
    scene = random_scene(seed)
    assume(scene is not None)
    grid, state, snap, goal = scene
    static0 = float(grid.clearance([state.x, state.y]))
    d0 = np.hypot(snap.positions[:, 0] - state.x, snap.positions[:, 1] - state.y) - snap.radii
    dwa = DWA(PARAMS, VEH, grid, control_period=0.1)
    dwa.reset(np.array([[state.x, state.y], goal]))
    cmd = dwa.compute(state, snap)
    if cmd.status == "braking":
        assert cmd.surge == VEH.v_min
        return
    if cmd.status == "goal":
        return
    need_static = min(VEH.robot_radius + PARAMS.static_margin, static0)
    if "manoeuvre" in cmd.info:
        # an escape manoeuvre (samples trapped, none collision-free, or stalled): its own
        # setpoints keep the margins over two horizons (exact geometry on its path)
        assert cmd.status in ("evading", "ok")
        path, h = cmd.info["manoeuvre"].path, cmd.info["manoeuvre"].substep
        assert grid.clearance(path).min() >= need_static - 1e-9
        t = h * np.arange(1, len(path) + 1)[:, None]
        for j in range(len(snap)):
            at = snap.positions[j] + t * snap.velocities[j]
            gap = np.hypot(*(path - at).T) - snap.radii[j]
            assert gap.min() >= min(VEH.robot_radius + PARAMS.safety_margin, d0[j]) - 1e-9
        return
    static, moving = fine_min_gaps(
        grid,
        state,
        cmd.surge,
        cmd.omega,
        snap,
        PARAMS.predict_time,
        cmd.info["acc"],
        cmd.info["v_top"],
        goal=goal,
        need=VEH.robot_radius + PARAMS.static_margin,
    )
    assert static >= need_static - 1e-9
    if cmd.status == "evading":
        # nothing is collision-free: it keeps at least as far from the discs as the
        # hardest straight brake (up to one step of relative motion, the coarser grid)
        assert cmd.info["n_feasible"] == 0
        v_brake = max(VEH.v_min, state.u - VEH.a_v_max * 0.1)
        b_static, b_moving = fine_min_gaps(grid, state, v_brake, 0.0, snap, PARAMS.predict_time)
        if b_static >= need_static:
            step_len = (VEH.v_max + np.hypot(*snap.velocities.T).max()) * PARAMS.dt
            assert moving >= b_moving - step_len
        return
    if len(snap):
        need = np.minimum(VEH.robot_radius + PARAMS.safety_margin, d0).min()
        assert moving >= need - 1e-9


def test_brakes_when_every_sample_collides():
    occ = np.zeros((10, 20), dtype=bool)
    occ[:, 12:] = True  # a wall at x = 12 m
    grid = GridMap(occ)
    veh = VehicleParams(robot_radius=0.3, v_max=1.0, omega_max=0.2, a_v_max=0.1, a_omega_max=1.0)
    dwa = DWA(DWAParams(dt=0.1, predict_time=3.0), veh, grid, control_period=0.1)
    dwa.reset(np.array([[10.0, 5.0], [11.5, 5.0]]))
    cmd = dwa.compute(State(10.5, 5.0, 0.0, 1.0), ObstacleSnapshot.empty())
    assert cmd.status == "braking"
    assert cmd.info["n_feasible"] == 0
    assert cmd.surge == 0.0
    # every hardest-brake sample hits the wall at the same step: no turn while moving
    assert cmd.omega == 0.0


def test_evades_a_disc_closing_on_a_stopped_usv():
    """At rest, a disc closes head-on: every sample touches its safety zone, yet the
    DWA must not stand still; it takes the sample whose trajectory keeps farthest
    from the disc (checked independently on a 20x finer time grid)."""
    grid = GridMap(np.zeros((20, 20), dtype=bool))
    veh = VehicleParams(robot_radius=0.25, v_max=1.0, omega_max=math.radians(45), a_v_max=0.5)
    p = DWAParams(dt=0.2, predict_time=4.0)
    dwa = DWA(p, veh, grid, control_period=0.2)
    dwa.reset(np.array([[10.0, 10.0], [19.0, 10.0]]))
    snap = ObstacleSnapshot(np.array([[13.0, 10.0]]), np.array([[-0.8, 0.0]]), np.array([0.5]))
    state = State(10.0, 10.0, 0.0)
    cmd = dwa.compute(state, snap)
    assert cmd.info["n_feasible"] == 0
    assert cmd.status == "evading" and cmd.surge > 0.0
    args = (cmd.info["acc"], cmd.info["v_top"])
    _, chosen = fine_min_gaps(grid, state, cmd.surge, cmd.omega, snap, 4.0, *args, dt=0.2)
    _, standing = fine_min_gaps(grid, state, 0.0, 0.0, snap, 4.0, dt=0.2)
    assert standing < 0.0  # standing still, the disc runs the USV over
    assert chosen > standing + 0.25  # no sample escapes within 4 s; this one gets furthest


def test_turns_in_place_toward_path_once_stopped_and_blocked():
    occ = np.zeros((10, 20), dtype=bool)
    occ[:, 12:] = True
    grid = GridMap(occ)
    veh = VehicleParams(robot_radius=0.3, v_max=1.0, omega_max=0.2, a_v_max=0.1, a_omega_max=1.0)
    p = DWAParams(dt=0.1, predict_time=3.0, static_margin=0.5)
    dwa = DWA(p, veh, grid, control_period=0.1)
    dwa.reset(np.array([[11.5, 5.0], [11.5, 9.0]]))  # path goes north
    # at rest, 0.7 m from the wall: the V_a limit v <= sqrt(2 * 0 * a) admits nothing
    cmd = dwa.compute(State(11.3, 5.0, 0.0), ObstacleSnapshot.empty())
    assert cmd.status in {"braking", "ok"}
    if cmd.status == "braking":
        assert cmd.surge == 0.0 and cmd.omega > 0.0  # turn left, toward the path


def test_avoids_wall_when_possible_and_follows_free_path():
    grid = GridMap(np.zeros((10, 10), dtype=bool))
    dwa = DWA(DWAParams(), VehicleParams(v_max=1.0), grid, control_period=0.5)
    dwa.reset(np.array([[1.0, 5.0], [9.0, 5.0]]))
    cmd = dwa.compute(State(1.0, 5.0, 0.0, 0.5), ObstacleSnapshot.empty())
    assert cmd.status == "ok" and cmd.omega == 0.0 and cmd.surge == pytest.approx(0.75)


def _drivable(grid, a, b, need):
    """Independent check: points every 1 cm of the segment keep ``need`` from the map."""
    n = max(2, int(math.dist(a, b) / 0.01))
    pts = np.linspace(a, b, n)
    return bool(grid.clearance(pts).min() >= need - 1e-9)


def test_lookahead_is_pulled_back_round_a_wall():
    # a wall from the bottom up to y = 6 at x = 4-5; the path goes up, over it and down
    occ = np.zeros((10, 10), dtype=bool)
    occ[:6, 4] = True
    grid = GridMap(occ)
    path = np.array([[1.5, 1.5], [1.5, 7.5], [7.5, 7.5], [7.5, 1.5]])
    veh = VehicleParams(robot_radius=0.3, v_max=1.0)
    far = DWA(DWAParams(lookahead=10.0, lookahead_visible=False), veh, grid)
    far.reset(path)
    blind = far.lookahead_point(1.5, 5.0)
    assert not _drivable(grid, (1.5, 5.0), blind, 0.01)  # across the wall
    params = DWAParams(lookahead=10.0)
    dwa = DWA(params, veh, grid)
    dwa.reset(path)
    target = dwa.lookahead_point(1.5, 5.0)
    need = veh.robot_radius + params.static_margin  # what the rollouts keep from the map
    assert _drivable(grid, (1.5, 5.0), target, need)
    j, last = dwa.tracker.target_index, far.tracker.target_index
    # the farthest such point: back from the blind target a cell (4 points) at a time,
    # then point by point; none of the points skipped is drivable
    skipped = [*range(last, j, -4), *range(j + 1, min(j + 4, last + 1))]
    assert skipped and not any(_drivable(grid, (1.5, 5.0), dwa.path[k], need) for k in skipped)
    assert (
        dwa.tracker.arc[j] - dwa.tracker.arc[dwa.tracker.index] > 2.0
    )  # still well ahead along the path


def test_lookahead_may_end_at_a_goal_closer_to_the_shore_than_the_hull():
    grid = GridMap(np.zeros((4, 10), dtype=bool))
    dwa = DWA(DWAParams(), VehicleParams(robot_radius=0.3, v_max=1.0), grid)
    dwa.reset(np.array([[1.0, 2.0], [9.9, 2.0]]))  # goal 0.1 m from the map edge
    assert dwa.lookahead_point(6.0, 2.0).tolist() == [9.9, 2.0]


def test_trigger_by_range_and_by_prediction():
    grid = GridMap(np.zeros((40, 40), dtype=bool))
    p = DWAParams(sensing_range=2.0, predict_time=3.0)
    dwa = DWA(p, VehicleParams(v_max=1.0), grid, control_period=0.1)
    dwa.reset(np.array([[5.0, 20.0], [35.0, 20.0]]))
    state = State(5.0, 20.0, 0.0, 1.0)
    far = ObstacleSnapshot(np.array([[12.0, 20.0]]), np.zeros((1, 2)), np.array([0.5]))
    assert dwa.compute(state, far).info["triggered"].tolist() == []
    near = ObstacleSnapshot(np.array([[7.0, 20.0]]), np.zeros((1, 2)), np.array([0.5]))
    assert dwa.compute(state, near).info["triggered"].tolist() == [0]
    # far away but closing head-on at 2 m/s: inside the safety distance within 3 s
    closing = ObstacleSnapshot(np.array([[12.0, 20.0]]), np.array([[-2.0, 0.0]]), np.array([0.5]))
    assert dwa.compute(state, closing).info["triggered"].tolist() == [0]


def test_goal_status_inside_tolerance():
    grid = GridMap(np.zeros((10, 10), dtype=bool))
    dwa = DWA(DWAParams(goal_tolerance=0.5), VehicleParams(), grid)
    dwa.reset(np.array([[1.0, 1.0], [5.0, 5.0]]))
    assert dwa.compute(State(4.7, 5.1, 0.0), ObstacleSnapshot.empty()).status == "goal"


def test_params_predict_time_multiple_of_dt():
    with pytest.raises(ParameterError, match="predict_time"):
        DWAParams(dt=0.3, predict_time=1.0)


def test_escape_margin_matches_a_brute_force_closest_approach():
    """The end-state margin (hold course or stop, one more horizon) equals the
    closest approach found by dense sampling of the same linear motions."""
    rng = np.random.default_rng(7)
    grid = GridMap(np.zeros((40, 40), dtype=bool))
    veh = VehicleParams(robot_radius=0.25, v_max=1.0, a_v_max=0.5)
    p = DWAParams(dt=0.2, predict_time=2.0, safety_margin=0.3)
    # the current (0.05, -0.02) m/s drifts the stopped USV (setup.drift_* below)
    n, m = 60, 3
    vs, accs = rng.uniform(0, 1, n), np.zeros(n)
    ends = np.column_stack([rng.uniform(15, 25, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    snap = ObstacleSnapshot(
        rng.uniform(15, 25, (m, 2)), rng.normal(0, 0.6, (m, 2)), rng.uniform(0.2, 0.6, m)
    )
    wanted = np.ones(n, dtype=bool)
    wanted[::7] = False
    m_arr = np.zeros(m)
    ro = SimpleNamespace(  # what the trajectory generator hands on
        samples=SampleSet(vs, np.zeros(n), accs, 1.0),
        result=SimpleNamespace(end_pose=ends, triggered=np.ones(m, dtype=bool)),
        obstacles=ObstacleArrays(
            snap.positions, snap.velocities, snap.radii, m_arr, m_arr, m_arr, m_arr,
            np.ones(m, bool), np.ones(m, bool), 0.0, snap.predict(p.predict_time, p.dt), 0.0,
        ),
        setup=SimpleNamespace(drift_x=0.05, drift_y=-0.02),
        view=grid.kernel_view,
    )  # fmt: skip
    margin = escape_at_end(ro, wanted, veh, p.safety_margin, p.static_margin, p.predict_time)
    assert np.all(margin[~wanted] == -np.inf)
    s = np.linspace(0.0, 2.0, 4001)[:, None, None]
    obs = snap.positions + (2.0 + s) * snap.velocities  # from the end of the horizon on
    for i in range(n):
        best = -np.inf
        for speed in (0.0, vs[i]):
            u = np.array([0.05, -0.02]) + speed * np.array([np.cos(ends[i, 2]), np.sin(ends[i, 2])])
            own = ends[i, :2] + s * u
            d = np.hypot(*np.moveaxis(own - obs, -1, 0)) - snap.radii
            best = max(best, d.min() - 0.55)
            if speed == 0.0 and best >= 0.0:
                best = 0.0  # a way out by stopping: only the sign is returned
                break
        if wanted[i]:
            assert margin[i] == pytest.approx(best, abs=2e-3)


def test_does_not_stop_in_a_discs_way_just_beyond_the_horizon():
    """A disc comes head-on along the path and the goal is behind it: braking to a
    stop is collision-free within the 2 s horizon, but leaves the USV in the disc's
    way. The DWA takes a sample from whose end it can still get out of the way."""
    grid = GridMap(np.zeros((20, 30), dtype=bool))
    veh = VehicleParams(
        robot_radius=0.25, v_max=1.0, omega_max=math.radians(45), a_v_max=0.5, a_omega_max=4.0
    )
    p = DWAParams(dt=0.2, predict_time=2.0, safety_margin=0.3, sensing_range=5.0)
    dwa = DWA(p, veh, grid, control_period=0.2)
    dwa.reset(np.array([[5.0, 10.0], [25.0, 10.0]]))
    snap = ObstacleSnapshot(np.array([[8.0, 10.0]]), np.array([[-0.5, 0.0]]), np.array([0.5]))
    state = State(5.0, 10.0, 0.0, 0.3)
    cmd = dwa.compute(state, snap)
    assert cmd.status == "ok" and cmd.info["trapped"] > 0
    assert cmd.omega != 0.0  # it turns out of the disc's lane
    _, moving = fine_min_gaps(grid, state, cmd.surge, cmd.omega, snap, 2.0, dt=0.2)
    assert moving >= 0.55 - 1e-6
    # independent check: from the chosen sample's end (fine steps), stopping or
    # holding course for 2 s more keeps the 0.55 m hull + safety distance
    end = State(state.x, state.y, state.psi)
    for _ in range(400):
        end = step(end, cmd.surge, cmd.omega, 0.005)
    s = np.linspace(0.0, 2.0, 2001)[:, None]
    disc = snap.positions[0] + (2.0 + s) * snap.velocities[0]
    ways_out = []
    for speed in (0.0, cmd.surge):
        own = np.array([end.x, end.y]) + s * speed * np.array([np.cos(end.psi), np.sin(end.psi)])
        ways_out.append(np.hypot(*(own - disc).T).min() - 0.5 >= 0.55 - 1e-3)
    assert any(ways_out)
