"""The DWA's fallbacks keep the critics' vetoes (usvplan.control.dwa.critics.step):
an escape manoeuvre or a last-resort sample a critic vetoes (here the COLREGs critic's
turn to port in a head-on encounter) is taken only when no allowed option avoids a
collision (rules 2(b), 17(b): departing from the rules to avoid immediate danger)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from usvplan.colregs.geometry import wrap_pi
from usvplan.control.dwa.critics import CRITICS, CriticContext
from usvplan.control.dwa.critics.step import StepCritics
from usvplan.control.dwa.recovery.escapes import escape_manoeuvre
from usvplan.control.dwa.recovery.fallbacks import keep_vetoes
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

NORTH = math.pi / 2
# a 4 m USV at 2 m/s; a 10 m vessel 130 m dead ahead closing head-on at 3 m/s
VEH = VehicleParams(robot_radius=2.0, v_max=2.0, a_v_max=0.5, omega_max=math.radians(15.0),
                    a_omega_max=math.radians(30.0))  # fmt: skip
OWN = State(50.0, 20.0, NORTH, 2.0)
VESSEL = ObstacleSnapshot(np.array([[50.0, 150.0]]), np.array([[0.0, -3.0]]), np.array([5.0]),
                          np.array([True]), np.array([10.0]), np.array([3.0]), t=0.0)  # fmt: skip
TARGET = np.array([10.0, 60.0])  # the look-ahead point, off to port
LIMITS = {"control_period": 0.5, "horizon": 40.0, "static_margin": 0.5, "safety_margin": 5.0}


def _step_critics() -> StepCritics:
    ctx = CriticContext(x=OWN.x, y=OWN.y, psi=OWN.psi, target=TARGET, v_max=VEH.v_max,
                        horizon=10.0, robot_radius=VEH.robot_radius, reach=20.0, u=OWN.u,
                        obstacles=VESSEL)  # fmt: skip
    colregs = CRITICS.make({"type": "colregs", "own_length": 4.0, "own_beam": 1.5})
    return StepCritics([colregs], ctx)


def _turn(m) -> float:
    """The manoeuvre's heading from own heading now [rad], + = port."""
    return float(wrap_pi(m.heading - OWN.psi))


def test_escape_keeps_the_port_veto_when_a_starboard_escape_is_clean():
    grid = GridMap(np.zeros((200, 100), bool))
    free = escape_manoeuvre(OWN, VEH, grid, VESSEL, TARGET, **LIMITS)
    assert free is not None and _turn(free) > 0.0  # without the rules: to port, the target
    step = _step_critics()
    m = escape_manoeuvre(OWN, VEH, grid, VESSEL, TARGET, vetoed=step.vetoed, **LIMITS)
    assert m is not None and _turn(m) < 0.0  # rule 14(a): to starboard
    assert not m.departed


def test_escape_departs_from_the_rules_only_when_nothing_else_is_clean():
    # a wall 2 m off the starboard side: every starboard (and straight) escape meets the
    # wall or the vessel; the port turn the critic vetoes is the only clean one
    occ = np.zeros((200, 100), bool)
    occ[:, 54:] = True
    grid = GridMap(occ)
    step = _step_critics()
    m = escape_manoeuvre(OWN, VEH, grid, VESSEL, TARGET, vetoed=step.vetoed, **LIMITS)
    assert m is not None and _turn(m) > 0.0
    assert m.departed  # rule 2(b): to avoid the immediate danger


def test_last_resort_candidates_keep_the_vetoes_while_an_allowed_one_is_collision_free():
    idx = np.array([0, 1, 2, 3])
    allowed = np.array([False, True, True, False, True])
    ro = SimpleNamespace(screening=SimpleNamespace(feasible=np.array([1, 0, 1, 1, 0], bool)))
    assert keep_vetoes(ro, idx, allowed).tolist() == [1, 2]
    assert keep_vetoes(ro, idx, None).tolist() == [0, 1, 2, 3]
    # no allowed candidate is collision-free: the vetoes give way (rule 2(b))
    ro.screening.feasible = np.array([1, 0, 0, 1, 0], bool)
    assert keep_vetoes(ro, idx, allowed).tolist() == [0, 1, 2, 3]
