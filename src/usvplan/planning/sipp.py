"""Safe Interval Path Planning (Phillips and Likhachev, 2011) among moving discs.

The vessel is a point on the cells' centres of ``grid`` (plan on the map inflated
by the hull, as every grid planner), moving at ``speed`` between 8-neighbours (no
corner cutting) or waiting on a centre. The movers are discs whose centres are
piecewise linear in time (:class:`Movers`: knot ``times`` (K,), ``positions``
(M, K, 2), ``radii`` (M,) or (M, K) -- a radius linear in time between the knots
too, as a predicted disc that grows with the prediction's age -- plus the hull
radius); before the first knot and after the last they stand still. Each cell's
time line splits into *safe intervals* (times at which no disc, grown by the hull,
covers its centre: roots of a quadratic per knot piece); the search (A* on
``(cell, safe interval)``, cost = arrival time, octile-over-speed heuristic) leaves
a cell at the earliest time in its interval from which the straight move reaches a
safe interval of the neighbour, checked exactly (least of a quadratic per knot
piece, closed form). Departures later than the earliest are tried every
``departure_step`` seconds, so the planner is *sound* (the timed path never meets
a disc: the gap is at least the radii sum at every instant) and complete up to
that step.

:func:`plan_timed` is the API with movers; the registered planner ``sipp`` answers
the static :class:`~usvplan.planning.base.Planner` contract (no movers: A* with
time as cost, optimal) and passes the conformance suite. :func:`movers_from_obstacles`
turns a scenario's :class:`~usvplan.sim.obstacles.MovingObstacle` tracks into
:class:`Movers` exactly (every knot kept); :func:`usvplan.experiments.oracle.oracle`
tells whether a scenario can be solved at the vessel's top speed with the true futures.

Examples
--------
>>> import numpy as np
>>> occ = np.zeros((1, 5), dtype=bool)
>>> # a disc of radius 0.3 parked on cell 2 until t = 4 s, then gone far away
>>> movers = Movers(np.array([0.0, 4.0, 4.001]),
...                 np.array([[[2.5, 0.5], [2.5, 0.5], [50.0, 0.5]]]), np.array([0.3]), 0.1)
>>> plan = plan_timed(occ, (0, 0), (4, 0), movers, SIPPParams(speed=1.0))
>>> plan.status.value, plan.cells[:, 0].tolist()
('found', [0, 1, 1, 2, 3, 4])
>>> bool(plan.times[2] > 3.0), float(plan.times[-1]) > 4.0  # waits on cell 1
(True, True)
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.params import Params, param
from usvplan.planning import _sipp
from usvplan.planning._paths import BudgetClock, cells_result, failed_result, run_chunks
from usvplan.planning._planner import GridPlanner, Query
from usvplan.planning.base import Budget, PlanResult, PlanStatus, check_query

__all__ = ["SIPP", "Movers", "SIPPParams", "TimedPlan", "movers_from_obstacles"]

PAD = 1e-6
"""[m] added to every disc's radius inside the planner: float round-off in the
interval roots can never let the timed path touch the true disc."""

MAX_SPANS = 20_000_000
"""Most (cell, knot piece) pairs the discs may sweep in one query (about 24 bytes each):
the work and memory of the safe intervals are bounded before they start."""


@dataclasses.dataclass(frozen=True)
class SIPPParams(Params):
    """Parameters of :class:`SIPP` / :func:`plan_timed`."""

    speed: float = param(1.0, unit="m/s", low=0.0, low_open=True, doc="vessel speed on moves")
    departure_step: float = param(
        0.1, unit="s", low=1e-4, high=10.0, doc="later departures tried every this"
    )
    horizon: float = param(600.0, unit="s", low=0.0, low_open=True, doc="latest arrival")
    # the closed loop of ``planner: {type: sipp}`` (usvplan.sim.timed): there the speed is
    # ``cruise * v_max`` and the horizon the time left, the two above are the static face's
    futures: str = param(
        "predicted",
        choices=("predicted", "known"),
        doc="closed loop: movers from the DWA's predictor, or their known (scenario/AIS) tracks",
    )
    cruise: float = param(
        0.9, low=0.05, high=1.0, doc="closed loop: planned speed as a share of v_max"
    )
    margin: float = param(
        0.4, unit="m", low=0.0, high=1e4, doc="closed loop: added to every disc and the hull"
    )
    growth_base: float = param(
        0.0, unit="m", low=0.0, high=1e4, doc="closed loop: predicted discs grown by this at once"
    )
    growth: float = param(
        0.3, unit="m/s", low=0.0, high=10.0, doc="closed loop: predicted discs grow by this * t"
    )
    growth_accel: float = param(
        0.0,
        unit="m/s2",
        low=0.0,
        high=100.0,
        doc="closed loop: and by this * t^2 / 2 (a turn-rate change grows the error as t^2)",
    )
    growth_cap: float = param(
        0.6, unit="m", low=0.0, high=1e4, doc="closed loop: predicted discs grow by at most this"
    )
    prediction_horizon: float = param(
        12.0, unit="s", low=0.5, high=600.0, doc="closed loop: predicted movers planned this far"
    )
    pattern_horizon: float = param(
        24.0,
        unit="s",
        low=0.5,
        high=600.0,
        doc="closed loop: and those whose predictor vouches for its error (a replayed loop)",
    )
    lead_time: float = param(
        2.0, unit="s", low=0.1, high=600.0, doc="closed loop: pace from the plan's point this ahead"
    )
    track_weight: float = param(
        12.0, low=0.0, doc="closed loop: weight of the DWA's timed-path critic (Eq. 22)"
    )
    replan_period: float = param(
        3.0, unit="s", low=0.1, high=600.0, doc="closed loop: replan at least this often"
    )
    predicted_period: float = param(
        3.0, unit="s", low=0.1, high=600.0, doc="closed loop: the same with predicted movers"
    )
    retry_period: float = param(
        0.5, unit="s", low=0.0, high=600.0, doc="closed loop: a failed replan is retried after"
    )
    replan_offset: float = param(
        0.5, unit="m", low=0.0, low_open=True, doc="closed loop: replan when this off the plan"
    )
    replan_drift: float = param(
        0.5, unit="m", low=0.0, low_open=True, doc="closed loop: replan when a mover is this off"
    )


class Movers(NamedTuple):
    """Moving discs as a structure of arrays (SI units).

    ``times`` (K,) strictly increasing [s]; ``positions`` (M, K, 2) disc centres [m]
    at those times, linear in between; ``radii`` (M,) [m], or (M, K) radii at the
    knots, linear in between too (a predicted disc that grows with the prediction's
    age; before the first knot and after the last the disc keeps its end radius);
    ``hull_radius`` [m] of the vessel (added to every radius).
    """

    times: np.ndarray
    positions: np.ndarray
    radii: np.ndarray
    hull_radius: float = 0.0


NO_MOVERS = Movers(np.zeros(1), np.zeros((0, 1, 2)), np.zeros(0), 0.0)


@dataclasses.dataclass(frozen=True, eq=False)
class TimedPlan:
    """A timed path: ``path`` (N, 2) [m] at ``times`` (N,) [s] through ``cells`` (N, 2).

    Consecutive equal points are waits; between points the vessel moves in a
    straight line at constant speed (at most the planner's ``speed``).
    """

    status: PlanStatus
    path: np.ndarray
    times: np.ndarray
    cells: np.ndarray
    expansions: int
    planning_time_s: float
    reason: str = ""

    @property
    def found(self) -> bool:
        """Whether a timed path was found."""
        return self.status is PlanStatus.FOUND


def _check_movers(movers: Movers) -> _sipp.MoverView:
    times = np.ascontiguousarray(movers.times, dtype=np.float64)
    pos = np.ascontiguousarray(movers.positions, dtype=np.float64)
    radii = np.ascontiguousarray(movers.radii, dtype=np.float64)
    if times.ndim != 1 or len(times) == 0 or np.any(np.diff(times) <= 0):
        raise ParameterError("movers.times: expected (K,) strictly increasing times [s]")
    if pos.ndim != 3 or pos.shape[1:] != (len(times), 2):
        raise ParameterError(f"movers.positions: expected (M, {len(times)}, 2), got {pos.shape}")
    if radii.shape == (pos.shape[0],):
        radii = np.repeat(radii[:, None], len(times), axis=1)
    if radii.shape != pos.shape[:2] or np.any(radii < 0):
        m, k = pos.shape[:2]
        raise ParameterError(f"movers.radii: expected ({m},) or ({m}, {k}) radii >= 0 [m]")
    hull = float(movers.hull_radius)
    if not (np.isfinite(times).all() and np.isfinite(pos).all() and np.isfinite(radii).all()):
        raise ParameterError("movers: times, positions and radii must be finite")
    if not math.isfinite(hull):
        raise ParameterError("movers.hull_radius: must be finite")
    if hull < 0:
        raise ParameterError(f"movers.hull_radius: must be >= 0 [m], got {hull}")
    if len(times) > 1 and pos.shape[0]:
        steps = np.hypot(*np.moveaxis(np.diff(pos, axis=1), -1, 0)) / np.diff(times)
        vmax = steps.max(axis=1)
    else:
        vmax = np.zeros(pos.shape[0])
    reach = np.ascontiguousarray(radii + hull + PAD)
    return _sipp.MoverView(
        times, pos, reach, np.ascontiguousarray(vmax), reach.max(axis=1, initial=0.0)
    )


def _intervals(grid: GridMap, gv: _sipp.GridView, mv: _sipp.MoverView) -> _sipp.Intervals:
    cap = _sipp.span_bound(gv, mv)
    if cap > MAX_SPANS:
        raise ParameterError(
            f"movers: the discs sweep {cap} cell-pieces, more than {MAX_SPANS}; "
            "shorten the horizon, use fewer knots or a coarser grid"
        )
    cells, lo, hi = _sipp.unsafe_spans(gv, mv, cap)
    free_flat = np.ascontiguousarray(gv.free.reshape(-1))
    first, slo, shi = _sipp.safe_intervals(free_flat, cells, lo, hi)
    return _sipp.Intervals(first, slo, shi)


def _search_arrays(iv: _sipp.Intervals, capacity: int = 4096) -> _sipp.SearchArrays:
    s = len(iv.lo)
    return _sipp.SearchArrays(
        np.full(s, np.inf),
        np.full(s, -1, dtype=np.int64),
        np.zeros(s),
        np.zeros(s, dtype=np.bool_),
        np.empty(capacity),
        np.empty(capacity),
        np.empty(capacity, dtype=np.int64),
        np.zeros(1, dtype=np.int64),
    )


def _grown(sa: _sipp.SearchArrays, room: int) -> _sipp.SearchArrays:
    """The same search with a heap twice as large (at least ``room`` more)."""
    cap = max(2 * len(sa.hf), len(sa.hf) + 2 * room)
    heap = []
    for arr in (sa.hf, sa.hg, sa.hs):
        new = np.empty(cap, dtype=arr.dtype)
        new[: sa.size[0]] = arr[: sa.size[0]]
        heap.append(new)
    return _sipp.SearchArrays(sa.g, sa.parent, sa.depart, sa.closed, *heap, sa.size)


def plan_timed(
    grid: GridMap | np.ndarray,
    start: Sequence[int],
    goal: Sequence[int],
    movers: Movers = NO_MOVERS,
    params: SIPPParams | None = None,
    budget: Budget | None = None,
) -> TimedPlan:
    """Earliest-arrival timed path from cell ``start`` (at t = 0) to cell ``goal``.

    Parameters
    ----------
    grid : GridMap or bool array
        The map to plan on (inflate it by the hull first, as for any grid planner).
    start, goal : (x, y) cells
    movers : Movers
        The discs' trajectories; their radii are grown by ``movers.hull_radius``.
    params : SIPPParams
    budget : Budget
        ``max_expansions`` (closed safe intervals) and ``max_seconds``.

    Returns
    -------
    TimedPlan
        ``FOUND``; ``NO_PATH`` (``reason`` says why: also when a disc covers the
        start at t = 0, or no arrival before ``horizon``); ``BUDGET_SPENT``.

    Raises
    ------
    InvalidStart, InvalidGoal, ParameterError
    """
    started = time.perf_counter()
    g, s, t = check_query(grid, start, goal)
    p = params or SIPPParams()
    mv = _check_movers(movers)
    gv = _sipp.GridView(~g.occupancy, float(g.origin[0]), float(g.origin[1]), g.resolution)
    iv = _intervals(g, gv, mv)

    def failed(status: PlanStatus, expansions: int, reason: str) -> TimedPlan:
        empty = np.zeros((0, 2))
        took = time.perf_counter() - started
        return TimedPlan(
            status, empty, np.zeros(0), empty.astype(np.int64), expansions, took, reason
        )

    c0 = s[1] * g.width + s[0]
    first = [j for j in range(iv.first[c0], iv.first[c0 + 1]) if iv.lo[j] <= 0.0 <= iv.hi[j]]
    if not first:
        return failed(PlanStatus.NO_PATH, 0, "a moving disc covers the start at t = 0")
    room = 8 * int(np.diff(iv.first).max()) + 8
    sa = _search_arrays(iv, max(4096, 2 * room))
    sa.g[first[0]] = 0.0
    h0 = _sipp.heuristic(gv, t[0], t[1], s[0], s[1], p.speed)
    _sipp.heap_push(sa, h0, 0.0, first[0])
    box = {"goal": -1, "sa": sa}

    def step(quota: int) -> tuple[int, int]:
        done = 0
        while True:
            code, part, found = _sipp.search(
                grid=gv,
                mv=mv,
                iv=iv,
                sa=box["sa"],
                goal_x=t[0],
                goal_y=t[1],
                speed=p.speed,
                step=p.departure_step,
                horizon=p.horizon,
                quota=quota - done,
                room=room,
            )
            done += part
            if code != _sipp.GROW:
                box["goal"] = found
                return code, done
            box["sa"] = _grown(box["sa"], room)

    clock = BudgetClock(budget, started)
    code = run_chunks(clock, step, _sipp.MORE)
    if code == _sipp.MORE:
        return failed(PlanStatus.BUDGET_SPENT, clock.used, "budget spent")
    if code != _sipp.FOUND:
        why = f"no safe timed path from cell {s} to cell {t} arriving by {p.horizon:g} s"
        return failed(PlanStatus.NO_PATH, clock.used, why)
    return _timed_path(g, iv, box["sa"], box["goal"], clock.used, started)


def _timed_path(
    g: GridMap, iv: _sipp.Intervals, sa: _sipp.SearchArrays, end: int, used: int, started: float
) -> TimedPlan:
    chain = [end]
    while sa.parent[chain[-1]] >= 0:
        chain.append(int(sa.parent[chain[-1]]))
    chain.reverse()
    cell_of = np.searchsorted(iv.first, np.array(chain), side="right") - 1
    cells, times = [], []
    for k, (state, c) in enumerate(zip(chain, cell_of, strict=True)):
        cell = (int(c % g.width), int(c // g.width))
        if k > 0:
            leave = float(sa.depart[state])
            if leave > times[-1]:  # a wait on the previous cell (departures are exact)
                cells.append(cells[-1])
                times.append(leave)
        cells.append(cell)
        times.append(float(sa.g[state]))
    cell_arr = np.array(cells, dtype=np.int64)
    return TimedPlan(
        PlanStatus.FOUND,
        g.cell_to_world(cell_arr),
        np.array(times),
        cell_arr,
        used,
        time.perf_counter() - started,
    )


class SIPP(GridPlanner, name="sipp", params=SIPPParams, optimal=True):
    """``sipp``: the registered, static face of :func:`plan_timed` (no movers).

    Without movers every cell has one safe interval and SIPP is A* with time as
    the cost, so the path is a shortest 8-connected no-cut path (``optimal``);
    the result's ``info["times"]`` holds the arrival times [s] at ``speed``.

    Examples
    --------
    >>> import numpy as np
    >>> r = SIPP().plan(np.zeros((3, 3), bool), (0, 0), (2, 1))
    >>> r.status.value, round(r.length, 4), r.info["times"].tolist()[-1] == r.length
    ('found', 2.4142, True)
    """

    def _plan(self, query: Query) -> PlanResult:
        """Plan on the static map (see :func:`plan_timed` for moving discs)."""
        g, start, goal = query.grid, query.start, query.goal
        res = plan_timed(g, start, goal, NO_MOVERS, self.params, query.budget)
        if not res.found:
            return failed_result(
                self.name, res.status, res.expansions, query.started, {"reason": res.reason}
            )
        info = {"times": res.times}
        return cells_result(self.name, g, res.cells, res.expansions, query.started, info)


def movers_from_obstacles(
    obstacles: Sequence[Any], hull_radius: float, horizon: float, t0: float = 0.0
) -> Movers:
    """Exact :class:`Movers` of :class:`~usvplan.sim.obstacles.MovingObstacle` tracks
    over ``[t0, t0 + horizon]``: knots at the union of every track's knot times
    (looping tracks unrolled), so each disc is still linear between them."""
    if not obstacles:
        return Movers(np.array([t0]), np.zeros((0, 1, 2)), np.zeros(0), float(hull_radius))
    knots = [np.array([t0, t0 + horizon])]
    for ob in obstacles:
        kt = ob.times
        if ob.loop:
            period = kt[-1] - kt[0]
            reps = np.arange(
                math.floor((t0 - kt[0]) / period), math.ceil((t0 + horizon - kt[0]) / period) + 1
            )
            kt = (kt[None, :-1] + period * reps[:, None]).ravel()
        knots.append(kt[(kt > t0) & (kt < t0 + horizon)])
    times = np.unique(np.round(np.concatenate(knots), 9))
    pos = np.stack([ob.position(times) for ob in obstacles])
    radii = np.array([ob.radius for ob in obstacles])
    return Movers(times, pos, radii, float(hull_radius))
