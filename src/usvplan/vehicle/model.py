"""3-DOF kinematic USV (paper Eq. 13-15) with speed, yaw-rate and acceleration limits.

State ``(x, y, psi, u, v, r)``: position [m] in the world frame (x east, y north),
heading ``psi`` [rad] counter-clockwise from +x (east), surge ``u`` [m/s] (speed
through the water along the bow), sway ``v`` [m/s] (across the hull, to port
positive) and yaw rate ``r`` [rad/s].

One :func:`step` of length ``dt``:

1. the commanded surge and yaw rate are tracked under the acceleration limits
   (``|du| <= a_v_max dt``, ``|dr| <= a_omega_max dt``) and clipped to
   ``[v_min, v_max]`` and ``[-omega_max, omega_max]``;
2. the new ``(u, r)`` are held for the whole step and the pose advances along the
   exact arc of Eq. 15 (see :mod:`usvplan.vehicle._kinematics`) — a zero-order
   hold, so a straight line and a circle of radius ``u / r`` are reproduced
   exactly;
3. an optional uniform water current ``(cx, cy)`` [m/s] (world frame) drifts the
   hull by ``current * dt``. Its component across the hull is reported as the sway
   ``v``; together with the surge this is Eq. 15 with the velocity over ground.

Units are SI and radians; degrees appear only in scenario files.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

from usvplan.limits import MAX_ACCELERATION, MAX_COORDINATE, MAX_SPEED
from usvplan.params import Params, param
from usvplan.vehicle._kinematics import arc_advance

__all__ = ["State", "VehicleParams", "step", "track_command", "wrap_angle"]


@dataclasses.dataclass(frozen=True)
class VehicleParams(Params):
    """Physical limits of the USV, SI units (the scenario loader converts degrees)."""

    robot_radius: float = param(
        0.1, unit="m", low=0.0, low_open=True, high=MAX_COORDINATE, doc="hull disc radius"
    )
    v_min: float = param(
        0.0,
        unit="m/s",
        low=-MAX_SPEED,
        high=MAX_SPEED,
        doc="minimum surge speed (< 0: can go astern, which the DWA does only to back off)",
    )
    v_max: float = param(
        1.0, unit="m/s", low=0.0, low_open=True, high=MAX_SPEED, doc="maximum surge speed"
    )
    omega_max: float = param(
        math.radians(20.0), unit="rad/s", low=0.0, low_open=True, doc="maximum yaw rate"
    )
    a_v_max: float = param(
        0.5, unit="m/s^2", low=0.0, low_open=True, high=MAX_ACCELERATION, doc="max surge accel."
    )
    a_omega_max: float = param(
        math.radians(50.0), unit="rad/s^2", low=0.0, low_open=True, doc="max yaw acceleration"
    )

    def _check(self) -> None:
        if self.v_min > self.v_max:
            from usvplan.errors import ParameterError

            raise ParameterError(f"v_min: must be <= v_max ({self.v_max}), got {self.v_min}")


class State(NamedTuple):
    """USV state; SI units, ``psi`` counter-clockwise from east [rad]."""

    x: float
    y: float
    psi: float
    u: float = 0.0
    v: float = 0.0
    r: float = 0.0


def wrap_angle(angle: float) -> float:
    """Angle wrapped to ``[-pi, pi)`` [rad].

    >>> round(wrap_angle(3 * math.pi / 2), 6)
    -1.570796
    """
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def track_command(
    u: float, r: float, u_cmd: float, r_cmd: float, dt: float, limits: VehicleParams
) -> tuple[float, float]:
    """Surge and yaw rate after ``dt`` of acceleration-limited tracking of a command.

    >>> lim = VehicleParams(v_max=2.0, a_v_max=0.5)
    >>> track_command(0.0, 0.0, 2.0, 0.0, 1.0, lim)
    (0.5, 0.0)
    """
    du = limits.a_v_max * dt
    dr = limits.a_omega_max * dt
    u_new = u + min(max(u_cmd - u, -du), du)
    r_new = r + min(max(r_cmd - r, -dr), dr)
    u_new = min(max(u_new, limits.v_min), limits.v_max)
    r_new = min(max(r_new, -limits.omega_max), limits.omega_max)
    return u_new, r_new


def step(
    state: State,
    u_cmd: float,
    r_cmd: float,
    dt: float,
    limits: VehicleParams | None = None,
    current: tuple[float, float] = (0.0, 0.0),
) -> State:
    """Advance the USV by ``dt`` [s] under the command ``(u_cmd [m/s], r_cmd [rad/s])``.

    Pure: returns a new :class:`State`. With ``limits=None`` the command is applied
    instantly and unclipped (pure kinematics).

    Examples
    --------
    Two seconds straight east at 1 m/s:

    >>> s = step(State(0.0, 0.0, 0.0, 1.0), 1.0, 0.0, 2.0)
    >>> round(s.x, 12), round(s.y, 12)
    (2.0, 0.0)

    A quarter of the circle of radius u / r = 2 m ends at (2, 2) facing north:

    >>> s = step(State(0.0, 0.0, 0.0), 1.0, 0.5, math.pi)
    >>> round(s.x, 9), round(s.y, 9), round(s.psi, 9)
    (2.0, 2.0, 1.570796327)
    """
    if limits is None:
        u, r = float(u_cmd), float(r_cmd)
    else:
        u, r = track_command(state.u, state.r, float(u_cmd), float(r_cmd), dt, limits)
    x, y, psi = arc_advance(state.x, state.y, state.psi, u, 0.0, r, dt)
    cx, cy = float(current[0]), float(current[1])
    x += cx * dt
    y += cy * dt
    sway = -cx * math.sin(psi) + cy * math.cos(psi)
    return State(x, y, wrap_angle(psi), u, sway, r)
