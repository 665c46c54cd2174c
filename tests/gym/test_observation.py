"""The compiled lidar against the array version it replaced; the tracker's progress-only step."""

from __future__ import annotations

import math
from types import SimpleNamespace as NS

import numpy as np

from usvplan.control.tracking import PathTracker
from usvplan.gym.observation import Lidar, lidar
from usvplan.worlds.clutter import clutter_world


def array_lidar(state, grid, snapshot, beams, rng):
    """The lidar as main at 3ac0a43 computed it: every half-cell sample of every ray."""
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
    blocked = ~inside
    blocked[inside] = grid.occupancy[row[inside], col[inside]]
    hit = blocked.any(axis=1)
    dist[hit] = s[np.argmax(blocked[hit], axis=1)]
    pos = np.asarray(snapshot.positions, dtype=float).reshape(-1, 2)
    if len(pos):
        cx, cy = pos[:, 0] - state.x, pos[:, 1] - state.y
        along = ux[:, None] * cx + uy[:, None] * cy
        perp2 = cx**2 + cy**2 - along**2
        half = np.sqrt(np.maximum(snapshot.radii**2 - perp2, 0.0))
        enter = np.where((perp2 <= snapshot.radii**2) & (along + half > 0), along - half, np.inf)
        dist = np.minimum(dist, np.maximum(enter.min(axis=1), 0.0))
    return (np.minimum(dist, rng) / rng).astype(np.float32)


def test_lidar_equals_the_array_version_bit_for_bit():
    # exact, not close: the compiled rays skip only samples the clearance field proves
    # free and compute every sample they look at with the array version's arithmetic
    rng = np.random.default_rng(1)
    grid = clutter_world(rng).grid
    for k in range(400):
        state = NS(x=rng.uniform(-1, 13), y=rng.uniform(-1, 5.5), psi=rng.uniform(-7, 7))
        n = int(rng.integers(0, 6))
        snap = NS(positions=rng.uniform(0, 12, (n, 2)), radii=rng.uniform(0.05, 1.5, n))
        if k % 3 == 0:  # discs around the vessel, some over it
            snap.positions[:] = np.array([state.x, state.y]) + rng.normal(0, 1, (n, 2))
        beams, reach = int(rng.integers(1, 64)), float(rng.uniform(0.5, 8))
        expected = array_lidar(state, grid, snap, beams, reach)
        got = lidar(state, grid, snap, beams, reach)
        assert got.dtype == np.float32
        np.testing.assert_array_equal(got, expected, err_msg=f"case {k}")


def test_lidar_output_is_not_overwritten_by_the_next_call():
    grid = clutter_world(np.random.default_rng(2)).grid
    none = NS(positions=np.zeros((0, 2)), radii=np.zeros(0))
    cast = Lidar(grid, 8, 5.0)
    first = cast(NS(x=1.0, y=2.25, psi=0.0), none)
    kept = first.copy()
    cast(NS(x=6.0, y=1.0, psi=1.0), none)
    np.testing.assert_array_equal(first, kept)


def test_advance_moves_the_progress_as_lookahead_point_does():
    grid = clutter_world(np.random.default_rng(3)).grid
    path = np.array([[1.0, 2.25], [4.0, 1.0], [7.0, 3.5], [11.0, 2.25]])
    full = PathTracker(grid, ahead=2.25, visible=True, need=0.3)
    quick = PathTracker(grid, ahead=2.25, visible=True, need=0.3)
    full.reset(path)
    quick.reset(path)
    rng = np.random.default_rng(4)
    for x in np.linspace(1.0, 11.0, 80):
        y = float(np.interp(x, path[:, 0], path[:, 1]) + rng.normal(0.0, 0.2))
        full.lookahead_point(x, y)
        quick.advance(x, y)
        assert quick.index == full.index
        assert quick.remaining == full.remaining
