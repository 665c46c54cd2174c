"""Every registered last resort (LAST_RESORTS) keeps to its contract; one more plugs in."""

import numpy as np
import pytest

from usvplan.control.base import make_controller
from usvplan.control.dwa import DWA, DWAParams
from usvplan.control.dwa.recovery import fallbacks
from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

VEHICLE = VehicleParams(robot_radius=0.2, v_max=0.5, a_v_max=0.5)
# at rest heading +x, a 2 m/s disc coming up +y straight at the hull: nothing keeps the margin
SNAP = ObstacleSnapshot(np.array([[10.0, 6.0]]), np.array([[0.0, 2.0]]), np.array([0.5]))
STATE = State(10.0, 10.0, 0.0)


def _dwa(resort, grid):
    dwa = DWA(DWAParams(last_resort=resort), VEHICLE, grid, control_period=0.1)
    dwa.reset(np.array([[10.0, 10.0], [19.0, 10.0]]))
    return dwa


@pytest.mark.parametrize("name", fallbacks.LAST_RESORTS.names())
@pytest.mark.parametrize("wall_y", [None, 10.5])
def test_a_last_resort_picks_a_map_safe_sample_or_brakes(name, wall_y):
    occ = np.zeros((200, 200), bool)
    if wall_y is not None:  # a wall 0.5 m to port: samples turning into it are not map-safe
        occ[int(wall_y / 0.1) :, :] = True
    grid = GridMap(occ, resolution=0.1)
    dwa = _dwa(name, grid)
    ro = dwa.generator.generate(STATE, 1.0, SNAP, dwa.goal)
    k = fallbacks.LAST_RESORTS.get(name)(ro, STATE, dwa.vehicle, SNAP, dwa.params.predict_time)
    assert -1 <= k < ro.samples.surge.size
    if k >= 0:
        # map-safe over the whole horizon: every point of its trajectory clears the hull
        xy = np.column_stack([ro.result.xs[:, k], ro.result.ys[:, k]])
        assert grid.clearance(xy).min() >= VEHICLE.robot_radius
        cmd = dwa.compute(STATE, SNAP, 0.0)
        assert str(cmd.status) == "evading" and cmd.info["sample"] == k


def test_a_last_resort_registered_from_outside_is_chosen_by_name():
    calls = []

    def always_brake(ro, state, vehicle, obstacles, horizon):
        calls.append(horizon)
        return -1

    fallbacks.LAST_RESORTS.register("always_brake", always_brake)
    try:
        dwa = _dwa("always_brake", GridMap(np.zeros((200, 200), bool), resolution=0.1))
        cmd = dwa.compute(STATE, SNAP, 0.0)
    finally:
        fallbacks.LAST_RESORTS.unregister("always_brake")
    assert str(cmd.status) == "braking" and calls == [DWAParams().predict_time]


def test_an_unknown_last_resort_is_refused_naming_the_key():
    grid = GridMap(np.zeros((20, 20), bool), resolution=0.1)
    with pytest.raises(ParameterError, match=r"dwa\.last_resort: unknown last resort 'hope'"):
        DWA(DWAParams(last_resort="hope"), VEHICLE, grid)


def test_a_last_resort_is_given_in_the_one_spec_form_of_every_part():
    grid = GridMap(np.zeros((20, 20), bool), resolution=0.1)
    spec = {"type": "dwa", "last_resort": {"type": "time_to_contact"}}
    dwa = make_controller(spec, VEHICLE, grid)
    # the parameters still name the chosen part; the function is the registered one
    assert dwa.params.last_resort == "time_to_contact"
    assert dwa._last_resort is fallbacks.LAST_RESORTS.get("time_to_contact")
    with pytest.raises(ParameterError, match=r"controller\.last_resort: 'clearance' takes no"):
        DWA.check_options({"last_resort": {"type": "clearance", "k": 1}}, "controller")
    with pytest.raises(ParameterError, match=r"controller\.last_resort: unknown last resort"):
        DWA.check_options({"last_resort": {"type": "hope"}}, "controller")
