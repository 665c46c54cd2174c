"""The scenario's own DWA as a policy of a usvplan environment (through its action space)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["DWAPolicy"]


class DWAPolicy:
    """``action = policy(obs, info)``: the DWA's command at the env's decision, encoded.

    The DWA is the scenario's controller (``decision.controller``: the one the
    simulator plans, replans and relaxes margins for), fed the decision's own state and
    obstacle snapshot; its command goes back through the environment's continuous
    action space (:meth:`~usvplan.gym.envs.USVEnv.action_of`). Driven this way an
    environment reproduces ``usvplan.simulate`` of the same scenario and seed.
    """

    def __init__(self, env: Any) -> None:
        self.env = env.unwrapped
        if self.env.config["action"] != "continuous":
            raise ValueError("DWAPolicy: needs action 'continuous'")

    def __call__(self, observation: Any, info: dict[str, Any]) -> np.ndarray:
        """The action for the environment's present decision."""
        d = self.env.decision
        return self.env.action_of(d.controller.compute(d.state, d.snapshot, d.t))
