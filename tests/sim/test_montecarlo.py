"""Random scenarios on any map, and closed-loop runs on the shared real maps."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy import ndimage

from usvplan.errors import ScenarioError
from usvplan.maps.grid import GridMap
from usvplan.maps.io import load_map
from usvplan.sim.montecarlo import (
    HARBOUR_USV,
    SMALL_ROBOT,
    crossing_scenario,
    pick_preset,
    run_batch,
    water_pairs,
)


def islands(seed: int) -> GridMap:
    rng = np.random.default_rng(seed)
    occ = rng.random((30, 40)) < 0.08
    return GridMap(ndimage.binary_dilation(occ, iterations=1), resolution=2.0, origin=(5.0, -3.0))


@given(seed=st.integers(0, 10_000))
@settings(max_examples=40, deadline=None)
def test_water_pairs_keep_the_clearance_in_one_region_far_apart(seed):
    grid = islands(seed % 7)
    rng = np.random.default_rng(seed)
    try:
        pairs = water_pairs(grid, clearance=3.0, count=5, rng=rng)
    except ScenarioError:
        return  # a map without such water: the error is the answer
    clear = grid.clearance_field >= 3.0
    labels, _ = ndimage.label(clear)
    regions = set()
    for a, b in pairs:
        assert math.dist(a, b) >= 0.3 * 40 * 2.0
        for p in (a, b):
            cx, cy = grid.world_to_cell(p)
            assert clear[cy, cx] and float(grid.clearance(p)) >= 3.0
            regions.add(labels[cy, cx])
    assert len(regions) == 1
    again = water_pairs(grid, 3.0, 5, np.random.default_rng(seed))
    assert np.array_equal(np.array(pairs), np.array(again))  # same seed, same pairs


def test_water_pairs_without_water_is_an_error():
    grid = GridMap(np.ones((5, 5), dtype=bool))
    with pytest.raises(ScenarioError, match="no water cell keeps"):
        water_pairs(grid, 1.0, 3, np.random.default_rng(0))
    tiny = GridMap(np.zeros((3, 3), dtype=bool))
    with pytest.raises(ScenarioError, match="found 0 of 2"):
        water_pairs(tiny, 0.5, 2, np.random.default_rng(0), min_fraction=5.0, max_tries=50)


@given(seed=st.integers(0, 10_000))
@settings(max_examples=60, deadline=None)
def test_discs_cross_the_route_when_the_usv_gets_there(seed):
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(0, 100, 2), rng.uniform(0, 100, 2)
    assume(math.dist(a, b) >= 1.0)
    v_max, hull = 2.0, 0.5
    base = {"vehicle": {"v_max": v_max, "robot_radius": hull}}
    sc = crossing_scenario(base, "map.yaml", a, b, rng, max_discs=4)
    dist = math.dist(a, b)
    assert sc["time_limit"] == pytest.approx(4.0 * dist / v_max + 60.0)
    assert sc["start"][2] == pytest.approx(math.degrees(math.atan2(*(b - a)[::-1])))
    assert len(sc["obstacles"]) <= 4
    u = (b - a) / dist
    for disc in sc["obstacles"]:
        p0, vel = np.array(disc["start"]), np.array(disc["velocity"])
        # defaults scaled to the vehicle: 0.2-0.6 v_max, 1-2 hull radii
        assert 0.2 * v_max <= np.hypot(*vel) <= 0.6 * v_max and hull <= disc["radius"] <= 2 * hull
        assert math.dist(p0, a) > disc["radius"] + 2 * hull  # not on top of the USV at t = 0
        # the time it meets the start-goal line, and where along it the USV is then
        side = (p0 - a)[0] * u[1] - (p0 - a)[1] * u[0]
        closing = vel[0] * u[1] - vel[1] * u[0]
        t = -side / closing
        f = v_max * t / dist
        assert 0.2 - 1e-9 <= f <= 0.8 + 1e-9
        np.testing.assert_allclose(p0 + vel * t, a + f * (b - a), atol=1e-6)


@pytest.mark.parametrize(
    ("rel", "base", "speeds", "radii"),
    [
        ("rosmaps/nav2/depot.yaml", SMALL_ROBOT, (0.2, 0.5), (0.2, 0.4)),
        ("coast/nz_linz_topo50/wellington_harbour_25m.yaml", HARBOUR_USV, (2.0, 4.0), (20, 60)),
    ],
)
def test_closed_loop_on_real_maps_reaches_and_keeps_the_margins(
    shared_data, rel, base, speeds, radii
):
    grid = load_map(shared_data / rel)
    rng = np.random.default_rng(1)
    for row in run_batch(grid, base, 4, rng, disc_speed=speeds, disc_radius=radii):
        assert row["outcome"] == "reached", (rel, row)
        assert row["min_dist_static_m"] >= base["dwa"]["static_margin"] - 1e-3
        if row["min_dist_moving_m"] is not None:
            assert row["min_dist_moving_m"] >= base["dwa"]["safety_margin"] - 1e-3


@pytest.mark.parametrize(
    ("rel", "preset"),
    [
        ("rosmaps/nav2/depot.yaml", "small"),
        ("rosmaps/nav2/warehouse.yaml", "small"),
        ("rosmaps/willow_garage/willow-full-0.05.yaml", "small"),
        ("coast/nz_linz_topo50/wellington_harbour_25m.yaml", "harbour"),
        ("coast/nz_linz_topo50/cook_strait_100m.yaml", "harbour"),
        ("coast/globe_land_mask/oresund_500m.yaml", "harbour"),
    ],
)
def test_auto_preset_is_the_one_chosen_by_hand_for_each_real_map(shared_data, rel, preset):
    # benchmarks/real_maps.py pairs each shared map with its preset by hand
    assert pick_preset(load_map(shared_data / rel)) == preset


def test_auto_preset_on_small_maps_and_a_narrow_coast():
    paper = load_map(Path(__file__).resolve().parents[2] / "scenarios/maps/paper_40x40.txt")
    assert pick_preset(paper) == "small"  # 40 m of 1 m cells: its most open water is 7.5 m
    channel = np.ones((40, 400), dtype=bool)
    channel[19:21] = False  # a channel 2 cells of 25 m wide, 10 km long: narrower than 72 m
    assert pick_preset(GridMap(channel, resolution=25.0)) == "harbour"  # too big for small
    with pytest.raises(ScenarioError, match=r"keeps 36 m .*most open water is 12.5 m"):
        water_pairs(GridMap(channel, resolution=25.0), 36.0, 1, np.random.default_rng(0))
