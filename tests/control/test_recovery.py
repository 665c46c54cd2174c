"""Backing off (control.recovery): a vessel with ``v_min < 0`` reverses out of a dead end."""

from __future__ import annotations

import math

import numpy as np
import pytest

from usvplan.control.base import Command, CommandStatus
from usvplan.control.dwa.controller import DWA, DWAParams
from usvplan.control.dwa.recovery.backoff import BackOff
from usvplan.maps.grid import GridMap
from usvplan.sim.api import simulate
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams


def dead_end() -> GridMap:
    """3 m x 8 m at 0.1 m: open water west of x = 3 m, a channel 0.6 m wide (y 1.2-1.8 m)
    from x = 3 m to its closed end at x = 6 m, land beyond."""
    occ = np.zeros((30, 80), bool)
    occ[:, 60:] = True
    occ[:12, 30:60] = True
    occ[18:, 30:60] = True
    return GridMap(occ, resolution=0.1)


def berth(v_min: float) -> dict:
    # moored at the closed end, bow 0.1 m off the end wall; the goal is back out west.
    # The channel is narrower than hull + margin on both sides, so the DWA cannot turn
    # and drive out on its own there; going astern straight out is the manoeuvre.
    return {
        "map": dead_end(),
        "start": [5.7, 1.5, 0.0],
        "goal": [1.0, 1.5],
        "vehicle": {
            "robot_radius": 0.2,
            "v_min": v_min,
            "v_max": 0.5,
            "max_yaw_rate_deg": 30,
            "max_yaw_accel_deg": 60,
        },
        "time_limit": 60,
        "goal_tolerance": 0.3,
    }


def test_a_vessel_that_can_go_astern_backs_out_of_a_dead_end_and_reaches_the_goal():
    res = simulate(berth(v_min=-0.3))
    assert res.outcome == "reached"
    kinds = [e.kind for e in res.events]
    assert "backing_off" in kinds and "collision" not in kinds
    u, x = res.trace["u"], res.trace["x"]
    astern = u < -0.25
    # it went astern at up to |v_min|, never faster, and west (out of the channel) doing so
    assert astern.any() and u.min() >= -0.3 - 1e-9
    assert x[astern].min() < 3.5 and res.trace["dist_static"].min() >= 0.0


def test_a_dwa_with_v_min_below_zero_samples_forward_only_and_acts_alike_in_open_water():
    grid = GridMap(np.zeros((20, 40), bool), resolution=0.5)
    path = np.array([[1.0, 5.0], [19.0, 5.0]])
    cmds = []
    for v_min in (0.0, -0.5):
        dwa = DWA(DWAParams(), VehicleParams(v_min=v_min, v_max=1.0), grid, control_period=0.2)
        dwa.reset(path)
        cmds.append(dwa.compute(State(1.0, 5.0, 0.3, 0.4), ObstacleSnapshot.empty(), 0.0))
    assert (cmds[0].surge, cmds[0].omega) == (cmds[1].surge, cmds[1].omega)
    assert cmds[1].surge >= 0.0 and cmds[1].status == CommandStatus.OK


def wall_ahead():
    occ = np.zeros((10, 20), bool)
    occ[:, 15:] = True  # land east of x = 7.5 m
    return GridMap(occ, resolution=0.5)


TURN_ONLY = Command(0.0, 0.2, CommandStatus.OK)
WEST = np.array([1.0, 2.5])


def test_backing_waits_for_after_seconds_and_not_in_open_water():
    veh = VehicleParams(robot_radius=0.3, v_min=-0.3, v_max=1.0)
    b = BackOff(veh, wall_ahead(), after=1.0, distance=2.0)
    at_wall = State(7.0, 2.5, 0.0)
    assert b.step(at_wall, TURN_ONLY, WEST, ObstacleSnapshot.empty(), 0.0) is None
    assert b.step(at_wall, TURN_ONLY, WEST, ObstacleSnapshot.empty(), 0.5) is None
    cmd = b.step(at_wall, TURN_ONLY, WEST, ObstacleSnapshot.empty(), 1.0)
    assert cmd.status == "backing_off" and cmd.surge == pytest.approx(-0.3) and cmd.omega == 0.0
    # facing open water (the wall astern), turning on the spot will do: no backing
    b2 = BackOff(veh, wall_ahead(), after=0.0, distance=2.0)
    assert b2.step(State(7.0, 2.5, math.pi), TURN_ONLY, WEST, ObstacleSnapshot.empty(), 0.0) is None
    # with v_min = 0 it never acts
    b3 = BackOff(VehicleParams(robot_radius=0.3), wall_ahead(), after=0.0, distance=2.0)
    assert b3.step(at_wall, TURN_ONLY, WEST, ObstacleSnapshot.empty(), 0.0) is None


def test_speed_astern_drops_with_the_clearance_astern():
    # a wall 1.1 m astern as well: free run 1.1 - 0.3 (hull) - 0.25 (quarter cell) m
    occ = np.zeros((10, 20), bool)
    occ[:, 15:] = True
    occ[:, :12] = True  # land west of x = 6 m
    veh = VehicleParams(robot_radius=0.3, v_min=-1.0, v_max=1.0, a_v_max=0.5)
    b = BackOff(veh, GridMap(occ, resolution=0.5), after=0.0, distance=2.0)
    here = State(7.1, 2.5, 0.0)
    free = b.free_run(here)
    assert free == pytest.approx(7.1 - 6.0 - 0.3, abs=0.125 + 1e-9)
    cmd = b.step(here, TURN_ONLY, WEST, ObstacleSnapshot.empty(), 0.0)
    assert cmd.surge == pytest.approx(-math.sqrt(2 * 0.5 * free))


def test_a_disc_coming_up_astern_stops_the_manoeuvre():
    veh = VehicleParams(robot_radius=0.3, v_min=-0.3, v_max=1.0)
    b = BackOff(veh, wall_ahead(), after=0.0, distance=2.0, safety_margin=0.2)
    disc = ObstacleSnapshot(np.array([[6.0, 2.5]]), np.array([[0.3, 0.0]]), np.array([0.3]))
    at_wall = State(7.0, 2.5, 0.0)
    assert b.step(at_wall, TURN_ONLY, WEST, disc, 0.0) is None  # at rest: nothing to stop
    assert b.phase == "idle"
    clear = BackOff(veh, wall_ahead(), after=0.0, distance=2.0, safety_margin=0.2)
    assert clear.step(at_wall, TURN_ONLY, WEST, ObstacleSnapshot.empty(), 0.0).surge < 0.0
