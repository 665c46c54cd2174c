"""The vehicle model's numba helpers that other packages call inside their own kernels.

The public face of :mod:`usvplan.vehicle._kinematics` (the exact arc of one step at
constant surge speed and yaw rate), read by the controllers' rollouts.

>>> round(float(sinc_half(0.0, 0.1)), 6)
1.0
"""

from __future__ import annotations

from usvplan.vehicle._kinematics import arc_advance, sinc_half

__all__ = ["arc_advance", "sinc_half"]
