"""Gymnasium environments of usvplan (extra ``gym``): importing this module registers them.

* ``usvplan/Navigate-v0`` (:class:`~usvplan.gym.envs.NavigateEnv`): a generated clutter
  world per reset (or any scenario: ``config={"scenario": ...}``), lidar observation;
* ``usvplan/Traffic-v0`` (:class:`~usvplan.gym.envs.TrafficEnv`): a world of crossing
  movers, as vessels, kinematics of the nearest 5, COLREGs terms in the reward.

:class:`~usvplan.gym.policy.DWAPolicy` drives an environment with the scenario's own
DWA through the action space. Spaces, reward and configuration: :mod:`usvplan.gym.envs`.

Examples
--------
>>> import gymnasium
>>> import usvplan.gym
>>> env = gymnasium.make("usvplan/Navigate-v0")
>>> obs, info = env.reset(seed=3)
>>> obs.shape, env.action_space.shape
((36,), (2,))
>>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
>>> round(info["t"], 3), terminated, truncated
(0.1, False, False)
"""

from __future__ import annotations

import gymnasium

from usvplan.gym.envs import NavigateEnv, TrafficEnv, USVEnv
from usvplan.gym.policy import DWAPolicy

__all__ = ["ENV_IDS", "DWAPolicy", "NavigateEnv", "TrafficEnv", "USVEnv"]

ENV_IDS = ("usvplan/Navigate-v0", "usvplan/Traffic-v0")
"""Every environment this module registers."""

for _id, _entry in zip(ENV_IDS, ("NavigateEnv", "TrafficEnv"), strict=True):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=f"usvplan.gym.envs:{_entry}")
