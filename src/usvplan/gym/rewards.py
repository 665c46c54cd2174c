"""The reward of the usvplan environments (weights and terms: :mod:`usvplan.gym.envs`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["Rewards"]


class Rewards:
    """Per-step reward of one episode: progress, time, proximity, ends, COLREGs terms."""

    def __init__(self, scenario: Any, weights: Mapping[str, float]) -> None:
        self.w = {k: float(v) for k, v in weights.items()}
        self.sc = scenario
        veh = scenario.vehicle
        self.step_length = veh.v_max * scenario.settings.control_dt  # [m] at full speed
        self.margin = max(scenario.dwa.safety_margin, 1e-9)
        self.vessels = [i for i, ob in enumerate(scenario.obstacles) if ob.vessel]
        self.lengths = np.array([scenario.obstacles[i].length for i in self.vessels])
        self.tracker = None
        if self.vessels:
            from usvplan.colregs.encounter import EncounterTracker

            self.tracker = EncounterTracker()

    def _goal_distance(self, state: Any) -> float:
        return math.hypot(self.sc.goal[0] - state.x, self.sc.goal[1] - state.y)

    def start(self, observed: Any) -> None:
        """Remember where the episode starts."""
        self.d_goal = self._goal_distance(observed[1])

    def _colregs(self, t: float, state: Any, snap: Any) -> float:
        from usvplan.colregs.domain import domain_axes, domain_distance
        from usvplan.colregs.encounter import Role

        pos = np.asarray(snap.positions, dtype=float)[self.vessels]
        vel = np.asarray(snap.velocities, dtype=float)[self.vessels]
        course, speed = np.arctan2(vel[:, 1], vel[:, 0]), np.hypot(vel[:, 0], vel[:, 1])
        own = np.array([state.x, state.y])
        depth = -domain_distance(own, pos, course, domain_axes(self.lengths, speed))
        inside = float(np.clip(depth / np.maximum(self.lengths, 1e-9), 0.0, 1.0).sum())
        self.tracker.update(t, (state.x, state.y, state.psi, max(state.u, 1e-3)),
                            self.vessels, pos, course, speed)  # fmt: skip
        give_way = any(
            (rec := self.tracker.active(i)) is not None and rec.role == Role.GIVE_WAY
            for i in self.vessels
        )
        port = max(state.r, 0.0) / self.sc.vehicle.omega_max if give_way else 0.0
        return self.w["domain"] * inside + self.w["port_turn"] * port

    def step(self, observed: Any, outcome: str) -> float:
        """The reward of the step that ended at ``observed`` (``outcome``: "" while running)."""
        t, state, snap = observed
        d = self._goal_distance(state)
        reward = self.w["progress"] * (self.d_goal - d) / self.step_length + self.w["time"]
        self.d_goal = d
        pos = np.asarray(snap.positions, dtype=float).reshape(-1, 2)
        if len(pos):
            gap = np.hypot(pos[:, 0] - state.x, pos[:, 1] - state.y) - snap.radii
            nearest = float(gap.min()) - self.sc.vehicle.robot_radius
            reward += self.w["proximity"] * max(0.0, 1.0 - nearest / self.margin)
        if self.tracker is not None:
            reward += self._colregs(t, state, snap)
        if outcome == "reached":
            reward += self.w["reached"]
        elif outcome == "collision":
            reward += self.w["collision"]
        return reward
