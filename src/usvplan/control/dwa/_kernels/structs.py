"""The structures the DWA's numba kernels take and return (namedtuples of arrays).

numba compiles a ``NamedTuple`` of arrays and scalars as one argument, so a kernel
takes a few of these instead of dozens of positional arguments, and its outputs
are read by name. Scalars must be given as ``float`` / ``int`` / ``bool`` exactly
(one compiled signature).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "KernelLimits",
    "ObstacleArrays",
    "RolloutResult",
    "RolloutSetup",
    "SampleSet",
    "Screening",
]


class SampleSet(NamedTuple):
    """The (speed, yaw rate) samples of one control step, ``S`` of them.

    Sample ``i`` starts at surge speed ``surge[i]`` [m/s] and holds yaw rate
    ``yaw_rate[i]`` [rad/s]; its speed grows by ``accel[i]`` [m/s^2] up to ``v_top``
    [m/s] (``accel = 0``: constant speed).
    """

    surge: np.ndarray
    yaw_rate: np.ndarray
    accel: np.ndarray
    v_top: float


class RolloutSetup(NamedTuple):
    """Start pose, water current, goal disc and time grid of one rollout."""

    x0: float  # [m]
    y0: float  # [m]
    psi0: float  # [rad]
    drift_x: float  # water current [m/s]
    drift_y: float
    goal_x: float  # [m]
    goal_y: float
    goal_tolerance: float  # [m]; <= 0: no goal stop
    dt: float  # [s]
    n_steps: int
    horizon: float  # [s], n_steps * dt as the parameters give it


class KernelLimits(NamedTuple):
    """Caps, margins and accelerations the rollout measures against (metres, hull centre)."""

    gap_cap: float  # gaps above change nothing
    clear_cap: float  # the clearance critic's cap plus the hull radius
    va_moving: bool  # V_a (Eq. 18) counts the moving obstacles too
    a_v_max: float  # [m/s^2]
    a_omega_max: float  # [rad/s^2]
    static_margin: float  # hull + margin kept from the map
    static_present: float  # present distance to the map ("no closer than now")
    hull: float  # robot radius


class ObstacleArrays(NamedTuple):
    """The moving obstacles as one structure of arrays (``m`` of them).

    ``pos``/``vel`` (m, 2) [m, m/s], ``radius`` and ``speed`` (m,); ``margin`` (hull
    centre to rim kept), ``present`` (distance now), ``caution`` (caution distance);
    ``active``: can matter within reach; ``in_range``: inside the sensing range.
    ``trigger_dist``: the present motion's closest approach below which an obstacle
    is triggered. ``track`` (K + 1, m, 2) [m]: the predicted centres at the rollout
    steps (row 0 = ``pos``; any predictor, :mod:`usvplan.prediction.predictors`);
    ``growth`` [m/s]: the predicted discs' radii grow by ``growth * t``.
    """

    pos: np.ndarray
    vel: np.ndarray
    radius: np.ndarray
    speed: np.ndarray
    margin: np.ndarray
    present: np.ndarray
    caution: np.ndarray
    active: np.ndarray
    in_range: np.ndarray
    trigger_dist: float
    track: np.ndarray
    growth: float


class RolloutResult(NamedTuple):
    """What :func:`~usvplan.control.dwa._kernels.rollout.rollout` measures (``S`` samples,
    ``m`` obstacles).

    ``xs``/``ys`` are the trajectories step-major ``(n_steps + 1, S)`` [m] (row 0 is
    the start); ``end_step`` the last step that happens (goal stop or first contact).
    Step ``n_steps + 1`` means "never".
    """

    triggered: np.ndarray  # (m,) bool
    min_dyn0: np.ndarray  # (m,) the present motion's closest approach to each rim [m]
    min_static: np.ndarray  # (S,) least centre distance to the map [m]
    min_gap: np.ndarray  # (S,) the same over the map and the triggered obstacles [m]
    collide_step: np.ndarray  # (S,) first step inside any threshold
    static_step: np.ndarray  # (S,) first step inside the map's threshold
    caution_step: np.ndarray  # (S,) first step within a caution distance
    end_pose: np.ndarray  # (S, 3) x, y [m], psi [rad] at end_step
    end_step: np.ndarray  # (S,)
    xs: np.ndarray
    ys: np.ndarray
    gap: np.ndarray  # (S,) least hull gap to the map or a triggered obstacle [m], >= 0
    feasible: np.ndarray  # (S,) bool: no contact over the horizon
    admissible: np.ndarray  # (S,) bool: feasible and within V_a (Eq. 18-19)
    time_to_caution: np.ndarray  # (S,) first time within a caution distance [s], <= horizon


class Screening(NamedTuple):
    """Per sample: hull gap [m], feasibility, V_a admissibility, time to caution [s]
    (the last four of a :class:`RolloutResult`, measured in the same kernel call)."""

    gap: np.ndarray
    feasible: np.ndarray
    admissible: np.ndarray
    time_to_caution: np.ndarray
