"""Optimal planners against the Moving AI benchmark's optimal lengths (external truth).

Every scenario of the small maps, a seeded sample of 200 per large map (the
benchmark script ``benchmarks/planners.py`` runs all of them). Skips with a reason
when ../shared/data is absent.
"""

from __future__ import annotations

import numpy as np
import pytest

from usvplan.cli.bench import _optimal_fields, printed_tolerances
from usvplan.maps.formats.movingai import read_movingai_map, read_scen
from usvplan.planning import PLANNERS

SMALL = {
    "movingai/small/random-32-32-20.map": "movingai/small/random-32-32-20-random-1.scen",
    "movingai/dao/arena.map": "movingai/dao/arena.map.scen",
}
LARGE = {
    "movingai/dao/lak304d.map": "movingai/dao/lak304d.map.scen",
    "movingai/street/Boston_0_256.map": "movingai/street/Boston_0_256.map.scen",
    "movingai/random/random512-20-0.map": "movingai/random/random512-20-0.map.scen",
    "movingai/maze/maze512-1-0.map": "movingai/maze/maze512-1-0.map.scen",
}
SAMPLE = 200


def _check(shared_data, map_name: str, scen_name: str, planner_name: str, sample: int | None):
    grid = read_movingai_map(shared_data / map_name)
    scen_path = shared_data / scen_name
    scenarios = read_scen(scen_path, grid.height, width=grid.width)
    tolerances = printed_tolerances(_optimal_fields(str(scen_path)))
    if sample is not None:
        rng = np.random.default_rng(20261213)
        picks = rng.choice(len(scenarios), size=min(sample, len(scenarios)), replace=False)
        scenarios = [scenarios[i] for i in sorted(picks)]
    planner = PLANNERS.make(planner_name)
    bad = []
    for sc in scenarios:
        result = planner.plan(grid, sc.start, sc.goal)
        tol = max(1e-6 * sc.optimal, tolerances[sc.index])
        if not result.found or abs(result.length - sc.optimal) > tol:
            bad.append((sc.index, sc.start, sc.goal, sc.optimal, result.length))
    assert not bad, f"{len(bad)} of {len(scenarios)} differ, e.g. {bad[:3]}"


@pytest.mark.parametrize("planner_name", ["astar", "dijkstra", "jps"])
@pytest.mark.parametrize("map_name", sorted(SMALL))
def test_small_maps_every_scenario(shared_data, map_name, planner_name):
    _check(shared_data, map_name, SMALL[map_name], planner_name, sample=None)


@pytest.mark.parametrize("planner_name", ["astar", "dijkstra", "jps"])
@pytest.mark.parametrize("map_name", sorted(LARGE))
def test_large_maps_seeded_sample(shared_data, map_name, planner_name):
    _check(shared_data, map_name, LARGE[map_name], planner_name, sample=SAMPLE)


def test_jps_expands_fewer_nodes_than_astar(shared_data):
    """JPS's point: on the open street map it expands far fewer nodes for the same length."""
    grid = read_movingai_map(shared_data / "movingai/street/Boston_0_256.map")
    scen = read_scen(shared_data / LARGE["movingai/street/Boston_0_256.map"], grid.height)
    longest = max(scen, key=lambda s: s.optimal)
    a = PLANNERS.make("astar").plan(grid, longest.start, longest.goal)
    j = PLANNERS.make("jps").plan(grid, longest.start, longest.goal)
    assert abs(a.length - j.length) < 1e-9
    assert j.expansions * 5 < a.expansions
