"""The Dynamic Window Approach with moving obstacles (paper 3.2, SPEC section 8).

The DWA is built from parts: path tracking (:mod:`usvplan.control.tracking`), a
trajectory generator (:mod:`usvplan.control.dwa.generator`: sampler + rollouts),
critics from a registry (:mod:`usvplan.control.dwa.critics`, the list and weights from
the scenario's ``dwa: {critics: [...]}``, the paper's set by default) and the
fallbacks (:mod:`usvplan.control.dwa.recovery.fallbacks`). One :meth:`DWA.compute` call:

1. finds the look-ahead point: the path point ``max(lookahead, 1.5 v_max
   predict_time)`` metres (arc length) beyond the path point nearest to the USV
   (searched forward from the last one, so progress along the path is monotonic);
   the floor keeps every trajectory's end short of it, so that the heading and
   progress critics never reward stopping short of an overshoot. Where the path
   turns round a wall that point lies across it, and steering at it drives the
   USV into the pocket in front of the wall: with ``lookahead_visible`` (default)
   it is pulled back along the path to the farthest point the hull can drive to
   in a straight line, keeping what the rollouts keep (``robot_radius +
   static_margin``, or as much as the ends of the line keep); if there is none,
   the far point stays;
2. samples the dynamic window V_m ∩ V_d (:mod:`usvplan.control.dwa.sampler`) over the
   control period, with the speed capped by ``sqrt(2 a_v_max d_goal)`` so that the
   USV can stop at the goal, and — once the look-ahead point is the goal — by
   ``d_goal / predict_time``, so that no trajectory overshoots it (else the heading
   critic turns around past the goal and the USV orbits it);
3. predicts the moving obstacles over the horizon (``predictor``, of
   :data:`~usvplan.prediction.predictors.PREDICTORS`: constant velocity by default, or
   constant turn rate from the recent track), each predicted disc's radius grown by
   ``prediction_growth * t``, and rolls every sample out at once
   (:mod:`usvplan.control.dwa._kernels.rollout`);
4. discards every sample whose hull disc (``robot_radius + static_margin`` against
   the true map, ``robot_radius + safety_margin`` against every moving obstacle
   within reach) is touched at a checked point of the horizon, the thresholds being
   enlarged so that nothing is missed between points. If the USV is already closer
   than a margin, the threshold becomes its present distance (it may not get
   closer), never less than the hull itself;
5. decides which moving obstacles are *triggered*: inside ``sensing_range``, or
   predicted to come within the safety distance of the USV's present motion inside
   the horizon. Only triggered obstacles enter the clearance and time critics;
   V_a (Eq. 18-19: ``v <= sqrt(2 dist a_v_max)``, ``|omega| <= sqrt(2 dist
   a_omega_max)``) takes ``dist`` from the map only (``va_static_only``, default;
   braking is no defence against a disc that closes in, and slowing down for a
   disc coming from behind lets it catch up), or from the map and the triggered
   obstacles as in the paper;
6. prefers the samples whose *end* has a way out: a sample can be collision-free
   over the horizon and still leave the USV (slow, or stopped) in a closing disc's
   way just beyond it. Over one more horizon the USV stops or holds course, the
   triggered discs go on; if one of the two keeps ``robot_radius + safety_margin``
   (and holding course stays clear of the map) the end has a way out. When no
   admissible sample has had one for a while, a clean escape manoeuvre is
   commanded (:mod:`usvplan.control.dwa.recovery.escapes`, which also gets a stalled USV
   going; ``escape_manoeuvres``, not on a timed path), else the samples within
   5 cm of the largest margin are kept (an early evasion);
7. scores the admissible samples with the normalised critics of Eq. 22 (a critic
   may veto samples with ``-inf``) and returns the best; ties go to the lowest
   sample index (sample 0 is the current motion).

Passage mode (``passage_mode``): where the simulator relaxes ``static_margin``
(:meth:`DWA.relax_static_margin`), the route's critics replace the look-ahead point's
(:func:`~usvplan.control.dwa.params.passage_critics`, which says why) and V_a counts
the run to the first contact (``va_distance: stopping``).

A vessel that can go astern (``v_min < 0``) is sampled forward only; when it is
stuck facing an obstacle it backs off (:mod:`usvplan.control.dwa.recovery.backoff`,
``backoff_after``, ``backoff_distance``; status ``backing_off``).

A trajectory that enters the goal disc (``goal_tolerance``) ends there when its
speed can be braked to rest inside the free disc around that point: the run ends
at the goal, and the rest of a constant-speed rollout, which may run on into a
wall just behind the goal, never happens.

If V_a rejects every collision-free sample (it can, when a moving obstacle closes
in and only a fast escape is free), V_a is relaxed for that step
(``info["va_relaxed"]``): stopping in the obstacle's way would be worse. When no
sample is collision-free, a clean escape manoeuvre is taken if there is one; else,
with ``last_resort: time_to_contact``, it takes the map-safe sample whose first
contact with a predicted disc comes latest (moving out of a faster mover's way
rather than braking in it; ``status="evading"``). Else it brakes, ``v -> v_min`` at
full deceleration, reported as ``status="braking"``; the yaw rate is that of the
hardest-braking sample whose collision comes latest (dodging a moving obstacle),
or, if that makes no difference and the USV is at rest, a turn in place (a disc
turning in place cannot hit anything) toward an escape across the nearest closing
obstacle's course, or toward the look-ahead point when nothing is closing.

The fallbacks keep the critics' vetoes (e.g. the COLREGs critic's turn to port):
an escape manoeuvre or a last-resort sample that a critic vetoes is taken only when
no option the critics allow avoids a collision (rules 2(b), 17(b);
``info["departed"]``; :mod:`usvplan.control.dwa.critics.step`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from usvplan.control.base import Capability, Command, CommandStatus
from usvplan.control.dwa import spec
from usvplan.control.dwa.critics import Critic, CriticContext, build_critics
from usvplan.control.dwa.critics.step import StepCritics
from usvplan.control.dwa.critics.timed import TimedPathCritic
from usvplan.control.dwa.generator import Rollout, TrajectoryGenerator
from usvplan.control.dwa.params import DWAParams, paper_critics, passage_critics
from usvplan.control.dwa.recovery import fallbacks
from usvplan.control.dwa.recovery.backoff import BackOff
from usvplan.control.dwa.recovery.escapes import Escapes
from usvplan.control.tracking import PathFollowing, PathTracker, TimedTracker
from usvplan.maps.grid import GridMap
from usvplan.prediction.predictors import PREDICTORS, Predictor
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

__all__ = ["DWA", "Command", "DWAParams", "paper_critics"]


class DWA(PathFollowing):
    """DWA controller for one vehicle on one map.

    Parameters
    ----------
    params : DWAParams
    vehicle : VehicleParams
    grid : GridMap
        The *true* map (not inflated): collisions are checked against it.
    control_period : float, optional
        Time [s] a command is held; the window of Eq. 17 spans it. Default ``params.dt``.
    current : (float, float)
        Known uniform water current [m/s] (world frame); the rollouts drift with it.
    critics : sequence of critic specs or :class:`~usvplan.control.dwa.critics.Critic`, optional
        ``{"type": name, "weight": w, ...}`` of :data:`~usvplan.control.dwa.critics.CRITICS`;
        default :func:`paper_critics` of ``params``.
    predictor : spec or :class:`~usvplan.prediction.predictors.Predictor`, optional
        A name or ``{"type": name, ...}`` of
        :data:`~usvplan.prediction.predictors.PREDICTORS`; default ``params.predictor``.
    last_resort : spec, optional
        A name or ``{"type": name}`` of
        :data:`~usvplan.control.dwa.recovery.fallbacks.LAST_RESORTS` (they take no
        parameters); default ``params.last_resort``.

    Examples
    --------
    >>> import numpy as np
    >>> from usvplan.maps.grid import GridMap
    >>> grid = GridMap(np.zeros((10, 10), bool))
    >>> dwa = DWA(DWAParams(), VehicleParams(v_max=1.0), grid, control_period=0.5)
    >>> dwa.reset(np.array([[1.0, 5.0], [9.0, 5.0]]))
    >>> cmd = dwa.compute(State(1.0, 5.0, 0.0), ObstacleSnapshot.empty(), 0.0)
    >>> str(cmd.status), round(cmd.surge, 3), round(cmd.omega, 3)
    ('ok', 0.25, 0.0)
    """

    name: ClassVar[str] = "dwa"
    Params: ClassVar[type] = DWAParams
    capabilities: ClassVar[frozenset[Capability]] = frozenset(Capability)
    spec_options: ClassVar[tuple[str, ...]] = ("critics", "predictor", "last_resort")

    def __init__(
        self,
        params: DWAParams,
        vehicle: VehicleParams,
        grid: GridMap,
        control_period: float | None = None,
        current: tuple[float, float] = (0.0, 0.0),
        critics: Sequence[Mapping[str, Any] | str | Critic] | None = None,
        predictor: Mapping[str, Any] | str | Predictor | None = None,
        last_resort: Mapping[str, Any] | str | None = None,
    ) -> None:
        self.params = params
        self._last_resort = spec.last_resort(
            params.last_resort if last_resort is None else last_resort, "dwa.last_resort"
        )
        self.current = (float(current[0]), float(current[1]))
        # the samples go forward only; a vessel that can go astern backs off when stuck
        self.backoff = None
        if vehicle.v_min < 0.0:
            self.backoff = BackOff(
                vehicle, grid, params.backoff_after, params.backoff_distance, params.safety_margin
            )
            vehicle = dataclasses.replace(vehicle, v_min=0.0)
        self.vehicle = vehicle
        self.grid = grid
        self.control_period = float(control_period or params.dt)
        self.n_steps = round(params.predict_time / params.dt)
        self.generator = TrajectoryGenerator(
            params, vehicle, grid, self.control_period, self.current
        )
        reach = vehicle.v_max * params.predict_time
        self.tracker = PathTracker(
            grid,
            # the floor keeps every trajectory's end short of the look-ahead point
            ahead=max(params.lookahead, 1.5 * reach),
            visible=params.lookahead_visible,
            need=vehicle.robot_radius + params.static_margin,
            window=max(8, int(4 * params.lookahead / (0.25 * grid.resolution))),
        )
        self.critics: list[Critic] = build_critics(
            paper_critics(params) if critics is None else critics
        )
        self._paper_critics = critics is None  # (passage mode swaps only the default set)
        if predictor is None or isinstance(predictor, (str, Mapping)):
            self._predictor_spec = predictor or params.predictor
            predictor = PREDICTORS.make(self._predictor_spec, where="dwa.predictor")
        else:
            self._predictor_spec = type(predictor).name or params.predictor
        self.predictor: Predictor = predictor
        self.escapes = Escapes(
            vehicle, grid, params, self.control_period, self.current, self.backoff is None
        )

    # -- capabilities (usvplan.control.base.Capability) ----------------------------
    def relax_static_margin(self, margin: float) -> None:
        """Keep ``margin`` [m] from the map instead (a route whose passage leaves less);
        with ``passage_mode``, passage mode too (module docs; a scenario's own
        ``critics`` are kept)."""
        p = dataclasses.replace(self.params, static_margin=float(margin))
        if p.passage_mode:
            p = dataclasses.replace(p, va_distance="stopping")
            if self._paper_critics:
                self.critics = build_critics(passage_critics(p))
        self.params = p
        self.generator = TrajectoryGenerator(p, self.vehicle, self.grid, self.control_period,
                                             self.current)  # fmt: skip
        self.tracker.need = self.vehicle.robot_radius + p.static_margin
        self.escapes = Escapes(
            self.vehicle, self.grid, p, self.control_period, self.current, self.backoff is None
        )

    def enable_timed_paths(self, lead_time: float, track_weight: float) -> None:
        """Follow timed paths from now on: a :class:`TimedTracker` (``lead_time`` [s]) and
        a :class:`TimedPathCritic` of weight ``track_weight`` join the parts."""
        old = self.tracker
        self.tracker = TimedTracker(
            old.grid, old.ahead, old.visible, old.need, lead_time, old.window
        )
        # distances count on the map's scale: two cells (a grid path's corners)
        scale = 2.0 * self.grid.resolution
        critic = TimedPathCritic(
            TimedPathCritic.Params(weight=track_weight, scale=scale), self.tracker
        )
        self.critics = [*self.critics, critic]

    def follow_timed_path(self, path: np.ndarray, times: np.ndarray) -> None:
        """Follow ``path`` (N, 2) [m] at ``times`` (N,) [s] (after :meth:`enable_timed_paths`)."""
        if not isinstance(self.tracker, TimedTracker):
            raise RuntimeError("follow_timed_path: call enable_timed_paths first")
        self.tracker.reset_timed(path, times)

    def make_predictor(self) -> Predictor:
        """A fresh predictor of the kind this DWA uses (no history)."""
        return PREDICTORS.make(self._predictor_spec, where="dwa.predictor")

    def set_predictor(self, predictor: Predictor) -> None:
        """Predict the moving obstacles with ``predictor`` from now on."""
        self.predictor = predictor

    @classmethod
    def check_options(cls, options: Mapping[str, Any], where: str = "dwa") -> None:
        """Validate the scenario's ``critics``, ``predictor`` and ``last_resort`` options
        (:func:`usvplan.control.dwa.spec.check_options`)."""
        spec.check_options(options, where)

    @classmethod
    def compose_colregs(
        cls, options: Mapping[str, Any], params: DWAParams, on: bool, own_hull: tuple[float, float]
    ) -> dict[str, Any]:
        """``options`` with the COLREGs critic composed in
        (:func:`usvplan.control.dwa.spec.compose_colregs`)."""
        return spec.compose_colregs(options, params, on, own_hull)

    # -- path -------------------------------------------------------------------
    def reset(self, path: np.ndarray) -> None:
        """Follow a new global ``path`` ((N, 2) world metres, start -> goal): the tracker,
        the escape manoeuvres' counters and the back-off start afresh. What was seen of
        the world (the predictor's tracks, the critics' state) is kept: a replan changes
        the path, not the movers; :meth:`forget_world` clears that too."""
        self.tracker.reset(path)
        self.escapes.reset()
        if self.backoff is not None:
            self.backoff.reset()

    def forget_world(self) -> None:
        """Forget the movers' history (predictor) and every critic's state: the start of a
        new run with this controller (the simulator builds a fresh one per run)."""
        self.predictor.reset()
        for critic in self.critics:
            critic.reset()

    @property
    def path(self) -> np.ndarray:
        """The path being followed, densified to a quarter cell [m]."""
        return self.tracker.path

    @property
    def goal(self) -> np.ndarray:
        """Last point of the path [m]."""
        return self.tracker.goal

    def lookahead_point(self, x: float, y: float) -> np.ndarray:
        """Advance the progress index to the nearest path point; return the look-ahead point."""
        return self.tracker.lookahead_point(x, y)

    # -- control ------------------------------------------------------------------
    def compute(self, state: State, obstacles: ObstacleSnapshot, t: float = 0.0) -> Command:
        """Command for the next control period at time ``t`` [s] (see module docs)."""
        cmd = self._compute(state, obstacles, t)
        if self.backoff is None:
            return cmd
        return self.backoff.step(state, cmd, cmd.info["target"], obstacles, t) or cmd

    def _compute(self, state: State, obstacles: ObstacleSnapshot, t: float) -> Command:
        p, veh = self.params, self.vehicle
        x, y = float(state.x), float(state.y)
        goal = self.goal
        d_goal = math.hypot(goal[0] - x, goal[1] - y)
        target = self.tracker.lookahead_point(x, y, t)
        if d_goal <= p.goal_tolerance:
            return Command(veh.v_min, 0.0, CommandStatus.GOAL, {"target": target, "t": t})
        v_cap = math.sqrt(2.0 * veh.a_v_max * d_goal)
        if self.tracker.targets_goal:
            # The look-ahead point is the goal: do not overshoot it within the horizon
            # (trajectories ending past the goal turn the heading critic around and a
            # DWA orbits the goal).
            # (plus the current's speed: it is a cap on the speed through the water)
            # Trajectories may end up to goal_tolerance past it (they pass through the
            # goal disc first): with a cap of d_goal / T alone the approach decays
            # exponentially (time constant T) and a 4 s horizon needs ~10 s for the last 3 m.
            v_cap = min(
                v_cap, (d_goal + p.goal_tolerance) / p.predict_time + math.hypot(*self.current)
            )
        v_cap = min(v_cap, self.tracker.speed_cap(x, y, t))  # a timed path's pace
        self.predictor.observe(obstacles)
        track = self.predictor.predict(obstacles, p.dt, self.n_steps)
        ro = self.generator.generate(state, v_cap, obstacles, goal, track)
        feasible, admissible = ro.screening.feasible, ro.screening.admissible
        triggered = ro.result.triggered
        n_feasible = int(np.count_nonzero(feasible))
        n_admissible = int(np.count_nonzero(admissible))
        info: dict[str, Any] = {
            "t": t,
            "target": target,
            "n_samples": ro.samples.surge.size,
            "n_feasible": n_feasible,
            "n_admissible": n_admissible,
            "triggered": np.flatnonzero(triggered),
        }
        step = StepCritics(self.critics, self._context(state, target, obstacles, ro, t))
        # V_a (a braking-distance rule) can reject every collision-free sample when a
        # moving obstacle closes in; stopping in its way is worse, so it is then relaxed.
        info["va_relaxed"] = n_feasible > 0 and n_admissible == 0
        if info["va_relaxed"]:
            admissible = feasible
        # Prefer samples that end with a way out: a sample may be collision-free over
        # the horizon and still leave the USV (slow, or stopped) in a closing disc's
        # way just beyond it — the DWA's horizon myopia that ends in a head-on hit.
        all_trapped = False
        if n_feasible and triggered.any():
            n_before = int(np.count_nonzero(admissible))
            admissible, info["trapped"] = fallbacks.prefer_ways_out(
                ro, admissible, veh, p.safety_margin, p.static_margin, p.predict_time
            )
            all_trapped = info["trapped"] == n_before
        # every end trapped for a while (not a disc flickering at the trigger's edge):
        # turn out of the way, if a manoeuvre can
        if self.escapes.trapped(all_trapped):
            if (cmd := self._escape(state, target, obstacles, info, step)) is not None:
                return cmd
        k = -1
        if n_feasible:
            k, score = step.choose(ro.trajectories(), admissible)
            if k >= 0:
                info.update(score=score, sample=k)
        if k < 0:
            cmd = self._escape(state, target, obstacles, info, step) if len(obstacles) else None
            if cmd is not None:
                return cmd
            return self._fallback(state, target, obstacles, ro, info, step)
        if self.escapes.stalled(state, float(ro.samples.surge[k]), t):
            # at rest for a while and the samples offer no way on (a sample holds its yaw
            # rate, so none swings clear of a corner from rest): a manoeuvre can
            cmd = self._escape(state, target, obstacles, info, step, CommandStatus.OK)
            if cmd is not None:
                return cmd
        self.escapes.forget()
        return self._command(ro, k, CommandStatus.OK, info)

    def _escape(
        self,
        state: State,
        target: np.ndarray,
        obstacles: ObstacleSnapshot,
        info: dict[str, Any],
        step: StepCritics,
        status: CommandStatus = CommandStatus.EVADING,
    ) -> Command | None:
        """A clean escape manoeuvre as the command, if there is one (``status``); one the
        critics veto only if every clean one is (``info["departed"]``)."""
        if self.tracker.timed:  # a timed path is a space-time plan already: it is followed
            return None
        vetoed = step.vetoed if step.may_veto else None
        m = self.escapes.manoeuvre(state, obstacles, target, vetoed)
        if m is None:
            return None
        info.update(manoeuvre=m, gap=m.gap, departed=m.departed)
        return Command(m.surge, m.omega, status, info)

    def _context(
        self, state: State, target: np.ndarray, obstacles: ObstacleSnapshot, ro: Rollout,
        t: float,
    ) -> CriticContext:  # fmt: skip
        """What the critics read at ``t`` [s] besides the rollouts."""
        p, veh = self.params, self.vehicle
        return CriticContext(
            x=float(state.x), y=float(state.y), psi=float(state.psi), target=target,
            v_max=veh.v_max, horizon=p.predict_time, robot_radius=veh.robot_radius,
            reach=veh.v_max * p.predict_time, r=float(state.r), omega_max=veh.omega_max,
            goal_tolerance=p.goal_tolerance if self.tracker.targets_goal else 0.0,
            u=float(state.u), goal=self.goal, path=self.path, obstacles=obstacles,
            triggered=ro.result.triggered, t=t,
        )  # fmt: skip

    def _fallback(
        self,
        state: State,
        target: np.ndarray,
        obstacles: ObstacleSnapshot,
        ro: Rollout,
        info: dict[str, Any],
        step: StepCritics,
    ) -> Command:
        """No sample to score: evade a closing obstacle, else brake. The last resort keeps
        the critics' vetoes while an allowed sample is collision-free
        (:func:`~usvplan.control.dwa.recovery.fallbacks.keep_vetoes`)."""
        extra = {"allowed": ~step.vetoed(ro.trajectories())} if step.may_veto else {}
        k = self._last_resort(ro, state, self.vehicle, obstacles, self.params.predict_time,
                              **extra)  # fmt: skip
        if k >= 0:
            info["departed"] = bool(extra) and not extra["allowed"][k]
            return self._command(ro, k, CommandStatus.EVADING, info)
        omega = fallbacks.brake_yaw(ro, state, target, self.vehicle, obstacles, self.control_period)
        return Command(self.vehicle.v_min, omega, CommandStatus.BRAKING, info)

    @staticmethod
    def _command(ro: Rollout, k: int, status: CommandStatus, info: dict[str, Any]) -> Command:
        s = ro.samples
        if status is CommandStatus.OK:
            info.update(
                gap=float(ro.screening.gap[k]),
                time_to_caution=float(ro.screening.time_to_caution[k]),
            )
        else:
            info.update(sample=k)
        info.update(acc=float(s.accel[k]), v_top=s.v_top)
        return Command(float(s.surge[k]), float(s.yaw_rate[k]), status, info)
