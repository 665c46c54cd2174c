"""Generated worlds: geometry of the posts and movers, crossability, determinism, CLI."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from usvplan.cli.main import main
from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.sim.scenario import Scenario
from usvplan.worlds._passage import bottleneck_clearance, route_clearance
from usvplan.worlds.clutter import (
    CLUTTER_SETS,
    ClutterParams,
    clutter_difficulty,
    clutter_world,
)
from usvplan.worlds.dynamic import DynamicParams, dynamic_difficulty, dynamic_world
from usvplan.worlds.io import write_worlds


def widest_path_dijkstra(field, start, goal) -> float:
    """Independent maximin search: a max-heap on the bottleneck so far (4-connected)."""
    h, w = field.shape
    best = np.full(field.shape, -1.0)
    sx, sy = start
    best[sy, sx] = field[sy, sx]
    heap = [(-field[sy, sx], sx, sy)]
    while heap:
        neg, x, y = heapq.heappop(heap)
        if -neg < best[y, x]:
            continue
        if (x, y) == tuple(goal):
            return -neg
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            nx, ny = x + dx, y + dy
            if 0 <= nx < w and 0 <= ny < h:
                v = min(-neg, field[ny, nx])
                if v > best[ny, nx]:
                    best[ny, nx] = v
                    heapq.heappush(heap, (-v, nx, ny))
    return 0.0


@given(seed=st.integers(0, 100_000), density=st.floats(0.0, 0.6))
@settings(max_examples=60, deadline=None)
def test_bottleneck_equals_a_widest_path_dijkstra(seed, density):
    rng = np.random.default_rng(seed)
    occ = rng.random((9, 13)) < density
    field = GridMap(occ, resolution=0.5).clearance_field
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    (ay, ax), (by, bx) = free[rng.choice(len(free), 2, replace=False)]
    got = bottleneck_clearance(field, (ax, ay), (bx, by))
    assert got == widest_path_dijkstra(field, (ax, ay), (bx, by))


def grid_route(grid: GridMap, threshold: float, start, goal) -> np.ndarray:
    """A 4-connected BFS chain of cell centres with clearance >= threshold."""
    ok = grid.clearance_field >= threshold
    s = tuple(int(v) for v in grid.world_to_cell(start))
    g = tuple(int(v) for v in grid.world_to_cell(goal))
    parent = {s: None}
    frontier = [s]
    while frontier and g not in parent:
        nxt = []
        for x, y in frontier:
            for c in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if 0 <= c[0] < grid.width and 0 <= c[1] < grid.height:
                    if ok[c[1], c[0]] and c not in parent:
                        parent[c] = (x, y)
                        nxt.append(c)
        frontier = nxt
    assert g in parent
    chain = [g]
    while parent[chain[-1]] is not None:
        chain.append(parent[chain[-1]])
    return grid.cell_to_world(np.array(chain[::-1]))


@given(index=st.integers(0, 10_000))
@settings(max_examples=5, deadline=None)
def test_clutter_world_posts_fill_and_a_route_the_hull_fits(index):
    p = ClutterParams()
    w = clutter_world(np.random.default_rng([11, index]))
    grid = w.grid
    assert grid.shape == (180, 480) and grid.resolution == 0.025
    # every blocked cell centre lies in a post disc at a lattice centre of the field
    ys, xs = np.nonzero(grid.occupancy)
    pts = grid.cell_to_world(np.column_stack([xs, ys]))
    lx = np.floor((pts[:, 0] - p.approach) / p.lattice)
    ly = np.floor(pts[:, 1] / p.lattice)
    cx = p.approach + (lx + 0.5) * p.lattice
    cy = (ly + 0.5) * p.lattice
    assert np.all(np.hypot(pts[:, 0] - cx, pts[:, 1] - cy) < 0.075)
    assert np.all((pts[:, 0] > p.approach) & (pts[:, 0] < p.approach + p.field))
    # the fill counts lattice posts: each post covers the same 32 cells here
    posts = len(set(zip(lx.tolist(), ly.tolist(), strict=True)))
    assert posts / 900 == pytest.approx(w.meta["fill"], abs=1e-4)
    assert 0.10 <= w.meta["fill"] <= 0.35
    assert abs(w.meta["fill"] - w.meta["target_fill"]) <= 0.025
    # a concrete route: its polyline keeps half the passage width on the exact geometry
    start, goal = np.array(w.scenario["start"][:2]), np.array(w.scenario["goal"])
    half = w.meta["passage_width_m"] / 2 - 5e-5  # meta keeps 4 decimals
    assert half >= 0.2 - 5e-5
    route = grid_route(grid, half + grid.resolution / 2, start, goal)
    t = np.linspace(0, 1, 6)[:, None]
    dense = (route[:-1, None, :] * (1 - t) + route[1:, None, :] * t).reshape(-1, 2)
    assert grid.clearance(dense).min() >= half - 1e-9
    assert w.meta["difficulty"] == clutter_difficulty(w.meta["passage_width_m"])
    assert math.dist(start, goal) == 10.0


def test_passage_width_is_the_widest_route():
    """A disc a little wider than the reported passage cannot get through at all."""
    w = clutter_world(np.random.default_rng([11, 3]))
    half = w.meta["passage_width_m"] / 2
    blocked = w.grid.inflate(half + 2 * w.grid.resolution)
    labels, _ = ndimage.label(~blocked.occupancy)
    s = w.grid.world_to_cell(w.scenario["start"][:2])
    g = w.grid.world_to_cell(w.scenario["goal"])
    assert labels[s[1], s[0]] != labels[g[1], g[0]]
    exact = route_clearance(w.grid, np.array([1.0, 2.25]), np.array([11.0, 2.25]))
    assert exact == pytest.approx(half, abs=5e-5)


@pytest.mark.parametrize("index", [0, 5])
def test_passage_world_bottleneck_is_within_the_stated_width(index):
    """Every route of a passages world passes a gap of 0.40-0.42 m (the best one too), its
    posts are lattice posts moved by at most the jitter, and its draw is reproducible."""
    p = CLUTTER_SETS["passages"]
    w = clutter_world(np.random.default_rng([13, index]), p)
    start, goal = np.array(w.scenario["start"][:2]), np.array(w.scenario["goal"])
    grid = w.grid
    s = tuple(int(v) for v in grid.world_to_cell(start))
    g = tuple(int(v) for v in grid.world_to_cell(goal))
    # an independent widest-path search on the exact clearance field, less half a cell
    best = widest_path_dijkstra(grid.clearance_field, s, g) - grid.resolution / 2
    assert 0.2 <= best < 0.21
    assert w.meta["passage_width_m"] == pytest.approx(2 * best, abs=5e-5)
    assert w.meta["difficulty"] == "hard" and 0.20 <= w.meta["fill"] <= 0.35
    # a disc wider than the passage by two cells cannot cross at all: no wider way round
    labels, _ = ndimage.label(~grid.inflate(best + 2 * grid.resolution).occupancy)
    assert labels[s[1], s[0]] != labels[g[1], g[0]]
    # every blocked cell centre lies in a post disc (0.075 m) moved <= jitter in x and y
    ys, xs = np.nonzero(grid.occupancy)
    pts = grid.cell_to_world(np.column_stack([xs, ys]))
    reach = 0.075 + p.jitter * math.sqrt(2) + 1e-9
    lattice_x = p.approach + (np.floor((pts[:, 0] - p.approach) / p.lattice) + 0.5) * p.lattice
    lattice_y = (np.floor(pts[:, 1] / p.lattice) + 0.5) * p.lattice
    near = np.full(len(pts), np.inf)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            d = np.hypot(
                pts[:, 0] - lattice_x - dx * p.lattice, pts[:, 1] - lattice_y - dy * p.lattice
            )
            near = np.minimum(near, d)
    assert near.max() <= reach
    assert clutter_world(np.random.default_rng([13, index]), p).grid == grid


def test_passage_set_files_and_bad_sets(tmp_path, capsys):
    paths = write_worlds("clutter", 1, 2, tmp_path, variant="passages")
    assert [q.name for q in paths] == ["clutter_passages_0000.yaml"]
    sc = Scenario.from_yaml(paths[0])
    assert sc.grid == clutter_world(np.random.default_rng([2, 0]), CLUTTER_SETS["passages"]).grid
    with pytest.raises(ParameterError, match="unknown dynamic set 'passages'"):
        write_worlds("dynamic", 1, 0, tmp_path, variant="passages")
    for kind in ("dynamic", "encounters"):
        argv = ["worlds", kind, "--set", "passages", "--out", str(tmp_path / "x")]
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--set" in err[0]
    with pytest.raises(ParameterError, match="passage_high"):
        ClutterParams(passage_high=0.4)


def test_difficulty_classes():
    assert [clutter_difficulty(v) for v in (0.4, 0.45, 0.59, 0.6)] == [
        "hard",
        "medium",
        "medium",
        "easy",
    ]
    assert [dynamic_difficulty(v) for v in (5.0, 12.0, 21.9, 22.0)] == [
        "easy",
        "medium",
        "medium",
        "hard",
    ]


@given(index=st.integers(0, 10_000))
@settings(max_examples=10, deadline=None)
def test_dynamic_world_movers_loop_inside_the_walls_clear_of_the_start(index):
    p = DynamicParams()
    w = dynamic_world(np.random.default_rng([5, index]))
    sc = Scenario.from_dict({**w.scenario, "map": w.grid, "meta": w.meta})
    assert 5 <= len(sc.obstacles) <= 25 == p.movers_high
    assert sc.vehicle.robot_radius == 0.2 and sc.vehicle.v_max == 0.5
    assert math.dist(sc.start[:2], sc.goal) == pytest.approx(20.0, abs=1e-12)
    speeds = []
    start = np.array(sc.start[:2])
    for ob in sc.obstacles:
        assert ob.radius == 0.5
        # the disc stays inside the walls (knots inside a convex box: segments too)
        assert np.all(ob.points >= 0.5) and np.all(ob.points <= p.side - 0.5)
        step = np.hypot(*np.diff(ob.points, axis=0).T) / np.diff(ob.times)
        assert np.all(step <= 2.0 + 1e-6) and np.all(step >= 0.5 * 0.9)
        speeds.append(step.max())
        t = np.linspace(0.0, p.clear_time, 61)
        assert np.min(np.hypot(*(ob.position(t) - start).T)) > 0.5 + 0.2 + p.start_gap
        if ob.loop:
            period = ob.times[-1] - ob.times[0]
            np.testing.assert_allclose(ob.points[0], ob.points[-1])
            q = np.linspace(0, 100, 37)
            np.testing.assert_allclose(ob.position(q + period), ob.position(q), atol=1e-9)
        else:
            assert ob.times[-1] >= 110.0
    assert w.meta["difficulty"] == dynamic_difficulty(w.meta["flux_mps"])
    assert w.meta["movers"] == len(sc.obstacles)


def test_same_seed_same_files_other_seed_other_worlds(tmp_path):
    a = write_worlds("dynamic", 2, 3, tmp_path / "a")
    b = write_worlds("dynamic", 2, 3, tmp_path / "b")
    c = write_worlds("dynamic", 2, 4, tmp_path / "c")
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    assert a[0].read_bytes() != c[0].read_bytes()
    one = write_worlds("clutter", 1, 3, tmp_path / "d")
    two = write_worlds("clutter", 2, 3, tmp_path / "e")
    assert one[0].read_bytes() == two[0].read_bytes()  # world i does not depend on count
    assert (tmp_path / "e" / "clutter_0001.png").exists()
    sc = Scenario.from_yaml(two[1])
    assert sc.grid == clutter_world(np.random.default_rng([3, 1])).grid


def test_cli_worlds_and_bad_input(tmp_path, capsys):
    assert main(["worlds", "clutter", "--count", "2", "--seed", "1", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.strip() == f"2 clutter worlds in {tmp_path}"
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "clutter_0000.png",
        "clutter_0000.yaml",
        "clutter_0001.png",
        "clutter_0001.yaml",
    ]
    for argv in (["--count", "0"], ["--seed", "-1"]):
        assert main(["worlds", "dynamic", *argv, "--out", str(tmp_path / "x")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and argv[0] in err[0]
    assert not (tmp_path / "x").exists()
    with pytest.raises(ParameterError, match="unknown world kind"):
        write_worlds("maze", 1, 0, tmp_path)
