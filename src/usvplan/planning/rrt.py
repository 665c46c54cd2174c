"""RRT (LaValle 1998): a seeded, reproducible rapidly-exploring random tree.

Each iteration draws, from ``numpy.random.Generator(PCG64(seed))``, one number for
the goal bias and two for a point uniform over the map (in continuous cell
coordinates ``[0, W] x [0, H]``); with probability ``goal_bias`` the sample is the
goal. The nearest tree node (exact Euclidean, brute force in numba, ties to the
older node) is steered towards the sample by at most ``step_cells`` cells; the new
node is kept when the segment to it is collision-free. As soon as a node lies
within ``goal_tolerance_cells`` of the goal centre and sees it, the goal is joined and
the tree path start -> goal is returned. Same map, query and seed -> same path.

Collision checks are exact against the obstacle squares and conservative at
contact: a segment collides when it comes within :data:`CONTACT` cells of a
blocked square (touching counts as collision), and the map border is blocked.

``expansions`` is the number of iterations. Running out of ``max_iterations``
gives ``NO_PATH`` (RRT cannot prove that no path exists; ``info["reason"]`` says
so); running out of the :class:`~usvplan.planning.base.Budget` gives
``BUDGET_SPENT``. ``cells`` is ``None``: the nodes are not cell centres.

Examples
--------
>>> import numpy as np
>>> occ = np.zeros((10, 10), dtype=bool); occ[3:10, 5] = True
>>> r = RRT(RRT.Params(seed=3)).plan(occ, (1, 8), (8, 8))
>>> r.status.value, r.path[0].tolist(), r.path[-1].tolist()
('found', [1.5, 8.5], [8.5, 8.5])
>>> bool(np.all(r.path == RRT(RRT.Params(seed=3)).plan(occ, (1, 8), (8, 8)).path))
True
"""

from __future__ import annotations

import dataclasses
import math
import time

import numba
import numpy as np

from usvplan.params import Params, param
from usvplan.planning._paths import failed_result, padded_state, points_result
from usvplan.planning._planner import GridPlanner, Query
from usvplan.planning.base import Budget, PlanResult, PlanStatus

__all__ = ["CONTACT", "RRT", "segment_free"]

#: Distance [cells] below which a segment counts as touching a blocked square.
CONTACT = 1e-9
#: Iterations per kernel call (random numbers are drawn per chunk, in order).
CHUNK = 2048
#: First chunk under a wall-time budget (then doubling up to CHUNK).
FIRST_CHUNK = 64


@numba.njit(cache=True)
def segment_free(state, wp: int, ax: float, ay: float, bx: float, by: float) -> bool:  # noqa: ANN001
    """Whether the segment a -> b [cells] stays farther than CONTACT from blocked squares.

    ``state`` is the padded flat grid of :func:`usvplan.planning._paths.padded_state`.
    Every square of the segment's bounding box (grown by one cell) is tested with
    Liang-Barsky clipping against the square grown by CONTACT.
    """
    x0 = math.floor(min(ax, bx)) - 1
    x1 = math.floor(max(ax, bx)) + 1
    y0 = math.floor(min(ay, by)) - 1
    y1 = math.floor(max(ay, by)) + 1
    h = state.shape[0] // wp - 2
    w = wp - 2
    dx = bx - ax
    dy = by - ay
    for y in range(max(y0, -1), min(y1, h) + 1):
        for x in range(max(x0, -1), min(x1, w) + 1):
            if not state[(y + 1) * wp + x + 1] & 1:
                continue
            lo = 0.0
            hi = 1.0
            hit = True
            for axis in range(2):
                a = ax if axis == 0 else ay
                d = dx if axis == 0 else dy
                low = (x if axis == 0 else y) - CONTACT
                high = (x if axis == 0 else y) + 1.0 + CONTACT
                if d == 0.0:
                    if a < low or a > high:
                        hit = False
                        break
                    continue
                t1 = (low - a) / d
                t2 = (high - a) / d
                if t1 > t2:
                    t1, t2 = t2, t1
                lo = max(lo, t1)
                hi = min(hi, t2)
                if lo > hi:
                    hit = False
                    break
            if hit:
                return False
    return True


@numba.njit(cache=True)
def _grow(
    state,  # noqa: ANN001
    wp: int,
    xs,  # noqa: ANN001
    ys,  # noqa: ANN001
    parents,  # noqa: ANN001
    count: int,
    draws,  # noqa: ANN001
    width: float,
    height: float,
    gx: float,
    gy: float,
    step: float,
    bias: float,
    tolerance: float,
):
    """Run ``len(draws)`` iterations; return ``(goal_parent or -1, count, iterations)``."""
    for it in range(draws.shape[0]):
        if draws[it, 0] < bias:
            sx = gx
            sy = gy
        else:
            sx = draws[it, 1] * width
            sy = draws[it, 2] * height
        best = 0
        best_d = math.inf
        for k in range(count):
            d = (xs[k] - sx) ** 2 + (ys[k] - sy) ** 2
            if d < best_d:
                best_d = d
                best = k
        dist = math.sqrt(best_d)
        if dist == 0.0:
            continue
        scale = min(1.0, step / dist)
        nx = xs[best] + (sx - xs[best]) * scale
        ny = ys[best] + (sy - ys[best]) * scale
        if not segment_free(state, wp, xs[best], ys[best], nx, ny):
            continue
        xs[count] = nx
        ys[count] = ny
        parents[count] = best
        count += 1
        if math.hypot(gx - nx, gy - ny) <= tolerance and segment_free(state, wp, nx, ny, gx, gy):
            return count - 1, count, it + 1
    return -1, count, draws.shape[0]


@dataclasses.dataclass(frozen=True)
class RRTParams(Params):
    """Parameters of :class:`RRT`."""

    seed: int = param(0, low=0, doc="seed of the random generator (PCG64)")
    step_cells: float = param(2.0, unit="cells", low=0.0, low_open=True, high=1e6, doc="steer step")
    goal_bias: float = param(0.05, low=0.0, high=1.0, doc="probability of sampling the goal")
    max_iterations: int = param(20000, low=1, high=10_000_000, doc="iterations before NO_PATH")
    goal_tolerance_cells: float = param(
        2.0, unit="cells", low=0.0, high=1e6, doc="join the goal from a node this close to it"
    )


class RRT(GridPlanner, name="rrt", params=RRTParams, optimal=False, any_angle=True):
    """Seeded RRT with exact segment-vs-square collision checks."""

    def _plan(self, query: Query) -> PlanResult:
        """Plan from cell ``start`` to cell ``goal`` (``(x, y)``, y up).

        ``budget.max_expansions`` caps iterations; ``max_seconds`` is checked between
        chunks of iterations (:data:`FIRST_CHUNK`, doubling up to :data:`CHUNK`).
        """
        grid, s, t, budget, started = query
        p = self.params
        state, wp = padded_state(grid)
        sx, sy = s[0] + 0.5, s[1] + 0.5
        gx, gy = t[0] + 0.5, t[1] + 0.5
        if s == t:
            return points_result(self.name, grid, np.array([[sx, sy]]), 0, started)
        budget = Budget.coerce(budget) or Budget()
        limit = p.max_iterations
        if budget.max_expansions is not None:
            limit = min(limit, budget.max_expansions)
        deadline = None if budget.max_seconds is None else started + budget.max_seconds
        xs = np.empty(limit + 1)
        ys = np.empty(limit + 1)
        parents = np.empty(limit + 1, dtype=np.int64)
        xs[0], ys[0], parents[0] = sx, sy, -1
        count, used, joined = 1, 0, -1
        if math.hypot(gx - sx, gy - sy) <= p.goal_tolerance_cells and segment_free(
            state, wp, sx, sy, gx, gy
        ):
            joined = 0
        rng = np.random.Generator(np.random.PCG64(p.seed))
        out_of_time = False
        # under a time budget chunks start small and double: a late chunk (O(tree) nearest
        # searches per iteration) can take tens of ms. The draws form one stream in
        # iteration order, so the chunking never changes the tree.
        chunk = CHUNK if deadline is None else FIRST_CHUNK
        while joined < 0 and used < limit:
            if deadline is not None and time.perf_counter() >= deadline:
                out_of_time = True
                break
            draws = rng.random((min(chunk, limit - used), 3))
            chunk = min(2 * chunk, CHUNK)
            joined, count, done = _grow(
                state=state,
                wp=wp,
                xs=xs,
                ys=ys,
                parents=parents,
                count=count,
                draws=draws,
                width=float(grid.width),
                height=float(grid.height),
                gx=gx,
                gy=gy,
                step=p.step_cells,
                bias=p.goal_bias,
                tolerance=p.goal_tolerance_cells,
            )
            used += done
        info = {"tree_size": count}
        if joined >= 0:
            chain = [joined]
            while parents[chain[-1]] >= 0:
                chain.append(int(parents[chain[-1]]))
            pts = np.column_stack([xs[chain[::-1]], ys[chain[::-1]]])
            pts = np.vstack([pts, [[gx, gy]]])
            return points_result(self.name, grid, pts, used, started, info)
        if out_of_time or used < p.max_iterations:
            return failed_result(
                self.name, PlanStatus.BUDGET_SPENT, used, started, info, with_cells=False
            )
        info["reason"] = (
            f"no connection within max_iterations={p.max_iterations} (RRT is not complete)"
        )
        return failed_result(self.name, PlanStatus.NO_PATH, used, started, info, with_cells=False)
