"""SIPP replanning cost on a 200 x 200 grid with 25 moving discs, and the oracle.

Scene: a walled 20 m arena of 0.1 m cells (200 x 200) with 25 discs of radius
0.5 m looping at 0.5-2 m/s (``usvplan.worlds.dynamic``, seed given), a hull of
0.2 m at 0.5 m/s crossing from (1.05, 10.05) to (19.05, 10.05). A *replan* is the
query a controller would make at time ``t0`` from the vessel's cell (taken on the
straight line at 0.5 m/s) with the discs' futures over the next ``--horizon``
seconds (``movers_from_obstacles``, times shifted to start at 0; after that the
discs are taken to stand still, arrivals allowed until 200 s): safe intervals
built for the whole grid, then the search. Each replan is timed alone; the figure
is the median over the replans (and the best), with the share spent building the
safe intervals. For scale, the same grid's static A* query (no movers) is timed
interleaved with it. The oracle query (true futures over the whole 100 s) is
timed on ``--worlds`` generated arenas. The same replans are timed once more with
every disc's radius growing with the prediction's age (``Movers.radii`` (M, K)).

Run::

    python benchmarks/sipp.py [--replans 40] [--horizon 40] [--worlds 20]
"""

from __future__ import annotations

import argparse
import collections
import statistics
import time

import numpy as np

from usvplan.experiments.oracle import oracle
from usvplan.planning import PLANNERS
from usvplan.planning import _sipp as kernels
from usvplan.planning.sipp import (
    Movers,
    SIPPParams,
    _check_movers,
    _intervals,
    movers_from_obstacles,
    plan_timed,
)
from usvplan.sim.scenario import Scenario
from usvplan.worlds.dynamic import DynamicParams, dynamic_world


def arena(seed: int, movers: int = 25, side: float = 20.0) -> Scenario:
    p = DynamicParams(side=side, movers_low=movers, movers_high=movers)
    w = dynamic_world(np.random.default_rng(seed), p)
    return Scenario.from_dict({**w.scenario, "map": w.grid})


def replan_movers(sc: Scenario, t0: float, horizon: float) -> Movers:
    mv = movers_from_obstacles(sc.obstacles, sc.vehicle.robot_radius, horizon, t0=t0)
    return Movers(mv.times - t0, mv.positions, mv.radii, mv.hull_radius)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--replans", type=int, default=40)
    ap.add_argument("--horizon", type=float, default=40.0, help="prediction horizon [s]")
    ap.add_argument("--worlds", type=int, default=20, help="arenas for the oracle timing")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    sc = arena(args.seed)
    grid = sc.grid.inflate(sc.vehicle.robot_radius + sc.grid.resolution * np.sqrt(0.5))
    assert grid.shape == (200, 200) and len(sc.obstacles) == 25
    goal = tuple(int(v) for v in grid.world_to_cell(sc.goal))
    # predictions cover --horizon seconds (the discs then stand still); arrivals up to 200 s
    params = SIPPParams(speed=sc.vehicle.v_max, horizon=200.0)
    astar = PLANNERS.make("astar")
    plan_timed(grid, (20, 100), goal, replan_movers(sc, 0.0, 5.0), params)  # compile / load
    total, build, static, found, expansions = [], [], [], 0, []
    reasons: collections.Counter = collections.Counter()
    for k in range(args.replans):
        t0 = 0.9 * k
        x = sc.start[0] + min(t0 * sc.vehicle.v_max, 17.0)
        start = tuple(int(v) for v in grid.world_to_cell([x, sc.start[1]]))
        mv = replan_movers(sc, t0, args.horizon)
        tic = time.perf_counter()
        plan = plan_timed(grid, start, goal, mv, params)
        total.append(time.perf_counter() - tic)
        tic = time.perf_counter()
        view = _check_movers(mv)
        gv = kernels.GridView(~grid.occupancy, *map(float, grid.origin), grid.resolution)
        _intervals(grid, gv, view)
        build.append(time.perf_counter() - tic)
        tic = time.perf_counter()
        astar.plan(grid, start, goal)
        static.append(time.perf_counter() - tic)
        found += plan.found
        if plan.found:
            expansions.append(plan.expansions)
        else:
            reasons[plan.reason.split(" from ")[0]] += 1
    ms = 1e3
    print(
        f"replan, 200x200 cells, 25 discs, horizon {args.horizon:g} s ({args.replans} replans, "
        f"{found} found): median {statistics.median(total) * ms:.1f} ms, best "
        f"{min(total) * ms:.1f} ms; safe intervals median {statistics.median(build) * ms:.1f} ms; "
        f"median {statistics.median(expansions):.0f} expansions when found"
    )
    for why, n in reasons.items():
        print(f"  not found ({n}): {why}")
    print(
        f"static A* on the same grid: median {statistics.median(static) * ms:.2f} ms "
        f"(SIPP / A* = {statistics.median(total) / statistics.median(static):.1f})"
    )
    # the same replans with predicted-style discs: radii growing with the age, capped
    grow_times = []
    for k in range(args.replans):
        t0 = 0.9 * k
        x = sc.start[0] + min(t0 * sc.vehicle.v_max, 17.0)
        start = tuple(int(v) for v in grid.world_to_cell([x, sc.start[1]]))
        mv = replan_movers(sc, t0, args.horizon)
        age = mv.times - mv.times[0]
        grown = mv.radii[:, None] + np.minimum(0.1 * age + 0.1 * age**2, 1.5)
        tic = time.perf_counter()
        plan_timed(grid, start, goal, mv._replace(radii=grown), params)
        grow_times.append(time.perf_counter() - tic)
    print(
        f"the same replans, discs growing by min(0.1 t + 0.1 t^2, 1.5) m: median "
        f"{statistics.median(grow_times) * ms:.1f} ms, best {min(grow_times) * ms:.1f} ms"
    )
    times, solved = [], 0
    for i in range(args.worlds):
        w = dynamic_world(np.random.default_rng([args.seed, i]))
        world = Scenario.from_dict({**w.scenario, "map": w.grid})
        tic = time.perf_counter()
        res = oracle(world)
        times.append(time.perf_counter() - tic)
        solved += res.found
    print(
        f"oracle, 220x220 cells, 5-25 discs, 100 s ({args.worlds} arenas, {solved} solvable): "
        f"median {statistics.median(times) * ms:.0f} ms, best {min(times) * ms:.0f} ms"
    )


if __name__ == "__main__":
    main()
