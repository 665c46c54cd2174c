"""The scalar parts of a scenario: its top-level settings and its vehicle block.

Apart from :mod:`usvplan.sim.scenario` (which re-exports both) so that the checks and
the vessel parsing it uses can name them without importing it.
"""

from __future__ import annotations

import dataclasses
import math

from usvplan.errors import ParameterError
from usvplan.limits import (
    MAX_ACCELERATION,
    MAX_COORDINATE,
    MAX_PHYSICS_STEPS,
    MAX_SPEED,
    MAX_TIME,
)
from usvplan.params import Params, from_mapping, param
from usvplan.vehicle.model import VehicleParams

__all__ = ["SimSettings", "VehicleSpec"]


@dataclasses.dataclass(frozen=True)
class SimSettings(Params):
    """Scalar top-level keys of a scenario."""

    goal_tolerance: float = param(
        0.3, unit="m", low=0.0, low_open=True, high=MAX_COORDINATE, doc="goal reached"
    )
    time_limit: float = param(
        600.0, unit="s", low=0.0, low_open=True, high=1e6, doc="simulated time (at most ~11 days)"
    )
    physics_dt: float = param(0.05, unit="s", low=0.0, low_open=True, high=10.0, doc="physics")
    control_dt: float = param(0.1, unit="s", low=0.0, low_open=True, high=60.0, doc="control")
    inflation_margin: float = param(
        0.1,
        unit="m",
        low=0.0,
        high=MAX_COORDINATE,
        doc="global plan on the map inflated by robot_radius + this",
    )
    seed: int = param(0, low=0, doc="seed of the sensing noise")
    sensing_noise: float = param(
        0.0, unit="m", low=0.0, high=MAX_COORDINATE, doc="std of obstacle position noise"
    )
    max_replans: int = param(
        5, low=0, high=10_000, doc="replans after being stuck before giving up"
    )
    stamp_obstacles: bool = param(True, doc="block moving obstacles' cells when replanning")
    current: tuple[float, float] = param(
        (0.0, 0.0), unit="m/s", low=-MAX_SPEED, high=MAX_SPEED, doc="uniform water current"
    )
    start_speed: float = param(
        0.0, unit="m/s", low=0.0, high=MAX_SPEED, doc="own surge speed at t = 0 (under way)"
    )
    stuck_time: float = param(
        30.0,
        unit="s",
        low=0.0,
        low_open=True,
        high=MAX_TIME,
        doc="no progress for this long = stuck",
    )
    stuck_progress: float = param(
        0.1,
        unit="m",
        low=0.0,
        low_open=True,
        high=MAX_COORDINATE,
        doc="progress along the path, or approach to the goal, that resets the stuck timer",
    )

    def _check(self) -> None:
        ratio = self.control_dt / self.physics_dt
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise ParameterError(
                f"control_dt: must be a whole multiple of physics_dt ({self.physics_dt}), "
                f"got {self.control_dt}"
            )
        if len(self.current) != 2:
            raise ParameterError(f"current: expected [cx, cy], got {list(self.current)}")
        steps = self.time_limit / self.physics_dt
        if not steps <= MAX_PHYSICS_STEPS:
            raise ParameterError(
                f"time_limit / physics_dt: {self.time_limit} s at {self.physics_dt} s is "
                f"{steps:.6g} physics steps, at most {MAX_PHYSICS_STEPS} (memory of the trace; "
                "see docs/limits.md)"
            )


@dataclasses.dataclass(frozen=True)
class VehicleSpec(Params):
    """The ``vehicle:`` key: limits as written in files (yaw limits in degrees)."""

    robot_radius: float = param(
        0.1, unit="m", low=0.0, low_open=True, high=MAX_COORDINATE, doc="hull disc radius"
    )
    v_min: float = param(
        0.0, unit="m/s", low=-MAX_SPEED, high=MAX_SPEED, doc="minimum surge speed (< 0: astern)"
    )
    v_max: float = param(
        1.0, unit="m/s", low=0.0, low_open=True, high=MAX_SPEED, doc="cruise / max speed"
    )
    max_yaw_rate_deg: float = param(
        20.0, unit="deg/s", low=0.0, low_open=True, high=720.0, doc="maximum yaw rate"
    )
    a_v_max: float = param(
        0.5, unit="m/s^2", low=0.0, low_open=True, high=MAX_ACCELERATION, doc="max surge accel."
    )
    max_yaw_accel_deg: float = param(
        50.0, unit="deg/s^2", low=0.0, low_open=True, high=3600.0, doc="max yaw acceleration"
    )

    def to_params(self, where: str = "vehicle") -> VehicleParams:
        """The SI :class:`VehicleParams` (degrees converted to radians here only)."""
        return from_mapping(
            VehicleParams,
            {
                "robot_radius": self.robot_radius,
                "v_min": self.v_min,
                "v_max": self.v_max,
                "omega_max": math.radians(self.max_yaw_rate_deg),
                "a_v_max": self.a_v_max,
                "a_omega_max": math.radians(self.max_yaw_accel_deg),
            },
            where,
        )
