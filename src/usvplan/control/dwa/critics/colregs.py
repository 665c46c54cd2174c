"""The COLREGs critic of the DWA (issue 13): :func:`~usvplan.colregs.cost.colregs_cost`
as a member of :data:`~usvplan.control.dwa.critics.CRITICS` (name ``colregs``).

It is a critic with state: an :class:`~usvplan.colregs.encounter.EncounterTracker`
kept across control steps, so that an encounter is classified once, when it starts
(type, own role, own course then) and that classification holds — with hysteresis —
until the vessels are past and clear. Each step:

* :meth:`ColregsCritic.prepare` takes the vessels of the obstacle snapshot
  (``kind: vessel`` obstacles: positions, velocities, hull ``length``/``beam``; the
  heading of a vessel is its direction of motion) and advances the tracker to the
  snapshot's time ``t`` with own pose and surge speed;
* :meth:`ColregsCritic.score` hands every sample's trajectory (all rollout steps but
  the start) to :func:`~usvplan.colregs.cost.colregs_cost` and returns
  ``1 / (1 + cost)`` — higher is better, in ``(0, 1]`` — and ``-inf`` (a veto) where
  the cost is ``inf``: own hull entering a vessel's ship domain, or a turn to port
  that rules 14, 15 and 17(c) forbid.

A crossing give-way encounter also holds the port veto after the tracker has ended
it, until own ship has crossed the other vessel's track (astern of it, as the cost
makes it): turning back to the route before that would cut toward the track the
rule tells own ship to cross astern (rule 15; the judge checks the same). A head-on
or crossing stand-on encounter holds it until the target is abaft own beam with the
range opening: a starboard turn ends such an encounter early (TCPA < 0), and the turn
back to the route would close the range again to port (rules 14(a), 17(c)).
The tracker judges the risk of collision at own top speed (``max(u, v_max)``).

Plain discs (obstacles without ``kind: vessel``) are not vessels: the DWA's disc
screening keeps clear of them and this critic ignores them. The parameters are the
cost's (:class:`~usvplan.colregs.cost.CostParams`, own hull included), the
classification's (:class:`~usvplan.colregs.encounter.ColregsParams`) and ``weight``.

Examples
--------
A head-on vessel 100 m ahead: the straight-on and port samples are vetoed or cost
more than the starboard one.

>>> import numpy as np
>>> from usvplan.control.dwa.critics import CRITICS, CriticContext
>>> from usvplan.control.dwa.generator import Trajectories
>>> from usvplan.snapshot import ObstacleSnapshot
>>> snap = ObstacleSnapshot(np.array([[0.0, 100.0]]), np.array([[0.0, -2.0]]),
...     np.array([5.0]), np.array([True]), np.array([10.0]), np.array([3.0]), t=0.0)
>>> ctx = CriticContext(x=0.0, y=0.0, psi=np.pi / 2, target=np.array([0.0, 40.0]),
...     v_max=2.0, horizon=10.0, robot_radius=2.0, reach=20.0, u=2.0, obstacles=snap)
>>> times = np.linspace(0.0, 10.0, 21)
>>> omega = np.radians([0.0, -10.0, 10.0])  # straight, starboard, port
>>> psi = np.pi / 2 + times[:, None] * omega[None]
>>> xs = np.cumsum(2.0 * 0.5 * np.cos(psi), axis=0) - 2.0 * 0.5 * np.cos(psi[:1])
>>> ys = np.cumsum(2.0 * 0.5 * np.sin(psi), axis=0) - 2.0 * 0.5 * np.sin(psi[:1])
>>> traj = Trajectories(v=np.full(3, 2.0), omega=omega, end_pose=np.zeros((3, 3)),
...     gap=np.full(3, 50.0), time_to_caution=np.full(3, 10.0), xs=xs, ys=ys,
...     times=times, psi0=np.pi / 2)
>>> critic = CRITICS.make({"type": "colregs", "own_length": 4.0, "own_beam": 1.5})
>>> critic.prepare(ctx)
>>> s = critic.score(ctx, traj)
>>> bool(s[1] > s[0]), bool(s[2] == -np.inf)
(True, True)
>>> [r.kind.name for r in critic.tracker.records]
['HEAD_ON']
"""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import numpy as np

from usvplan.colregs.cost import CostParams, Encounters, Targets, colregs_cost, turn_along
from usvplan.colregs.encounter import ColregsParams, Encounter, EncounterTracker, Role
from usvplan.colregs.geometry import cpa_tcpa, velocity, wrap_pi
from usvplan.colregs.scaling import resolve
from usvplan.control.dwa.critics import Critic, CriticContext
from usvplan.control.dwa.generator import Trajectories
from usvplan.params import param
from usvplan.snapshot import ObstacleSnapshot

__all__ = ["ColregsCritic", "vessel_targets"]


def vessel_targets(snap: ObstacleSnapshot | None) -> tuple[np.ndarray, Targets]:
    """The vessels of ``snap``: their indices in it and their :class:`Targets` (SI).

    Course is the direction of the velocity (a vessel at rest keeps course 0).

    >>> snap = ObstacleSnapshot(np.zeros((2, 2)), np.array([[0.0, 1.0], [1.0, 0.0]]),
    ...     np.ones(2), np.array([False, True]), np.array([0.0, 10.0]), np.array([0.0, 3.0]))
    >>> idx, tg = vessel_targets(snap)
    >>> idx.tolist(), tg.course.tolist(), tg.length.tolist()
    ([1], [0.0], [10.0])
    """
    if snap is None or snap.vessel is None or not np.any(snap.vessel):
        empty = np.zeros(0)
        return np.zeros(0, dtype=np.int64), Targets(*(empty,) * 6)
    idx = np.flatnonzero(snap.vessel)
    pos, vel = snap.positions[idx], snap.velocities[idx]
    speed = np.hypot(vel[:, 0], vel[:, 1])
    course = np.where(speed > 1e-9, np.arctan2(vel[:, 1], vel[:, 0]), 0.0)
    return idx, Targets(pos[:, 0], pos[:, 1], course, speed, snap.length[idx], snap.beam[idx])


@dataclasses.dataclass(frozen=True)
class ColregsCriticParams(ColregsParams, CostParams):
    """Weight in Eq. 22 + the cost's and the classification's parameters (SI, radians)."""

    weight: float = param(2.0, low=0.0, doc="weight in Eq. 22")
    crossing_hold: float | None = param(
        None, unit="s", low=0.0,
        doc="port veto of a crossing held this long after its end (None: derived)",
    )  # fmt: skip

    def cost_params(self) -> CostParams:
        """The :class:`CostParams` part."""
        return CostParams(**{f.name: getattr(self, f.name) for f in dataclasses.fields(CostParams)})

    def tracker_params(self) -> ColregsParams:
        """The :class:`ColregsParams` part."""
        names = (f.name for f in dataclasses.fields(ColregsParams))
        return ColregsParams(**{n: getattr(self, n) for n in names})


class ColregsCritic(Critic):
    """COLREGs cost of each sample's trajectory against the vessels (module docs)."""

    name = "colregs"
    may_veto = True
    Params: ClassVar[type] = ColregsCriticParams

    def __init__(self, params: ColregsCriticParams) -> None:
        super().__init__(params)
        self.reset()

    def reset(self) -> None:
        """Forget every encounter and hold (a new run)."""
        self.tracker = EncounterTracker(self.params.tracker_params())
        self._service = self.params  # own_speed filled from the controller's v_max (prepare)
        self._cost = self.params.cost_params()
        self._step: tuple[np.ndarray, Targets, Encounters] | None = None
        # crossing give-way: (target id, start time) -> [side of its track own ship
        # started on, own course at the start, time the encounter ended (inf: not yet)]
        self._crossing: dict[tuple[int, float], list[float]] = {}
        self._done: set[tuple[int, float]] = set()  # holds released for good
        self._hold = np.zeros(0)  # own courses at the start of the held port vetoes

    def prepare(self, ctx: CriticContext) -> None:
        """Advance the encounter tracker to the snapshot's time with the vessels in it."""
        idx, targets = vessel_targets(ctx.obstacles)
        if idx.size == 0:
            self._step = None
            return
        if self._service.own_speed is None:
            # The thresholds scale with own service speed (its top speed), not the
            # speed of the moment: fixed once, so they do not move as own ship slows.
            self._service = dataclasses.replace(self.params, own_speed=float(ctx.v_max))
            self._cost = self._service.cost_params()
            self.tracker.params = self._service.tracker_params()
        # The risk of collision is judged at the speed own ship makes way at (its top
        # speed), not the speed of the moment: getting under way from rest, or slowed
        # for one vessel, the DCPA to another at the present speed can stay just above
        # risk_dcpa while the encounter is one of risk (Imazu 16). The cost keeps the
        # present speed (the stand-on "keep speed" is the speed own ship has) once own
        # ship is under way; below 3/4 of v_max it is v_max: a stand-on encounter that
        # starts at rest would otherwise "keep" speed zero and never get under way.
        u_ref = float(ctx.u) if ctx.u >= 0.75 * ctx.v_max else float(ctx.v_max)
        own = (ctx.x, ctx.y, ctx.psi, u_ref)
        kind, role = self.tracker.update(
            float(ctx.obstacles.t), (*own[:3], max(float(ctx.u), float(ctx.v_max))), idx.tolist(),
            np.column_stack([targets.x, targets.y]), targets.course, targets.speed,
            targets.length,
        )  # fmt: skip
        start = np.array([
            rec.own_course_start if (rec := self.tracker.active(int(i))) is not None else ctx.psi
            for i in idx
        ])  # fmt: skip
        self._step = (idx, targets, Encounters(kind, role, start))
        self._own = own
        self._hold = self._crossing_holds(ctx, idx, targets, kind, role, start)

    def _crossing_holds(self, ctx, idx, targets, kind, role, start) -> np.ndarray:  # noqa: ANN001
        """Own courses at the start of the encounters whose port veto still holds.

        A crossing give-way encounter holds it until own ship is across the target's
        track, or, once the tracker has ended the encounter, until the target is
        abaft own beam or ``crossing_hold`` seconds have passed (a target on a
        parallel course is never crossed). A head-on or a crossing stand-on
        encounter holds it, also after the tracker has ended it, until the target is
        abaft own beam with the range opening, or out of ``detect_range``: a
        starboard turn opens the range and ends the encounter early (TCPA < 0), and
        the turn back to the route would close it again before the CPA.
        """
        t = float(ctx.obstacles.t)
        side = np.sign(
            np.cos(targets.course) * (ctx.y - targets.y)
            - np.sin(targets.course) * (ctx.x - targets.x)
        )  # + = own ship left of the target's track
        bearing = np.abs(wrap_pi(np.arctan2(targets.y - ctx.y, targets.x - ctx.x) - ctx.psi))
        abaft = bearing > np.pi / 2 + self.params.abaft_beam
        own_xy = np.array([ctx.x, ctx.y])
        tg_xy = np.column_stack([targets.x, targets.y])
        _, tcpa = cpa_tcpa(own_xy, velocity(ctx.psi, ctx.u), tg_xy,
                           velocity(targets.course, targets.speed))  # fmt: skip
        th = resolve(self._service, float(ctx.v_max), targets.length, targets.speed)
        far = np.hypot(*(tg_xy - own_xy).T) > th.detect_range
        held_now = {}
        for i, target in enumerate(idx.tolist()):
            rec = self.tracker.active(target)
            holds = (kind[i] == Encounter.CROSSING) | (
                (kind[i] == Encounter.HEAD_ON) & (role[i] == Role.GIVE_WAY)
            )
            if holds and role[i] != Role.NONE and rec is not None:
                key = (target, rec.t_start)
                if key not in self._done:
                    crossing_give = kind[i] == Encounter.CROSSING and role[i] == Role.GIVE_WAY
                    self._crossing.setdefault(
                        key, [float(side[i]), float(start[i]), math.inf, float(crossing_give)]
                    )
            for key, held in list(self._crossing.items()):
                if key[0] != target:
                    continue
                if rec is None or rec.t_start != key[1]:
                    held[2] = min(held[2], t)  # ended at (about) t
                ended = held[2] <= t
                if held[3]:  # crossing, give way
                    ended_long = t - held[2] >= th.crossing_hold
                    release = side[i] != held[0] or ended_long or (ended and abaft[i])
                else:  # head-on, crossing stand-on
                    release = (abaft[i] and tcpa[i] <= 0.0) or far[i]
                if release:
                    del self._crossing[key]
                    self._done.add(key)
                else:
                    held_now[key] = held[1]
        for key in set(self._crossing) - set(held_now):  # the target is gone
            del self._crossing[key]
            self._done.add(key)
        return np.array(list(held_now.values()))

    def score(self, ctx: CriticContext, traj: Trajectories) -> np.ndarray:
        """``1 / (1 + cost)`` per sample, ``-inf`` where the cost is ``inf``."""
        if self._step is None or traj.xs is None:
            return np.ones(traj.v.shape[0])
        heading = traj.headings()[1:].T
        _, targets, encounters = self._step
        xy = np.stack([traj.xs[1:].T, traj.ys[1:].T], axis=-1)  # (S, T, 2)
        # the samples are all own ship can do now: a port veto spares the ones that
        # turn least when none ends short of the present heading (a ship's yaw rate)
        cost = colregs_cost(
            xy, heading, traj.times[1:], self._own, targets, encounters,
            self._cost, spare_least_port=True,
        )  # fmt: skip
        if self._hold.size:
            tol = self._cost.port_tolerance
            turn = turn_along(ctx.psi, heading)  # counted along: 200 deg port is port
            least = max(float(turn.min()), 0.0)
            now = wrap_pi(ctx.psi - self._hold)
            dpsi = now[None] + turn[:, None]  # > 0: to port of the start
            port = ((dpsi > tol) & (dpsi > now[None] + least + 1e-9)).any(axis=1)
            cost = np.where(port, np.inf, cost)
        return np.where(np.isinf(cost), -np.inf, 1.0 / (1.0 + cost))
