"""Routes with a clearance requirement: they stand off where they can, say where they
cannot, and the clearance they report is the exact distance to the obstacles.

Ground truth: shapely distances from the route to each blocked cell's square taken
one by one (no union, no rasterio), and hand-built maps whose answers are known.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")
pytest.importorskip("rasterio", reason="optional dependency usvplan[geo] not installed")

from usvplan.cli.main import main  # noqa: E402
from usvplan.errors import InvalidQuery  # noqa: E402
from usvplan.geo import LocalFrame  # noqa: E402
from usvplan.maps.georef import save_geo_map  # noqa: E402
from usvplan.maps.grid import GridMap  # noqa: E402
from usvplan.planning.standoff import StandoffParams, standoff_route  # noqa: E402


def exact_clearance(grid, path):
    """Least distance from the polyline to any blocked square or the map's rim."""
    line = shapely.LineString(path)
    ys, xs = np.nonzero(grid.occupancy)
    r, (ox, oy) = grid.resolution, grid.origin
    boxes = [shapely.box(ox + x * r, oy + y * r, ox + (x + 1) * r, oy + (y + 1) * r)
             for x, y in zip(xs, ys, strict=True)]  # fmt: skip
    rim = shapely.box(ox, oy, ox + grid.width * r, oy + grid.height * r).exterior
    return min([line.distance(b) for b in boxes] + [line.distance(rim)])


def headland():
    """Open water 60 x 30 cells of 10 m with a headland from the south shore."""
    occ = np.zeros((30, 60), dtype=bool)
    occ[:3] = True  # the south shore
    occ[3:14, 28:32] = True  # a headland 110 m long
    return GridMap(occ, resolution=10.0)


def test_the_route_stands_off_the_headland_the_shortest_does_not():
    grid = headland()
    shortest = standoff_route(grid, (5, 6), (55, 6), StandoffParams(clearance=60, weight=0))
    standing = standoff_route(grid, (5, 6), (55, 6), StandoffParams(clearance=60))
    assert shortest.clearance < 10.0  # it rounds the headland's tip
    # the ends are 35 m off the shore; everywhere else the route keeps the 60 m
    assert exact_clearance(grid, standing.path) == pytest.approx(standing.clearance, abs=1e-9)
    assert [round(s.clearance, 6) for s in standing.shortfalls] == [35.0, 35.0]
    middle = standing.path[(standing.path[:, 0] > 150) & (standing.path[:, 0] < 450)]
    assert len(middle) and grid.clearance(middle).min() >= 60.0 - 1e-9
    assert standing.shortfalls[0].start == 0.0 and standing.shortfalls[-1].end == pytest.approx(
        standing.length)  # fmt: skip


def test_a_narrow_channel_keeps_the_most_it_can_and_never_less_than_the_hull():
    occ = np.ones((20, 40), dtype=bool)
    occ[8:12, :] = False  # a channel 40 m wide, the rim at both ends
    grid = GridMap(occ, resolution=10.0)
    r = standoff_route(grid, (3, 9), (36, 10), StandoffParams(clearance=100, hull_radius=5))
    assert r.clearance == pytest.approx(exact_clearance(grid, r.path), abs=1e-9)
    assert r.clearance >= 5.0 and len(r.shortfalls) == 1
    with pytest.raises(InvalidQuery, match="keeps the hull's 25 m"):
        standoff_route(grid, (3, 9), (36, 10), StandoffParams(clearance=100, hull_radius=25))


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(5.0, 80.0))
def test_reported_clearance_is_exact_and_the_route_on_water(seed, clearance):
    rng = np.random.default_rng(seed)
    occ = rng.random((24, 24)) < 0.15
    occ[2, 2] = occ[21, 21] = False
    grid = GridMap(occ, resolution=5.0)
    try:
        r = standoff_route(grid, (2, 2), (21, 21), StandoffParams(clearance=clearance))
    except InvalidQuery:
        return  # no way over water: nothing to certify
    assert r.clearance == pytest.approx(exact_clearance(grid, r.path), abs=1e-9)
    assert r.clearance == 0.0 or not any(grid.occupancy[y, x] for x, y in
                                         grid.world_to_cell(r.path))  # fmt: skip
    assert all(s.clearance < clearance for s in r.shortfalls)
    assert (r.clearance >= clearance) == (not r.shortfalls)


def test_plan_clearance_on_the_cli(tmp_path, capsys):
    frame = LocalFrame(50.78, -1.15)
    save_geo_map(headland(), frame, tmp_path / "h.yaml")
    lat, lon = frame.to_geodetic(np.array([55.0, 555.0]), np.array([65.0, 65.0]))
    argv = ["plan", str(tmp_path / "h.yaml"), "--start-geo", f"{lat[0]},{lon[0]}",
            "--goal-geo", f"{lat[1]},{lon[1]}", "--clearance", "60"]  # fmt: skip
    assert main([*argv, "--json", "--export", str(tmp_path / "r.gpx")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["clearance_requested_m"] == 60.0 and data["certified_against"].startswith("the map")
    assert data["clearance_m"] == pytest.approx(exact_clearance(headland(), data["path"]))
    assert [round(f["clearance_m"], 6) for f in data["shortfalls"]] == [35.0, 35.0]
    assert data["shortfalls"][0]["at_geo"][0] == pytest.approx(50.78, abs=0.01)
    assert (tmp_path / "r.gpx").exists()
    assert main([*argv[:-1], "0.02nm"]) == 0  # 37 m: marine units
    assert "asked 37.0 m: as asked" in capsys.readouterr().out
    assert main([*argv[:-1], "auto"]) == 0  # a 0.7 km map: a harbour, 3 hull lengths
    assert "asked 15.0 m: harbour" in capsys.readouterr().out
    assert main([*argv[:-1], "1", "--hull-length", "4"]) == 2
    assert "less than the hull's half length 2 m" in capsys.readouterr().err
