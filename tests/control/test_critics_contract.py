"""Conformance suite run over every registered critic (``CRITICS.names()``).

Each critic scores the real rollouts of a DWA step (random map, pose, path and
moving obstacles, some of them vessels): one finite score ``>= 0`` per sample, or
``-inf`` only for a critic that declares ``may_veto``; the same inputs give the
same scores; and the DWA with that critic alone picks a sample the critic admits,
evades or brakes, within the vehicle's limits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.control.base import CommandStatus
from usvplan.control.dwa.controller import DWA, DWAParams
from usvplan.control.dwa.critics import CRITICS, Critic
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

NAMES = CRITICS.names()


class _Spy(Critic):
    """Records what the DWA gives its critics."""

    name = "spy"

    def score(self, ctx, traj):
        self.seen = (ctx, traj)
        return np.ones(traj.v.shape)


def scene(seed: int):
    rng = np.random.default_rng(seed)
    occ = rng.random((24, 24)) < 0.08
    occ[10:14, 1:23] = False  # a free lane along the path
    grid = GridMap(occ, resolution=0.5)
    veh = VehicleParams(robot_radius=0.3, v_max=1.0, omega_max=1.0, a_omega_max=2.0)
    path = np.array([[1.0, 6.0], [5.0, 6.0 + rng.uniform(-0.5, 0.5)], [11.0, 6.0]])
    n = int(rng.integers(0, 4))
    snap = ObstacleSnapshot(
        rng.uniform(2.0, 10.0, (n, 2)),
        rng.uniform(-1.0, 1.0, (n, 2)),
        rng.uniform(0.2, 0.6, n),
        vessel=rng.random(n) < 0.5,
        length=np.full(n, 2.0),
        beam=np.full(n, 0.7),
    )
    state = State(1.5, 6.0 + rng.uniform(-0.3, 0.3), rng.uniform(-1.0, 1.0), rng.uniform(0, 1))
    return grid, veh, path, snap, state


def rollouts_of(seed: int):
    grid, veh, path, snap, state = scene(seed)
    spy = _Spy(_Spy.Params())
    dwa = DWA(DWAParams(), veh, grid, control_period=0.5, critics=[spy])
    dwa.reset(path)
    dwa.compute(state, snap, 0.0)
    if not hasattr(spy, "seen"):  # no feasible sample to score in this scene
        return None
    return (*spy.seen, grid, veh, path, snap, state)


@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_every_critic_scores_every_sample_by_the_contract(name, seed):
    got = rollouts_of(seed)
    if got is None:
        return
    ctx, traj, grid, veh, path, snap, state = got
    critic = CRITICS.make(name)
    critic.prepare(ctx)
    raw = np.asarray(critic.score(ctx, traj), dtype=np.float64)
    assert raw.shape == traj.v.shape
    assert not np.isnan(raw).any()
    ok = np.isfinite(raw) & (raw >= 0.0)
    assert (ok | (critic.may_veto & (raw == -math.inf))).all()
    again = CRITICS.make(name)
    again.prepare(ctx)
    assert np.array_equal(np.asarray(again.score(ctx, traj), dtype=np.float64), raw)
    dwa = DWA(DWAParams(), veh, grid, control_period=0.5, critics=[{"type": name}])
    dwa.reset(path)
    cmd = dwa.compute(state, snap, 0.0)
    # off the goal, unable to go astern: the critic's pick, an evasion or braking
    assert cmd.status in (CommandStatus.OK, CommandStatus.EVADING, CommandStatus.BRAKING)
    if cmd.status == CommandStatus.OK and "sample" in cmd.info and "manoeuvre" not in cmd.info:
        # the same step's rollouts (deterministic): the pick is one this critic admits
        assert raw[cmd.info["sample"]] > -math.inf
    if cmd.status == CommandStatus.BRAKING:
        assert cmd.surge == veh.v_min
    assert veh.v_min - 1e-9 <= cmd.surge <= veh.v_max + 1e-9
    assert abs(cmd.omega) <= veh.omega_max + 1e-9
