"""The critics of one control step, prepared once, asked by the choice and the fallbacks.

The DWA's normal choice (:func:`~usvplan.control.dwa.critics.choose_sample`) drops the
samples a critic vetoes (``-inf``: e.g. a turn to port that the COLREGs forbid, own
hull entering a ship domain). The fallbacks — escape manoeuvres
(:mod:`usvplan.control.dwa.recovery.escapes`) and the last resorts
(:mod:`usvplan.control.dwa.recovery.fallbacks`) — choose among options of their own;
:meth:`StepCritics.vetoed` tells them which of those the critics veto, so that they
keep the vetoes whenever an option that keeps them also avoids a collision. The
critics are prepared (:meth:`~usvplan.control.dwa.critics.Critic.prepare`) once per
step, on first use: a step that asks no critic prepares none (as before).

Examples
--------
No critic may veto: nothing is vetoed and nothing is prepared.

>>> import numpy as np
>>> from usvplan.control.dwa.critics import CriticContext, build_critics
>>> from usvplan.control.dwa.generator import Trajectories
>>> ctx = CriticContext(x=0.0, y=0.0, psi=0.0, target=np.array([1.0, 0.0]), v_max=1.0,
...     horizon=2.0, robot_radius=0.1, reach=2.0)
>>> step = StepCritics(build_critics(["heading", "velocity"]), ctx)
>>> t = Trajectories(v=np.ones(2), omega=np.zeros(2), end_pose=np.zeros((2, 3)),
...     gap=np.ones(2), time_to_caution=np.ones(2))
>>> step.may_veto, step.vetoed(t).tolist()
(False, [False, False])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from usvplan.control.dwa.critics import Critic, CriticContext, choose_sample
from usvplan.control.dwa.generator import Trajectories

__all__ = ["StepCritics"]


class StepCritics:
    """``critics`` for the control step of ``ctx`` (module docs)."""

    def __init__(self, critics: Sequence[Critic], ctx: CriticContext) -> None:
        self.critics = list(critics)
        self.ctx = ctx
        self._prepared = False
        # the critics that may veto and count (a weight of 0 leaves a critic out of
        # Eq. 22 altogether, its vetoes too: as in choose_sample)
        self._vetoing = [c for c in self.critics if c.may_veto and c.weight != 0.0]

    @property
    def may_veto(self) -> bool:
        """Whether some critic of the step may veto."""
        return bool(self._vetoing)

    def _prepare(self) -> None:
        if not self._prepared:
            for critic in self.critics:
                if critic.weight != 0.0:
                    critic.prepare(self.ctx)
            self._prepared = True

    def choose(self, traj: Trajectories, admissible: np.ndarray) -> tuple[int, float]:
        """The best admissible sample by the weighted critics (``choose_sample``)."""
        self._prepare()
        return choose_sample(self.critics, self.ctx, traj, admissible, prepare=False)

    def vetoed(self, traj: Trajectories) -> np.ndarray:
        """``(S,)`` bool: the trajectories some critic vetoes (scores ``-inf``)."""
        out = np.zeros(traj.v.shape[0], dtype=bool)
        if not self._vetoing:
            return out
        self._prepare()
        for critic in self._vetoing:
            out |= np.asarray(critic.score(self.ctx, traj), dtype=np.float64) == -np.inf
        return out
