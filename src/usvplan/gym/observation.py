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

import numpy as np

__all__ = ["FEATURES", "kinematics", "lidar"]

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
    angles = state.psi + 2.0 * math.pi * np.arange(beams) / beams
    ux, uy = np.cos(angles), np.sin(angles)
    dist = np.full(beams, rng)
    step = 0.5 * grid.resolution
    s = np.arange(step, rng + step, step)
    px = state.x + ux[:, None] * s[None, :]
    py = state.y + uy[:, None] * s[None, :]
    col = np.floor((px - grid.origin[0]) / grid.resolution).astype(np.int64)
    row = np.floor((py - grid.origin[1]) / grid.resolution).astype(np.int64)
    inside = (col >= 0) & (col < grid.width) & (row >= 0) & (row < grid.height)
    blocked = ~inside  # outside the map is a wall
    blocked[inside] = grid.occupancy[row[inside], col[inside]]
    hit = blocked.any(axis=1)
    dist[hit] = s[np.argmax(blocked[hit], axis=1)]
    pos = np.asarray(snapshot.positions, dtype=float).reshape(-1, 2)
    if len(pos):  # ray-disc: |p + s u - c| = r, the smaller root ahead
        cx, cy = pos[:, 0] - state.x, pos[:, 1] - state.y
        along = ux[:, None] * cx + uy[:, None] * cy
        perp2 = cx**2 + cy**2 - along**2
        half = np.sqrt(np.maximum(snapshot.radii**2 - perp2, 0.0))
        enter = np.where((perp2 <= snapshot.radii**2) & (along + half > 0), along - half, np.inf)
        dist = np.minimum(dist, np.maximum(enter.min(axis=1), 0.0))
    return (np.minimum(dist, rng) / rng).astype(np.float32)
