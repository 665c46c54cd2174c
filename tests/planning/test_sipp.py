"""SIPP: the timed path never meets a disc (exact rational geometry), waits, budgets."""

from __future__ import annotations

import bisect
import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from usvplan.errors import ParameterError, StartOccupied
from usvplan.experiments.oracle import oracle  # above sim and planning: it reads a scenario
from usvplan.maps.grid import GridMap
from usvplan.planning import PLANNERS, Budget, PlanStatus, _sipp, sipp
from usvplan.planning.sipp import (
    Movers,
    SIPPParams,
    _check_movers,
    movers_from_obstacles,
    plan_timed,
)
from usvplan.sim.obstacles import MovingObstacle


def _pieces(times, t0, t1):
    """Breakpoints of [t0, t1] at the knot times inside it (all Fractions)."""
    inner = times[bisect.bisect_right(times, t0) : bisect.bisect_left(times, t1)]
    return [t0, *inner, t1]


def _mover_at(times, pos, t):
    """Exact position of a piecewise-linear track (still before/after), Fractions."""
    if t <= times[0]:
        return pos[0]
    if t >= times[-1]:
        return pos[-1]
    k = bisect.bisect_right(times, t) - 1
    if times[k] == t:
        return pos[k]
    u = (t - times[k]) / (times[k + 1] - times[k])
    return tuple(pos[k][j] + u * (pos[k + 1][j] - pos[k][j]) for j in range(len(pos[k])))


def _reach_of(movers: Movers, m: int) -> list[Fraction]:
    """Exact reach (radius + hull) of mover m at its knots, (M,) or (M, K) radii."""
    radii = np.asarray(movers.radii, dtype=float)
    row = radii[m] if radii.ndim == 2 else np.full(len(movers.times), radii[m])
    hull = Fraction(float(movers.hull_radius))
    return [Fraction(float(r)) + hull for r in row]


def least_margin(path, times, movers: Movers, m: int) -> Fraction:
    """Exact least ``|gap|^2 - reach^2`` between the timed path and mover m's disc, whose
    centre and reach are linear between the knots (Fractions): below 0 means a contact."""
    kt = [Fraction(float(t)) for t in movers.times]
    kp = [tuple(Fraction(float(v)) for v in p) for p in movers.positions[m]]
    kr = [(r,) for r in _reach_of(movers, m)]
    best = None
    for i in range(len(times) - 1):
        t0, t1 = Fraction(float(times[i])), Fraction(float(times[i + 1]))
        a = tuple(Fraction(float(v)) for v in path[i])
        b = tuple(Fraction(float(v)) for v in path[i + 1])
        for u0, u1 in itertools.pairwise(_pieces(kt, t0, t1)):
            if u1 == u0:
                continue

            def vessel(t, a=a, b=b, t0=t0, t1=t1):
                return tuple(a[j] + (t - t0) / (t1 - t0) * (b[j] - a[j]) for j in range(2))

            d0 = [vessel(u0)[j] - _mover_at(kt, kp, u0)[j] for j in range(2)]
            d1 = [vessel(u1)[j] - _mover_at(kt, kp, u1)[j] for j in range(2)]
            r0, r1 = _mover_at(kt, kr, u0)[0], _mover_at(kt, kr, u1)[0]
            span = u1 - u0
            w = [(d1[j] - d0[j]) / span for j in range(2)]
            q = (r1 - r0) / span
            # h(s) = |d0 + s w|^2 - (r0 + s q)^2 on [0, span]: least at an end or the vertex
            qa = w[0] ** 2 + w[1] ** 2 - q**2
            qb = 2 * (d0[0] * w[0] + d0[1] * w[1] - r0 * q)
            qc = d0[0] ** 2 + d0[1] ** 2 - r0**2
            cands = [Fraction(0), span]
            if qa > 0:
                cands.append(min(max(-qb / (2 * qa), Fraction(0)), span))
            low = min(qa * s * s + qb * s + qc for s in cands)
            best = low if best is None else min(best, low)
    return best


def check_timed_path(grid: GridMap, plan, movers: Movers, speed: float, start, goal):
    """Speeds, moves on the grid (no corner cutting) and exact gaps to every disc."""
    assert plan.found
    assert plan.times[0] == 0.0 and np.all(np.diff(plan.times) >= 0.0)
    assert tuple(plan.cells[0]) == tuple(start) and tuple(plan.cells[-1]) == tuple(goal)
    np.testing.assert_array_equal(plan.path, grid.cell_to_world(plan.cells))
    occ = grid.occupancy
    for (a, b), (ta, tb) in zip(
        itertools.pairwise(plan.cells), itertools.pairwise(plan.times), strict=True
    ):
        dx, dy = int(b[0] - a[0]), int(b[1] - a[1])
        assert max(abs(dx), abs(dy)) <= 1
        assert not occ[b[1], b[0]]
        if dx and dy:
            assert not occ[a[1], a[0] + dx] and not occ[a[1] + dy, a[0]]
        length = math.hypot(dx, dy) * grid.resolution
        assert length <= speed * (tb - ta) * (1 + 1e-12) + 1e-12
    for m in range(len(movers.radii)):
        assert least_margin(plan.path, plan.times, movers, m) >= 0


def random_world(seed: int, n_movers: int, size: int = 14, growing: bool = False):
    rng = np.random.default_rng(seed)
    occ = rng.random((size, size)) < 0.15
    grid = GridMap(occ, resolution=0.5, origin=(-1.0, 2.0))
    free = np.argwhere(~occ)
    (sy, sx), (gy, gx) = free[rng.choice(len(free), 2, replace=False)]
    k = int(rng.integers(2, 12))
    times = np.sort(rng.choice(np.arange(0, 200), size=k, replace=False)) * 0.1
    lo = np.array(grid.origin)
    hi = lo + np.array(grid.shape[::-1]) * grid.resolution
    pos = rng.uniform(lo, hi, size=(n_movers, k, 2))
    radii = rng.uniform(0.1, 0.8, size=n_movers)
    if growing:  # a prediction's disc: grows at up to 2 m/s from 0.1-0.8 m, capped
        rate = rng.uniform(0.0, 2.0, size=(n_movers, 1))
        cap = radii[:, None] + rng.uniform(0.0, 1.5, size=(n_movers, 1))
        radii = np.minimum(radii[:, None] + rate * (times - times[0]), cap)
    movers = Movers(times, pos, radii, float(rng.uniform(0.0, 0.3)))
    return grid, (int(sx), int(sy)), (int(gx), int(gy)), movers


@given(seed=st.integers(0, 2**31), n_movers=st.integers(0, 6), speed=st.floats(0.3, 3.0))
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_timed_path_never_meets_a_disc(seed, n_movers, speed):
    grid, start, goal, movers = random_world(seed, n_movers)
    params = SIPPParams(speed=speed, horizon=200.0)
    try:
        plan = plan_timed(grid, start, goal, movers, params)
    except StartOccupied:
        return
    if plan.found:
        check_timed_path(grid, plan, movers, speed, start, goal)
        static = plan_timed(grid, start, goal, params=params)  # no movers: the lower bound
        assert plan.times[-1] >= static.times[-1] - 1e-9
    else:
        assert plan.status is PlanStatus.NO_PATH and plan.reason


@given(seed=st.integers(0, 2**31), n_movers=st.integers(1, 5), speed=st.floats(0.3, 3.0))
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@example(seed=234, n_movers=3, speed=1.0)
def test_timed_path_never_meets_a_growing_disc(seed, n_movers, speed):
    grid, start, goal, movers = random_world(seed, n_movers, growing=True)
    params = SIPPParams(speed=speed, horizon=200.0)
    try:
        plan = plan_timed(grid, start, goal, movers, params)
    except StartOccupied:
        return
    if plan.found:
        check_timed_path(grid, plan, movers, speed, start, goal)
    else:
        assert plan.status is PlanStatus.NO_PATH and plan.reason
    # The same discs at their largest radius all along contain the growing ones at
    # every time, so a plan against them is exactly safe against the growing discs
    # too. (Its arrival is not a bound on the growing plan's: SIPP departs on a
    # 0.1 s step after an interval opens, so either may arrive up to about a step
    # later than the other; seed 234 has the growing plan 0.097 s behind.)
    widest = movers._replace(radii=np.max(movers.radii, axis=1))
    try:
        wide = plan_timed(grid, start, goal, widest, params)
    except StartOccupied:  # the widest disc may cover the start at t = 0
        return
    if wide.found:
        check_timed_path(grid, wide, movers, speed, start, goal)


@given(
    seed=st.integers(0, 2**31),
    radius=st.floats(0.0, 1.0),
    rate=st.floats(-0.5, 3.0),
    offset=st.floats(-3.0, 3.0),
)
@settings(max_examples=200, deadline=None)
def test_unsafe_times_of_a_cell_under_a_growing_disc_are_exact(seed, radius, rate, offset):
    """A disc passing by a cell centre (or parked on it) with a radius linear in time:
    the cell's unsafe span is the exact set where the distance is below the radius."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(-3.0, 3.0, size=2)
    vel = rng.uniform(-2.0, 2.0, size=2) * (rng.random() < 0.8)
    dur = 4.0
    r1 = max(0.0, radius + rate * dur)
    grid = GridMap(np.zeros((1, 1), dtype=bool), resolution=1.0, origin=(offset - 0.5, -0.5))
    mv = _check_movers(
        Movers(
            np.array([0.0, dur]), np.array([[start, start + dur * vel]]), np.array([[radius, r1]])
        )
    )
    gv = _sipp.GridView(~grid.occupancy, *map(float, grid.origin), grid.resolution)
    cells, lo, hi = _sipp.unsafe_spans(gv, mv, _sipp.span_bound(gv, mv))
    ts = np.linspace(0.0, dur, 2001)
    centre = np.array([offset, 0.0])
    dist = np.hypot(*(start[:, None] + vel[:, None] * ts - centre[:, None]))
    reach = radius + (r1 - radius) * ts / dur + sipp.PAD
    inside = dist < reach
    covered = np.zeros_like(inside)
    for a, b in zip(lo, hi, strict=True):
        covered |= (ts > a) & (ts < b)
    tight = np.abs(dist - reach) < 1e-6  # the boundary itself is round-off territory
    assert np.array_equal(inside[~tight], covered[~tight])
    assert len(cells) <= 3  # one span per piece: before, on and after the knots


def test_far_movers_change_nothing_and_a_parked_disc_means_a_wait():
    occ = np.zeros((1, 6), dtype=bool)
    far = Movers(np.array([0.0, 10.0]), np.array([[[90.0, 0.5], [95.0, 0.5]]]), np.array([0.4]))
    plan = plan_timed(occ, (0, 0), (5, 0), far, SIPPParams(speed=2.0))
    assert plan.times.tolist() == [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]
    # a disc on cell 3 until t = 5 s, then leaving along +y at 10 m/s
    parked = Movers(
        np.array([0.0, 5.0, 6.0]),
        np.array([[[3.5, 0.5], [3.5, 0.5], [3.5, 10.5]]]),
        np.array([0.3]),
        0.1,
    )
    plan = plan_timed(occ, (0, 0), (5, 0), parked, SIPPParams(speed=1.0, departure_step=0.01))
    check_timed_path(GridMap(occ), plan, parked, 1.0, (0, 0), (5, 0))
    waits = [
        i for i in range(1, len(plan.cells)) if tuple(plan.cells[i]) == tuple(plan.cells[i - 1])
    ]
    assert len(waits) == 1 and plan.cells[waits[0], 0] == 2  # waits next to the disc
    # leaving cell 2 at t_d, x(t) = 2.5 + (t - t_d) stays 0.4 m short of the disc until
    # it leaves at t = 5 iff t_d >= 4.4; arrivals at cell 3 are tried from the start of
    # its safe interval (5.04 s, disc 0.4 m up) in 0.01 s steps: 5.41 is the first
    assert 4.4 < plan.times[waits[0]] <= 4.41 + 1e-6  # + the 1e-6 m pad at 10 m/s


def test_disc_on_the_start_at_t0_is_no_path():
    occ = np.zeros((3, 3), dtype=bool)
    movers = Movers(np.array([0.0]), np.array([[[0.5, 0.5]]]), np.array([0.3]))
    plan = plan_timed(occ, (0, 0), (2, 2), movers)
    assert plan.status is PlanStatus.NO_PATH and "covers the start" in plan.reason


def test_a_wall_of_movers_that_never_opens_is_no_path_within_the_horizon():
    occ = np.zeros((5, 9), dtype=bool)
    # three parked discs across the only column x = 4
    pos = np.array([[[4.5, y + 0.5]] for y in (0.5, 2.5, 4.5)])
    movers = Movers(np.array([0.0]), pos, np.full(3, 1.1))
    plan = plan_timed(occ, (0, 2), (8, 2), movers, SIPPParams(horizon=50.0))
    assert plan.status is PlanStatus.NO_PATH


def test_budget_and_misuse():
    grid, start, goal, movers = random_world(3, 4, size=30)
    plan = plan_timed(grid, start, goal, movers, budget=Budget(max_expansions=1))
    assert plan.status in (PlanStatus.BUDGET_SPENT, PlanStatus.FOUND)
    assert plan.expansions <= 1
    bad = Movers(np.array([0.0, 0.0]), np.zeros((1, 2, 2)), np.array([0.2]))
    with pytest.raises(ParameterError, match=r"movers\.times"):
        plan_timed(np.zeros((3, 3), bool), (0, 0), (2, 2), bad)
    bad = Movers(np.array([0.0, 1.0]), np.zeros((1, 3, 2)), np.array([0.2]))
    with pytest.raises(ParameterError, match=r"movers\.positions"):
        plan_timed(np.zeros((3, 3), bool), (0, 0), (2, 2), bad)
    with pytest.raises(StartOccupied):
        plan_timed(np.ones((3, 3), bool), (0, 0), (2, 2))


def test_registered_static_face():
    planner = PLANNERS.make({"type": "sipp", "speed": 2.0})
    r = planner.plan(np.zeros((4, 4), bool), (0, 0), (3, 3))
    assert r.found and r.cells.tolist() == [[0, 0], [1, 1], [2, 2], [3, 3]]
    np.testing.assert_allclose(r.info["times"], np.arange(4) * math.sqrt(2) / 2.0)


@given(seed=st.integers(0, 2**31), t0=st.floats(0.0, 30.0))
@settings(max_examples=40, deadline=None)
def test_movers_from_obstacles_is_exact(seed, t0):
    rng = np.random.default_rng(seed)
    obs = [
        MovingObstacle.along_waypoints(
            rng.uniform(0, 10, (4, 2)), speed=float(rng.uniform(0.3, 2)), radius=0.4, loop=True
        ),
        MovingObstacle.constant_velocity((1.0, 2.0), rng.uniform(-1, 1, 2), radius=0.3),
        MovingObstacle.from_samples(
            [[1.0, 0.0, 0.0], [2.5, 3.0, 1.0], [4.0, 0.0, 0.0]], radius=0.2
        ),
    ]
    mv = movers_from_obstacles(obs, 0.2, horizon=40.0, t0=t0)
    q = np.sort(rng.uniform(t0, t0 + 40.0, 200))
    for m, ob in enumerate(obs):
        interp = np.column_stack([np.interp(q, mv.times, mv.positions[m, :, j]) for j in range(2)])
        np.testing.assert_allclose(interp, ob.position(q), atol=1e-9)


def test_oracle_on_generated_arenas_keeps_clear_of_the_true_tracks():
    from usvplan.sim.scenario import Scenario
    from usvplan.worlds.dynamic import dynamic_world

    found = 0
    for i in range(2):
        w = dynamic_world(np.random.default_rng([2, i]))
        sc = Scenario.from_dict({**w.scenario, "map": w.grid})
        plan = oracle(sc)
        if not plan.found:
            continue
        found += 1
        assert plan.times[-1] <= sc.settings.time_limit
        assert math.dist(plan.path[-1], sc.goal) <= 1e-9
        # dense check against the scenario's own obstacles (independent of Movers)
        t = np.arange(0.0, plan.times[-1], 0.002)
        xy = np.column_stack([np.interp(t, plan.times, plan.path[:, j]) for j in range(2)])
        for ob in sc.obstacles:
            gap = np.hypot(*(xy - ob.position(t)).T).min()
            assert gap >= ob.radius + sc.vehicle.robot_radius
        end = float(plan.times[-1]) + 1.0
        mv = movers_from_obstacles(sc.obstacles, sc.vehicle.robot_radius, end)
        check_timed_path(
            sc.grid.inflate(0.2 + 0.1 * math.sqrt(0.5)),
            plan,
            mv,
            sc.vehicle.v_max,
            tuple(plan.cells[0]),
            tuple(plan.cells[-1]),
        )
    assert found >= 1


def test_long_static_search_grows_its_heap_and_stays_optimal():
    rng = np.random.default_rng(4)
    occ = rng.random((150, 150)) < 0.3
    occ[0, 0] = occ[-1, -1] = False
    ref = PLANNERS.make("dijkstra").plan(occ, (0, 0), (149, 149))
    got = PLANNERS.make("sipp").plan(occ, (0, 0), (149, 149))
    assert got.status is ref.status
    if ref.found:
        assert got.expansions > 4096 // 8  # more pushes than the first heap holds
        assert math.isclose(got.length, ref.length, rel_tol=1e-12)


def test_work_is_bounded_before_it_starts(monkeypatch):
    import usvplan.planning.sipp as sipp

    grid, start, goal, movers = random_world(5, 3)
    monkeypatch.setattr(sipp, "MAX_SPANS", 10)
    with pytest.raises(ParameterError, match="movers: the discs sweep"):
        plan_timed(grid, start, goal, movers)


def test_oracle_says_no_when_a_disc_sits_on_the_goal_or_the_start_hugs_the_wall():
    base = {
        "map": {"rows": ["." * 40] * 10, "resolution": 0.25},
        "start": [1.125, 1.125, 0],
        "goal": [8.875, 1.125],
        "planner": "astar",
        "vehicle": {"robot_radius": 0.2, "v_max": 0.5},
        "time_limit": 60,
    }
    assert oracle(base).found
    parked = {**base, "obstacles": [{"radius": 0.5, "velocity": [0, 0], "start": [8.9, 1.1]}]}
    plan = oracle(parked)
    assert plan.status is PlanStatus.NO_PATH and "arriving by 60" in plan.reason
    hug = oracle({**base, "start": [0.125, 1.125, 0]})
    assert hug.status is PlanStatus.NO_PATH and hug.reason == "start too close to the map"
