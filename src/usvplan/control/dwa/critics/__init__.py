"""DWA critics (paper Eq. 22): independent scorers of whole trajectories, built by name.

A critic is one class: a frozen ``Params`` (with its ``weight``) and a
``score(ctx, traj)`` method that scores *every* sample's trajectory at once —
``traj`` is a :class:`~usvplan.control.dwa.generator.Trajectories` (arrays over the
``S`` samples, the trajectories themselves step-major), ``ctx`` a
:class:`CriticContext` (own state, look-ahead point, goal, path, the moving
obstacles' snapshot with velocities) — and returns an ``(S,)`` raw score, *higher
is better* and ``>= 0``, or ``-inf`` where the sample is inadmissible for this
critic (a veto; a critic that vetoes sets ``may_veto = True``). A critic that
needs another per-sample quantity computes it from ``traj.xs``/``traj.ys``/
``traj.times`` and ``ctx.obstacles`` itself: no kernel change. Register it with
one line in :data:`CRITICS` (or ``CRITICS.register`` from outside the package) and
list it in a scenario: ``dwa: {critics: [{type: heading,
weight: 1.0}, ...]}``.

The controller drops vetoed samples, divides every critic's scores by their sum
over the admissible samples (the usual normalisation of Eq. 22, which keeps ratios
and makes the weights scale-free) and adds them with the critics' weights:
``f = alpha*heading + beta*clearance + gamma*velocity + delta*time`` plus our
``progress`` and ``smoothness`` terms (the default set, :func:`paper_critics`).

* ``heading`` — alignment of the trajectory's final heading with the bearing from
  its end point to the look-ahead point on the global path: ``1 - |err| / pi``.
* ``clearance`` — the smallest gap between the hull disc and any obstacle (map and
  triggered moving obstacles) along the trajectory, capped at ``cap`` [m].
* ``velocity`` — ``v / v_max``.
* ``time`` — predicted time until the trajectory comes within the caution distance (the
  safety distance plus ``caution_margin``) of a triggered moving obstacle, capped at the
  horizon, divided by the horizon (static obstacles are left to ``clearance``).
* ``progress`` — how much closer the end point is to the look-ahead point than the
  start, shifted to ``[0, 1]`` (DWB's path/goal-distance critics in one).
* ``smoothness`` — closeness of the yaw rate to the present one (against chatter).
* ``path_dist``, ``path_align``, ``path_progress`` — distance to the global path,
  alignment with it and progress along it (DWB's PathDist, PathAlign, GoalDist;
  :mod:`usvplan.control.dwa.critics.path`; not in the default set).

Examples
--------
>>> import numpy as np
>>> ctx = CriticContext(
...     x=0.0, y=0.0, psi=0.0, target=np.array([1.0, 0.0]), v_max=1.0, horizon=2.0,
...     robot_radius=0.1, reach=2.0)
>>> t = Trajectories(v=np.array([1.0, 0.5]), omega=np.zeros(2),
...     end_pose=np.array([[2.0, 0.0, 0.0], [1.0, 1.0, -np.pi / 2]]),
...     gap=np.array([0.3, 2.0]), time_to_caution=np.array([2.0, 1.0]))
>>> HeadingCritic(HeadingCritic.Params()).score(ctx, t).tolist()
[0.0, 1.0]
>>> VelocityCritic(VelocityCritic.Params()).score(ctx, t).tolist()
[1.0, 0.5]
>>> ClearanceCritic(ClearanceCritic.Params(cap=1.0)).score(ctx, t).tolist()
[0.3, 1.0]
>>> TimeCritic(TimeCritic.Params()).score(ctx, t).tolist()
[1.0, 0.5]
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numba
import numpy as np

from usvplan.control.dwa.generator import Trajectories
from usvplan.params import Params, param
from usvplan.registry import Component, Registry
from usvplan.snapshot import ObstacleSnapshot

__all__ = [
    "CRITICS",
    "ClearanceCritic",
    "Critic",
    "CriticContext",
    "HeadingCritic",
    "ProgressCritic",
    "SmoothnessCritic",
    "TimeCritic",
    "VelocityCritic",
    "add_normalised",
    "best_sample",
    "build_critics",
    "choose_sample",
    "weighted",
]


@dataclasses.dataclass(frozen=True, eq=False)
class CriticContext:
    """What every critic may read besides the rollouts (SI units)."""

    x: float
    y: float
    psi: float
    target: np.ndarray  # look-ahead point on the global path [m]
    v_max: float
    horizon: float  # [s]
    robot_radius: float
    reach: float  # farthest a sample can travel over the horizon [m]
    r: float = 0.0  # present yaw rate [rad/s]
    omega_max: float = 0.0  # [rad/s]
    # > 0 when the target is the goal: a trajectory ending this close to it [m] has
    # arrived (the rollout stops there), so its heading no longer matters
    goal_tolerance: float = 0.0
    u: float = 0.0  # present surge speed [m/s]
    goal: np.ndarray | None = None  # last point of the global path [m]
    path: np.ndarray | None = None  # (N, 2) the global path being followed [m]
    obstacles: ObstacleSnapshot | None = None  # the moving obstacles seen now
    triggered: np.ndarray | None = None  # (m,) bool: obstacles the DWA reacts to
    t: float = 0.0  # time of this control step [s] (a snapshot's own t may be older)
    # what the critics of one control step share (e.g. the path critics' one projection);
    # it lives as long as this context, so nothing is kept across steps or controllers
    memo: dict[str, Any] = dataclasses.field(default_factory=dict)


def weighted(default: float) -> type[Params]:
    """A critic's ``Params`` with only its ``weight`` in Eq. 22, ``default`` by default."""

    @dataclasses.dataclass(frozen=True)
    class WeightParams(Params):
        weight: float = param(default, low=0.0, doc="weight in Eq. 22")

    return WeightParams


class Critic(Component):
    """Base class: ``prepare`` once per control step, then ``score`` the samples.

    A subclass sets ``name``, may declare its own ``Params`` (keep a ``weight``
    field; :func:`weighted` makes one with the weight alone) and implements
    :meth:`score`.
    """

    # True if score() may return -inf (a veto): only then does the controller look
    may_veto: ClassVar[bool] = False
    Params = weighted(1.0)

    @property
    def weight(self) -> float:
        """Weight of the normalised score."""
        return self.params.weight

    def prepare(self, ctx: CriticContext) -> None:
        """Hook called once per control step before :meth:`score` (default: nothing)."""

    def reset(self) -> None:
        """Forget what was learnt over a run (default: nothing is kept; a critic that keeps
        state, e.g. the COLREGs critic's encounters, clears it here)."""

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        """Raw score per sample, ``>= 0``, higher is better; ``-inf``: inadmissible."""
        raise NotImplementedError


class HeadingCritic(Critic):
    """Alignment of the final heading with the bearing to the look-ahead point."""

    name = "heading"

    Params = weighted(1.0)

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        return _heading(
            traj.end_pose, float(ctx.target[0]), float(ctx.target[1]), ctx.goal_tolerance
        )


class ClearanceCritic(Critic):
    """Smallest hull-obstacle gap along the trajectory, capped."""

    name = "clearance"

    @dataclasses.dataclass(frozen=True)
    class Params(Params):
        weight: float = param(0.3, low=0.0, doc="weight in Eq. 22")
        cap: float = param(1.0, unit="m", low=0.0, low_open=True, doc="gaps above count as cap")

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        return _clip(traj.gap, 1.0, 0.0, self.params.cap)


class VelocityCritic(Critic):
    """Forward speed ``v / v_max``."""

    name = "velocity"

    Params = weighted(0.4)

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        return _clip(traj.v, 1.0 / ctx.v_max, 0.0, 1.0)


class TimeCritic(Critic):
    """Predicted time to the caution distance of a triggered moving obstacle, over the horizon."""

    name = "time"

    Params = weighted(0.3)

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        return _clip(traj.time_to_caution, 1.0 / ctx.horizon, 0.0, 1.0)


class SmoothnessCritic(Critic):
    """Closeness of the yaw rate to the present one: ``1 - |w - r| / (2 omega_max)``.

    Damps the left-right chatter of a pure heading critic next to an obstacle
    (the role of DWB's oscillation critic).
    """

    name = "smoothness"

    Params = weighted(0.2)

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        if ctx.omega_max <= 0.0:
            return np.ones(traj.omega.shape)
        return _smooth(traj.omega, ctx.r, ctx.omega_max)


class ProgressCritic(Critic):
    """Approach of the end point to the look-ahead point, in ``[0, 1]``."""

    name = "progress"

    Params = weighted(0.5)

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        if ctx.reach <= 0.0:
            return np.full(traj.v.shape, 0.5)
        d0 = math.hypot(ctx.target[0] - ctx.x, ctx.target[1] - ctx.y)
        return _progress(traj.end_pose, float(ctx.target[0]), float(ctx.target[1]), d0, ctx.reach)


# -- numba loops (a control step scores a few hundred samples) ----------------------
@numba.njit(cache=True, inline="always")
def _wrap(a: float) -> float:
    """``a`` [rad] wrapped into ``[-pi, pi)`` (a few turns at most: no ``%``, which is slow)."""
    while a >= math.pi:
        a -= 2.0 * math.pi
    while a < -math.pi:
        a += 2.0 * math.pi
    return a


@numba.njit(cache=True)
def _heading(end_pose: np.ndarray, tx: float, ty: float, arrived: float) -> np.ndarray:
    out = np.empty(end_pose.shape[0])
    arrived2 = max(arrived * arrived, 1e-18)
    for i in range(end_pose.shape[0]):
        dx, dy = tx - end_pose[i, 0], ty - end_pose[i, 1]
        if dx * dx + dy * dy <= arrived2:
            out[i] = 1.0
            continue
        out[i] = 1.0 - abs(_wrap(math.atan2(dy, dx) - end_pose[i, 2])) / math.pi
    return out


@numba.njit(cache=True)
def _clip(values: np.ndarray, scale: float, lo: float, hi: float) -> np.ndarray:
    out = np.empty(values.shape[0])
    for i in range(values.shape[0]):
        out[i] = min(max(values[i] * scale, lo), hi)
    return out


@numba.njit(cache=True)
def _smooth(ws: np.ndarray, r: float, omega_max: float) -> np.ndarray:
    out = np.empty(ws.shape[0])
    for i in range(ws.shape[0]):
        out[i] = min(max(1.0 - abs(ws[i] - r) / (2.0 * omega_max), 0.0), 1.0)
    return out


@numba.njit(cache=True)
def _progress(end_pose: np.ndarray, tx: float, ty: float, d0: float, reach: float) -> np.ndarray:
    out = np.empty(end_pose.shape[0])
    for i in range(end_pose.shape[0]):
        dx, dy = tx - end_pose[i, 0], ty - end_pose[i, 1]
        d1 = math.sqrt(dx * dx + dy * dy)  # (math.hypot guards overflow: slower)
        out[i] = min(max((d0 - d1 + reach) / (2.0 * reach), 0.0), 1.0)
    return out


CRITICS = Registry(
    "critic",
    {
        "clearance": "usvplan.control.dwa.critics:ClearanceCritic",
        "colregs": "usvplan.control.dwa.critics.colregs:ColregsCritic",
        "heading": "usvplan.control.dwa.critics:HeadingCritic",
        "path_align": "usvplan.control.dwa.critics.path:PathAlignCritic",
        "path_dist": "usvplan.control.dwa.critics.path:PathDistCritic",
        "path_progress": "usvplan.control.dwa.critics.path:PathProgressCritic",
        "progress": "usvplan.control.dwa.critics:ProgressCritic",
        "smoothness": "usvplan.control.dwa.critics:SmoothnessCritic",
        "time": "usvplan.control.dwa.critics:TimeCritic",
        "velocity": "usvplan.control.dwa.critics:VelocityCritic",
    },
)


def build_critics(
    specs: Sequence[Mapping[str, Any] | str | Critic], where: str = "dwa.critics"
) -> list[Critic]:
    """Critics from :data:`~usvplan.control.dwa.critics.CRITICS` specs (or ready instances)."""
    return [
        spec if isinstance(spec, Critic) else CRITICS.make(spec, where=f"{where}[{i}]")
        for i, spec in enumerate(specs)
    ]


@numba.njit(cache=True)
def add_normalised(total: np.ndarray, raw: np.ndarray, weight: float, keep: np.ndarray) -> None:
    """``total += weight * raw / sum(raw)`` over the ``keep`` samples (Eq. 22's
    normalisation); nothing if the sum is 0."""
    s = 0.0
    for i in range(raw.shape[0]):
        if keep[i]:
            s += raw[i]
    if s > 0.0:
        f = weight / s
        for i in range(raw.shape[0]):
            if keep[i]:
                total[i] += f * raw[i]


@numba.njit(cache=True)
def best_sample(total: np.ndarray, keep: np.ndarray) -> int:
    """Index of the highest ``total`` among ``keep`` (first maximum: lowest index)."""
    best, best_v = -1, -np.inf
    for i in range(total.shape[0]):
        if keep[i] and (best < 0 or total[i] > best_v):
            best, best_v = i, total[i]
    return best


def choose_sample(
    critics: Sequence[Critic],
    ctx: CriticContext,
    traj: Any,
    admissible: np.ndarray,
    prepare: bool = True,
) -> tuple[int, float]:
    """Eq. 22: the best ``admissible`` trajectory of ``traj`` by the weighted critics,
    each normalised by its sum over the samples kept; a critic that may veto drops
    the samples it scores ``-inf``. Returns ``(index, score)``, ``(-1, -inf)`` when
    every sample is vetoed; ties go to the lowest index. ``prepare=False``: the
    critics were prepared for ``ctx`` already (``critics.step.StepCritics``)."""
    scores = []
    keep = admissible
    for critic in critics:
        if critic.weight == 0.0:
            continue
        if prepare:
            critic.prepare(ctx)
        raw = np.asarray(critic.score(ctx, traj), dtype=np.float64)
        if critic.may_veto:
            keep = keep & (raw > -np.inf)
        scores.append((raw, critic.weight))
    total = np.zeros(traj.v.size)
    for raw, weight in scores:
        add_normalised(total, raw, weight, keep)
    k = best_sample(total, keep)
    return k, (float(total[k]) if k >= 0 else -math.inf)
