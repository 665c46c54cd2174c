"""The timed-path critic: closeness in space-time to a :class:`TimedTracker`'s plan."""

from __future__ import annotations

import dataclasses

import numpy as np

from usvplan.control.dwa.critics import Critic, CriticContext
from usvplan.control.dwa.generator import Trajectories
from usvplan.control.tracking import TimedTracker
from usvplan.params import Params, param

__all__ = ["TimedPathCritic"]


class TimedPathCritic(Critic):
    """Closeness in space-time to a :class:`TimedTracker`'s timed path.

    A sample's score is ``1 / (1 + d / scale)``, ``d`` the mean distance [m] over the
    horizon between its trajectory and the timed path's points at the same times
    (from the control step's time ``ctx.t``): it rewards being where the plan
    is *when* the plan is there, so it slows for a wait and hurries when late. 1 for
    every sample while the tracker has no timed path. Built by the simulator with
    the tracker it reads (not from a registry spec).
    """

    name = "timed_path"

    @dataclasses.dataclass(frozen=True)
    class Params(Params):
        weight: float = param(2.0, low=0.0, doc="weight in Eq. 22")
        scale: float = param(0.2, unit="m", low=0.0, low_open=True, doc="distance scale")

    def __init__(self, params: Params, tracker: TimedTracker) -> None:
        super().__init__(params)
        self.tracker = tracker

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        tr = self.tracker
        if tr.times is None or traj.xs is None:
            return np.ones(traj.v.shape)
        at = ctx.t + traj.times
        px = np.interp(at, tr.times, tr.path[:, 0])
        py = np.interp(at, tr.times, tr.path[:, 1])
        d = np.hypot(traj.xs - px[:, None], traj.ys - py[:, None]).mean(axis=0)
        return 1.0 / (1.0 + d / self.params.scale)
