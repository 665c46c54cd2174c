"""Observations of the usvplan environments: kinematics of the nearest obstacles, or lidar.

``kinematics`` (as HighwayEnv's ``Kinematics``): a ``(1 + K, 7)`` float32 array in
[-1, 1], everything in the vessel's body frame (x forward, y to port):

* row 0, own ship: ``[1, u / v_max, r / omega_max, goal_x / R, goal_y / R,
  clearance / R, 0]`` — surge, yaw rate, the goal's position and the hull's gap to
  the map;
* rows 1..K, the K nearest obstacles by hull gap, nearest first: ``[1, x / R, y / R,
  vx / (2 v_max), vy / (2 v_max), radius / R, gap / R]`` (relative position and
  velocity, the obstacle's radius and its hull-to-hull gap); an absent one is a row of
  zeros.

``R`` is the observation range [m] (``obs_range``); every value is clipped to [-1, 1].

``lidar``: a ``(beams,)`` float32 array in [0, 1], the distance along each of
``beams`` rays (evenly spaced from dead ahead, counter-clockwise) to the map or to a
moving disc, over ``R`` (1: nothing within range). The map is sampled along the ray
every half cell; the discs are hit exactly.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

__all__ = ["FEATURES", "Lidar", "kinematics", "lidar"]

FEATURES = 7
"""Columns of the kinematics observation."""


def _body(dx: np.ndarray, dy: np.ndarray, psi: float) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(psi), math.sin(psi)
    return c * dx + s * dy, -s * dx + c * dy


def kinematics(
    state: Any, goal: np.ndarray, snapshot: Any, clearance: float, limits: Any, k: int, rng: float
) -> np.ndarray:
    """The kinematics observation (module docs) of own ``state`` and ``snapshot``.

    >>> from types import SimpleNamespace as NS
    >>> own = NS(x=0.0, y=0.0, psi=math.pi / 2, u=1.0, r=0.0)
    >>> snap = NS(positions=np.array([[0.0, 5.0]]), velocities=np.array([[0.0, -1.0]]),
    ...           radii=np.array([1.0]))
    >>> obs = kinematics(own, np.array([10.0, 0.0]), snap, 2.0,
    ...                  NS(v_max=1.0, omega_max=1.0, robot_radius=0.5), 2, 10.0)
    >>> (obs[0].astype(float).round(3) + 0.0).tolist()
    [1.0, 1.0, 0.0, 0.0, -1.0, 0.2, 0.0]
    >>> (obs[1].astype(float).round(3) + 0.0).tolist()  # 5 m ahead, closing at 2 m/s
    [1.0, 0.5, 0.0, -1.0, 0.0, 0.1, 0.35]
    >>> obs[2].tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    out = np.zeros((1 + k, FEATURES), dtype=np.float32)
    gx, gy = _body(goal[0] - state.x, goal[1] - state.y, state.psi)
    out[0] = (1.0, state.u / limits.v_max, state.r / limits.omega_max, gx / rng, gy / rng,
              clearance / rng, 0.0)  # fmt: skip
    pos = np.asarray(snapshot.positions, dtype=float).reshape(-1, 2)
    if len(pos) and k:
        dx, dy = pos[:, 0] - state.x, pos[:, 1] - state.y
        gap = np.hypot(dx, dy) - snapshot.radii - limits.robot_radius
        near = np.argsort(gap, kind="stable")[:k]
        bx, by = _body(dx[near], dy[near], state.psi)
        own_v = np.array([state.u * math.cos(state.psi), state.u * math.sin(state.psi)])
        rel = np.asarray(snapshot.velocities, dtype=float).reshape(-1, 2)[near] - own_v
        vx, vy = _body(rel[:, 0], rel[:, 1], state.psi)
        v_scale = 2.0 * limits.v_max
        radius = snapshot.radii[near]
        rows = np.column_stack([np.ones(len(near)), bx / rng, by / rng, vx / v_scale,
                                vy / v_scale, radius / rng, gap[near] / rng])  # fmt: skip
        out[1 : 1 + len(near)] = rows
    return np.clip(out, -1.0, 1.0)


class Lidar:
    """The lidar observation (module docs) on one map, its rays' directions and samples
    laid out once (an environment builds one per episode and calls it every step).

    Parameters
    ----------
    grid : GridMap
        The map the rays sample (every half cell; outside it is a wall).
    beams : int
        Rays, evenly spaced from dead ahead, counter-clockwise.
    rng : float
        Range [m]; the observation is the distance over it.
    """

    def __init__(self, grid: Any, beams: int, rng: float) -> None:
        self.offsets = 2.0 * math.pi * np.arange(beams) / beams  # [rad] from the heading
        step = 0.5 * grid.resolution
        self.samples = np.arange(step, rng + step, step)  # [m] along a ray
        self.view = grid.kernel_view
        self.rng = float(rng)
        self.out = np.empty(beams, dtype=np.float32)

    def __call__(self, state: Any, snapshot: Any) -> np.ndarray:
        """The ``(beams,)`` float32 observation of own ``state`` among ``snapshot``'s discs."""
        angles = state.psi + self.offsets
        pos = np.asarray(snapshot.positions, dtype=float).reshape(-1, 2)
        radii = np.asarray(snapshot.radii, dtype=float).reshape(-1)
        v = self.view  # its arrays one by one: a named tuple costs numba ~4 us to dispatch
        _rays(v.occupancy, v.field, v.origin_x, v.origin_y, v.resolution, float(state.x),
              float(state.y), np.cos(angles), np.sin(angles), self.samples, pos, radii,
              self.rng, self.out)  # fmt: skip
        return self.out.copy()  # the caller may keep it; the buffer is refilled next step


# A point's distance to the map is at least its cell centre's less half the cell's
# diagonal (the distance is 1-Lipschitz); a little more than sqrt(1/2) [cells].
_HALF_DIAGONAL = 0.7072


@numba.njit(cache=True)
def _rays(occ: np.ndarray, field: np.ndarray, origin_x: float, origin_y: float, res: float,
          x: float, y: float, ux: np.ndarray, uy: np.ndarray, samples: np.ndarray,
          pos: np.ndarray, radii: np.ndarray, rng: float, out: np.ndarray) -> None:  # fmt: skip
    """Fill ``out`` with each ray's first blocked sample, or disc entry, over ``rng``.

    A ray's samples are those of the array version (every half cell), each placed and
    looked up with the same arithmetic, so the first blocked one is the same; the
    samples that the map's clearance at the last one (``field`` [cells], less half a
    cell's diagonal and 1 nm for rounding) shows to be in open water are passed over.
    """
    h, w = occ.shape
    n = samples.shape[0]
    spacing = samples[1] - samples[0] if n > 1 else 1.0
    for b in range(ux.shape[0]):
        dist = rng
        k = 0
        while k < n:
            col = math.floor((x + ux[b] * samples[k] - origin_x) / res)
            row = math.floor((y + uy[b] * samples[k] - origin_y) / res)
            if col < 0 or col >= w or row < 0 or row >= h or occ[row, col]:
                dist = samples[k]  # outside the map is a wall
                break
            reach = samples[k] + (field[row, col] - _HALF_DIAGONAL) * res - 1e-9
            k = _first_at(samples, k + 1, reach, spacing)
        enter = math.inf  # ray-disc: |p + s u - c| = r, the smaller root ahead
        for i in range(pos.shape[0]):
            cx, cy = pos[i, 0] - x, pos[i, 1] - y
            along = ux[b] * cx + uy[b] * cy
            perp2 = cx * cx + cy * cy - along * along
            r2 = radii[i] * radii[i]
            half = math.sqrt(max(r2 - perp2, 0.0))
            if perp2 <= r2 and along + half > 0.0:
                enter = min(enter, along - half)
        dist = min(dist, max(enter, 0.0))
        out[b] = min(dist, rng) / rng


@numba.njit(cache=True, inline="always")
def _first_at(samples: np.ndarray, k: int, reach: float, spacing: float) -> int:
    """The first index from ``k`` on whose sample is at least ``reach`` (``len`` if none):
    guessed from the even ``spacing``, then settled by comparing the samples themselves."""
    n = samples.shape[0]
    j = min(max(k, int((reach - samples[0]) / spacing)), n)
    while j < n and samples[j] < reach:
        j += 1
    while j > k and samples[j - 1] >= reach:
        j -= 1
    return j


def lidar(state: Any, grid: Any, snapshot: Any, beams: int, rng: float) -> np.ndarray:
    """The lidar observation (module docs): ``(beams,)`` distances over ``rng`` [m].

    >>> from types import SimpleNamespace as NS
    >>> from usvplan.maps.grid import GridMap
    >>> grid = GridMap(np.zeros((20, 20), bool), resolution=1.0)
    >>> snap = NS(positions=np.array([[5.0, 12.0]]), radii=np.array([1.0]))
    >>> lidar(NS(x=5.0, y=5.0, psi=0.0), grid, snap, 4, 8.0).astype(float).round(4).tolist()
    [1.0, 0.75, 0.6875, 0.6875]

    (East: the wall 15 m off, beyond the range; north: the disc, exactly; west and south:
    the map's edge 5 m off, found at the first half-cell sample past it.)
    """
    return Lidar(grid, beams, rng)(state, snapshot)
