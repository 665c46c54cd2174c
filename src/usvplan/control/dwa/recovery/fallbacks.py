"""What the DWA does when the critics have nothing good to choose from.

* :func:`prefer_ways_out` — a sample can be collision-free over the horizon and
  still leave the USV (slow, or stopped) in a closing disc's way just beyond it.
  Over one more horizon the USV stops or holds course, the triggered discs go on;
  if one of the two keeps ``robot_radius + safety_margin`` (and holding course
  stays clear of the map) the end has a way out (:func:`escape_at_end`). When no
  admissible sample has one, the samples within 5 cm of the largest margin are
  kept (an early evasion).
* :func:`evasion` — no collision-free sample: standing still in a closing
  obstacle's way only waits for the hit, so take the map-safe sample that keeps
  farthest from the moving obstacles (``status="evading"``).
* :func:`latest_contact` — the same situation, ``last_resort: time_to_contact``:
  the map-safe sample whose first contact with a predicted disc comes latest.
* ``LAST_RESORTS`` — the registry of the last two, chosen by the DWA's ``last_resort``
  (each takes ``(ro, state, vehicle, obstacles, horizon, allowed=None)`` and returns
  a sample index or -1 to brake; one more is one function and one line here).
  ``allowed`` marks the samples no critic vetoes (e.g. no turn to port that the
  COLREGs forbid): while one of those is collision-free, the candidates are the
  allowed ones (:func:`keep_vetoes`); else the vetoes give way (rules 2(b), 17(b):
  departing from the rules to avoid immediate danger).
* :func:`brake_yaw` — nothing better than braking (``status="braking"``): the yaw
  rate of the hardest-braking sample whose collision comes latest, or, at rest, a
  turn in place toward an escape across the nearest closing obstacle's course.
"""

from __future__ import annotations

import math

import numpy as np

from usvplan.control.dwa._kernels.escape import escape_margin
from usvplan.control.dwa.generator import Rollout
from usvplan.registry import Registry
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams, wrap_angle

__all__ = [
    "LAST_RESORTS",
    "brake_yaw",
    "escape_at_end",
    "evasion",
    "keep_vetoes",
    "latest_contact",
    "prefer_ways_out",
]

LAST_RESORTS = Registry(
    "last resort",
    {
        "clearance": "usvplan.control.dwa.recovery.fallbacks:evasion",
        "time_to_contact": "usvplan.control.dwa.recovery.fallbacks:latest_contact",
    },
)


def escape_at_end(
    ro: Rollout,
    wanted: np.ndarray,
    vehicle: VehicleParams,
    safety_margin: float,
    static_margin: float,
    horizon: float,
) -> np.ndarray:
    """Per ``wanted`` sample (else ``-inf``): how far [m] its end stays out of the way.

    "The way" is that of the triggered obstacles. Over one more ``horizon`` [s]
    after the trajectory's end, the USV either holds its end speed and heading or
    stops (drifting with the current); the triggered obstacles go on at constant
    velocity. The result is the better of the two of the smallest hull-rim distance
    minus ``robot_radius + safety_margin`` (closed-form closest approach of two
    linear motions); holding course into the map scores ``-inf``. ``>= 0``: the end
    has a way out (then the value may be that of stopping only;
    :func:`usvplan.control.dwa._kernels.escape.escape_margin`).
    """
    return escape_margin(
        samples=ro.samples,
        end_pose=ro.result.end_pose,
        obs=ro.obstacles,
        triggered=ro.result.triggered,
        horizon=float(horizon),
        drift_x=ro.setup.drift_x,
        drift_y=ro.setup.drift_y,
        need=float(vehicle.robot_radius + safety_margin - 1e-9),
        view=ro.view,
        hull=float(vehicle.robot_radius + static_margin),
        wanted=wanted,
    )


def prefer_ways_out(
    ro: Rollout,
    admissible: np.ndarray,
    vehicle: VehicleParams,
    safety_margin: float,
    static_margin: float,
    horizon: float,
) -> tuple[np.ndarray, int]:
    """The admissible samples whose end has a way out, and how many are trapped.

    With none, the samples within 5 cm of the largest margin (an early evasion).
    """
    margin = escape_at_end(ro, admissible, vehicle, safety_margin, static_margin, horizon)
    escape = margin >= 0.0
    trapped = int(np.count_nonzero(admissible & ~escape))
    if (admissible & escape).any():
        return admissible & escape, trapped
    if admissible.any():
        # no way out anywhere: evade early, among the ends that come least close
        best = margin[admissible].max()
        return admissible & (margin >= best - 0.05), trapped
    return admissible, trapped


def evasion(
    ro: Rollout,
    state: State,
    vehicle: VehicleParams,
    obstacles: ObstacleSnapshot,
    horizon: float,
    allowed: np.ndarray | None = None,
) -> int:
    """Sample that keeps farthest from the moving obstacles, or -1 to brake.

    With no collision-free sample, standing still (or braking) in a closing
    obstacle's way only waits for the hit. Candidates are the samples clear of
    the map over the whole horizon that can still stop within their gap to it
    (V_a of Eq. 18 on the map alone), so the map stays as safe as when braking;
    each is rolled out again over the whole horizon (the kernel stops at the
    first contact) and the one with the largest predicted minimum distance to
    the moving obstacles wins (ties: the lower index). -1 when there is no
    candidate or the winner is a braking sample. ``horizon`` [s]: the DWA's;
    ``allowed``: the samples no critic vetoes (module docs, :func:`keep_vetoes`).
    """
    s, setup = ro.samples, ro.setup
    vs, ws, accs, v_top = s.surge, s.yaw_rate, s.accel, s.v_top
    idx = keep_vetoes(ro, _stoppable(ro, vehicle, horizon), allowed)
    if idx.size == 0 or len(obstacles) == 0:
        return -1
    xy = positions(
        x=state.x,
        y=state.y,
        psi=state.psi,
        vs=vs[idx],
        ws=ws[idx],
        accs=accs[idx],
        v_top=v_top,
        current=(setup.drift_x, setup.drift_y),
        dt=setup.dt,
        n_steps=setup.n_steps,
    )  # (n, K, 2), steps 1..K
    k = np.arange(1, setup.n_steps + 1)[:, None] * setup.dt
    obs = obstacles.positions[None, :, :] + k[:, :, None] * obstacles.velocities[None, :, :]
    rel = xy[:, :, None, :] - obs[None, :, :, :]  # (n, K, m, 2)
    dist = np.hypot(rel[..., 0], rel[..., 1]) - obstacles.radii
    best = int(idx[np.argmax(dist.min(axis=(1, 2)))])  # first maximum: lowest index
    return -1 if vs[best] <= vs[1] + 1e-12 else best


def latest_contact(
    ro: Rollout,
    state: State,
    vehicle: VehicleParams,
    obstacles: ObstacleSnapshot,
    horizon: float,
    allowed: np.ndarray | None = None,
) -> int:
    """The map-safe sample whose first contact with a predicted disc comes latest.

    The last resort when every sample meets a predicted (grown) disc within the
    safety margin: braking in a faster mover's path only waits for the hit, so the
    *hull's* contact is put off as long as the samples allow (which often means
    moving out of the way). Contact: the hull disc (``robot_radius``) touches a
    predicted disc (the predictor's track, radius grown by ``growth * t``; a disc
    the hull is already inside counts when it comes closer still). Candidates are
    the samples clear of the map over the horizon that can stop within their gap
    to it (as :func:`evasion`); ties go to the largest least hull-rim distance over
    the horizon, then to the lower index. -1 when there is no candidate or no
    obstacle. ``state`` is unused (the rollout starts there); ``horizon`` [s]: the DWA's;
    ``allowed``: the samples no critic vetoes (module docs, :func:`keep_vetoes`).
    """
    r, setup, obs = ro.result, ro.setup, ro.obstacles
    never = setup.n_steps + 1
    idx = keep_vetoes(ro, _stoppable(ro, vehicle, horizon), allowed)
    if idx.size == 0 or len(obstacles) == 0:
        return -1
    t = setup.dt * np.arange(setup.n_steps + 1)
    # (K + 1, n, m) hull-rim distances along every candidate [m]; bounded by the
    # rollout's own sample and step counts
    dx = r.xs[:, idx, None] - obs.track[:, None, :, 0]
    dy = r.ys[:, idx, None] - obs.track[:, None, :, 1]
    grown = obs.radius[None, None, :] + obs.growth * t[:, None, None] + vehicle.robot_radius
    d = np.hypot(dx, dy) - grown
    allowed = np.minimum(d[0], 0.0) - 1e-9  # (n, m): no closer than now when inside
    hit = (d[1:] < allowed[None]).any(axis=2)  # (K, n)
    first = np.where(hit.any(axis=0), hit.argmax(axis=0) + 1, never)
    least = d.min(axis=(0, 2))
    # lexicographic: latest contact, then the largest least distance, then the index
    order = np.lexsort((idx, -least, -first))
    return int(idx[order[0]])


def keep_vetoes(ro: Rollout, idx: np.ndarray, allowed: np.ndarray | None) -> np.ndarray:
    """The candidates ``idx`` the critics allow (``allowed`` (S,) bool), if one of them is
    collision-free (``ro.screening.feasible``); else all of ``idx``.

    A vetoed sample (a COLREGs-forbidden turn to port, a ship domain entered) is no
    legal evasion while an allowed one avoids a collision; when none does, the rules
    give way to the immediate danger (rules 2(b), 17(b)).
    """
    if allowed is None or idx.size == 0:
        return idx
    ok = idx[allowed[idx]]
    return ok if ro.screening.feasible[ok].any() else idx


def brake_yaw(
    ro: Rollout,
    state: State,
    target: np.ndarray,
    vehicle: VehicleParams,
    obstacles: ObstacleSnapshot,
    control_period: float,
) -> float:
    """Yaw rate [rad/s] while braking.

    Among the hardest-braking samples, the one whose collision comes latest (a
    moving obstacle may be dodged). If that does not discriminate and the USV is
    at rest (turning in place cannot hit anything), it turns toward an escape:
    across the course of the nearest closing obstacle, on the side away from its
    track — or, with no such threat, toward the look-ahead point ``target``.
    """
    vs, ws = ro.samples.surge, ro.samples.yaw_rate
    brake = np.flatnonzero(vs <= vs[1] + 1e-12)
    steps = ro.result.collide_step[brake]
    if steps.max() > steps.min():
        best = brake[steps == steps.max()]
        return float(ws[best[np.argmax(ro.result.min_static[best])]])
    if state.u > vehicle.v_min + 1e-9 or vehicle.v_min != 0.0:
        return 0.0
    heading = math.atan2(target[1] - state.y, target[0] - state.x)
    if len(obstacles):
        rel = np.array([state.x, state.y]) - obstacles.positions
        closing = (rel * obstacles.velocities).sum(axis=1) > 0.0
        if closing.any():
            gaps = np.hypot(rel[:, 0], rel[:, 1]) - obstacles.radii
            j = int(np.flatnonzero(closing)[np.argmin(gaps[closing])])
            vx, vy = obstacles.velocities[j]
            side = 1.0 if vx * rel[j, 1] - vy * rel[j, 0] >= 0.0 else -1.0
            heading = math.atan2(vx, -vy) if side > 0 else math.atan2(-vx, vy)
    err = wrap_angle(heading - state.psi)
    return float(np.clip(err / control_period, -vehicle.omega_max, vehicle.omega_max))


def positions(
    x: float,
    y: float,
    psi: float,
    vs: np.ndarray,
    ws: np.ndarray,
    accs: np.ndarray,
    v_top: float,
    current: tuple[float, float],
    dt: float,
    n_steps: int,
) -> np.ndarray:
    """Positions (n, n_steps, 2) [m] of the samples at steps 1..n_steps, as the kernel rolls them.

    Exact arcs per step (chord ``v dt sinc(w dt / 2)`` at the mid-step heading); the
    accelerating samples' speed grows by ``acc dt`` per step up to ``v_top``, the braking
    ones' (``acc < 0``) falls to rest.
    """
    k = np.arange(n_steps)[None, :]
    ramp = vs[:, None] + accs[:, None] * k * dt
    speed = np.where(accs[:, None] > 0.0, np.minimum(v_top, ramp), np.maximum(ramp, 0.0))
    sinc = dt * np.sinc(ws * dt / (2.0 * np.pi))  # numpy's sinc is sin(pi x) / (pi x)
    mid = psi + (k + 0.5) * ws[:, None] * dt
    step_x = speed * sinc[:, None] * np.cos(mid) + current[0] * dt
    step_y = speed * sinc[:, None] * np.sin(mid) + current[1] * dt
    return np.stack([x + np.cumsum(step_x, axis=1), y + np.cumsum(step_y, axis=1)], axis=-1)


def _stoppable(ro: Rollout, vehicle: VehicleParams, horizon: float) -> np.ndarray:
    """Indices of the samples clear of the map over the rollout that can still stop
    within their gap to it at the speed they reach within ``horizon`` [s] (V_a of
    Eq. 18 on the map alone): the candidates of :func:`evasion` and
    :func:`latest_contact`, which keep the map as safe as braking does."""
    s, r = ro.samples, ro.result
    v_peak = np.where(s.accel > 0.0, np.minimum(s.v_top, s.surge + s.accel * horizon), s.surge)
    static_gap = np.maximum(r.min_static - vehicle.robot_radius, 0.0)
    clear = (r.static_step == ro.setup.n_steps + 1) & (
        v_peak <= np.sqrt(2.0 * static_gap * vehicle.a_v_max) + 1e-12
    )
    return np.flatnonzero(clear)
