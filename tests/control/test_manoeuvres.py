"""The escape manoeuvres (usvplan.control.dwa.recovery.escapes): replayed through the vehicle model,
a returned manoeuvre keeps the map and every disc at the margins, by exact geometry."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.control.dwa.recovery.escapes import escape_manoeuvre
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams, step

VEH = VehicleParams(
    robot_radius=0.25,
    v_max=1.0,
    a_v_max=0.5,
    omega_max=math.radians(45.0),
    a_omega_max=math.radians(50.0),
)
# the DWA's escapes: 0.2 s setpoints checked over 8 s, 0.1 m from the map, 0.3 m from discs
LIMITS = {"control_period": 0.2, "horizon": 8.0, "static_margin": 0.1, "safety_margin": 0.3}


def _replay(state: State, m, control_period: float) -> np.ndarray:
    """Positions at every substep when the manoeuvre's setpoints are held per period."""
    n_sub = round(control_period / m.substep)
    out = []
    s = state
    for u_cmd, r_cmd in m.commands:
        for _ in range(n_sub):
            s = step(s, u_cmd, r_cmd, m.substep, VEH)
            out.append((s.x, s.y))
    return np.asarray(out)


def test_open_water_turns_toward_the_target_at_full_speed():
    grid = GridMap(np.zeros((20, 20), bool))
    m = escape_manoeuvre(
        State(10.0, 10.0, 0.0, 0.5),
        VEH,
        grid,
        ObstacleSnapshot.empty(),
        np.array([10.0, 19.0]),  # due north
        **LIMITS,
    )
    assert m is not None
    assert math.isclose(m.heading, math.pi / 2)
    assert m.speed == 1.0 and m.surge == 1.0
    assert m.omega == VEH.omega_max  # turning as hard as it can (ramped by the model)
    assert m.gap == 1.0  # nothing to meet: the cap
    assert m.path.shape == (80, 2) and m.commands.shape == (40, 2)


def test_head_on_along_a_shore_turns_away_from_both():
    # heading east 0.25 m off the southern edge; a disc closes head-on along the shore
    grid = GridMap(np.zeros((10, 14), bool))
    disc = ObstacleSnapshot(np.array([[6.0, 0.6]]), np.array([[-0.4, 0.0]]), np.array([0.5]))
    state = State(2.0, 0.5, 0.0, 0.3)
    m = escape_manoeuvre(state, VEH, grid, disc, np.array([9.0, 1.0]), **LIMITS)
    assert m is not None and m.omega > 0.0  # to port, off the shore
    assert 0.0 < m.heading <= math.pi
    # without the manoeuvre's turn (the DWA's straight run, slowing down) the disc hits
    t = 0.1 * np.arange(1, 81)
    straight = np.column_stack([2.0 + 0.3 * t, np.full_like(t, 0.5)])
    centre = disc.positions[0] + t[:, None] * disc.velocities[0]
    assert (np.hypot(*(straight - centre).T) - 0.5 - 0.25).min() < 0.0


def test_boxed_in_returns_none():
    # a 1-cell pocket, a disc sitting on the vessel's only way out
    occ = np.ones((5, 5), bool)
    occ[2, 1:3] = False
    grid = GridMap(occ)
    disc = ObstacleSnapshot(np.array([[2.5, 2.5]]), np.zeros((1, 2)), np.array([0.2]))
    m = escape_manoeuvre(
        State(1.5, 2.5, 0.0, 0.0), VEH, grid, disc, np.array([2.5, 2.5]),
        **{**LIMITS, "horizon": 4.0},
    )  # fmt: skip
    assert m is None


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_discs=st.integers(0, 4),
    control_period=st.sampled_from([0.1, 0.2, 0.3]),
)
def test_a_returned_manoeuvre_keeps_the_margins_when_replayed(seed, n_discs, control_period):
    rng = np.random.default_rng(seed)
    occ = rng.random((10, 12)) < 0.12
    grid = GridMap(occ, resolution=1.0)
    free = np.argwhere(grid.clearance_field > 0.6)
    if free.size == 0:
        return
    row, col = free[rng.integers(len(free))]
    state = State(
        col + 0.5,
        row + 0.5,
        float(rng.uniform(-math.pi, math.pi)),
        float(rng.uniform(0.0, 1.0)),
        0.0,
        float(rng.uniform(-0.5, 0.5)),
    )
    pos = rng.uniform([0.0, 0.0], [12.0, 10.0], size=(n_discs, 2))
    vel = rng.uniform(-0.6, 0.6, size=(n_discs, 2))
    radii = rng.uniform(0.2, 0.6, size=n_discs)
    snap = ObstacleSnapshot(pos, vel, radii)
    growth = float(rng.choice([0.0, 0.05]))
    m = escape_manoeuvre(
        state,
        VEH,
        grid,
        snap,
        np.array([11.0, 5.0]),
        **{**LIMITS, "control_period": control_period},
        growth=growth,
    )
    if m is None:
        return
    replay = _replay(state, m, control_period)
    np.testing.assert_allclose(replay, m.path, atol=1e-9)
    here = float(grid.clearance([state.x, state.y])) - VEH.robot_radius
    static = grid.clearance(replay) - VEH.robot_radius
    assert static.min() >= min(0.1, here) - 1e-9
    t = m.substep * np.arange(1, len(replay) + 1)
    for j in range(n_discs):
        centre = pos[j] + t[:, None] * vel[j]
        gap = np.hypot(*(replay - centre).T) - radii[j] - growth * t - VEH.robot_radius
        now = math.hypot(state.x - pos[j, 0], state.y - pos[j, 1]) - radii[j] - VEH.robot_radius
        assert gap.min() >= min(0.3, max(now, 0.0)) - 1e-9
        assert m.gap <= gap.min() + 1e-9
