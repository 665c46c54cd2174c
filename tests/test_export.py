"""Route export: files read back by independent readers (gpxpy, pymavlink, shapely)."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

gpxpy = pytest.importorskip("gpxpy", reason="optional dependency usvplan[geo] not installed")
shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")
mavwp = pytest.importorskip("pymavlink.mavwp", reason="usvplan[geo] not installed")

from usvplan.cli.main import main  # noqa: E402
from usvplan.errors import ParameterError  # noqa: E402
from usvplan.export import ExportParams, build_route, export_route  # noqa: E402
from usvplan.geo import LocalFrame  # noqa: E402
from usvplan.maps.georef import save_geo_map  # noqa: E402
from usvplan.maps.grid import GridMap  # noqa: E402

FRAME = LocalFrame(37.8, -122.45)


def blocked_union(grid):
    ys, xs = np.nonzero(grid.occupancy)
    r, (x0, y0) = grid.resolution, grid.origin
    squares = shapely.box(xs * r + x0, ys * r + y0, xs * r + x0 + r, ys * r + y0 + r)
    outline = shapely.box(x0, y0, x0 + grid.width * r, y0 + grid.height * r).exterior
    return shapely.union_all(squares), outline


def legs_clearance(grid, lat, lon):
    """Exact minimum distance of the route's legs to land, from lat/lon read back."""
    x, y = FRAME.to_local(np.asarray(lat), np.asarray(lon))
    land, outline = blocked_union(grid)
    line = shapely.LineString(np.column_stack([x, y]))
    return min(land.distance(line), outline.distance(line)), line


def island_map(seed):
    rng = np.random.default_rng(seed)
    occ = np.zeros((40, 60), dtype=bool)
    for _ in range(6):
        cx, cy, r = rng.integers(8, 52), rng.integers(8, 32), rng.integers(2, 6)
        yy, xx = np.mgrid[:40, :60]
        occ |= (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
    occ[:, :3] = occ[:, -3:] = False
    return GridMap(occ, resolution=10.0, origin=(-300.0, -200.0))


def planned_path(grid):
    import usvplan

    result = usvplan.plan(grid, (1, 20), (58, 20), planner="hybrid")
    assert result.found
    return result.path


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 10_000))
def test_legs_keep_the_path_clearance_by_exact_geometry(seed):
    grid = island_map(seed)
    path = planned_path(grid)
    route = build_route(path, grid, FRAME)
    land, outline = blocked_union(grid)
    polyline = shapely.LineString(path)
    own = min(land.distance(polyline), outline.distance(polyline))  # the path, exactly
    exact, _ = legs_clearance(grid, route.lat, route.lon)
    # the legs keep what the path's polyline keeps (less 0.1 m and the lat/lon round trip)
    assert exact >= own - 0.1 - 1e-6
    assert route.clearance == pytest.approx(exact, abs=1e-6)
    assert len(route.xy) <= len(path)
    assert np.allclose(route.xy[[0, -1]], path[[0, -1]])


def test_gpx_geojson_and_mission_read_back(tmp_path):
    grid = island_map(3)
    path = planned_path(grid)
    params = ExportParams(speed=3.0, acceptance_radius=4.0)
    routes = {
        s: export_route(path, grid, FRAME, tmp_path / f"r{s}", params, planner="hybrid")
        for s in (".gpx", ".geojson", ".waypoints")
    }
    route = routes[".gpx"]
    gpx = gpxpy.parse((tmp_path / "r.gpx").read_text())
    points = gpx.routes[0].points
    assert gpx.routes[0].name == "hybrid"
    assert np.allclose([p.latitude for p in points], route.lat, atol=1e-9)
    assert np.allclose([p.longitude for p in points], route.lon, atol=1e-9)

    doc = json.loads((tmp_path / "r.geojson").read_text())
    feature = doc["features"][0]
    line = shapely.geometry.shape(feature["geometry"])
    assert line.geom_type == "LineString"
    lon, lat = np.asarray(line.coords).T
    assert feature["properties"]["planner"] == "hybrid"
    exact, local = legs_clearance(grid, lat, lon)
    assert feature["properties"]["clearance"] == pytest.approx(exact, abs=1e-6)
    assert feature["properties"]["length"] == pytest.approx(local.length, rel=1e-6)

    loader = mavwp.MAVWPLoader()
    assert loader.load(str(tmp_path / "r.waypoints")) == len(loader.wpoints)
    items = [loader.wp(k) for k in range(loader.count())]
    nav = [w for w in items[1:] if w.command == 16]
    speeds = [w.param2 for w in items if w.command == 178]
    assert (items[0].command, items[0].current) == (16, 1)
    assert np.allclose([items[0].x, items[0].y], [route.lat[0], route.lon[0]], atol=1e-6)
    assert np.allclose([w.x for w in nav], route.lat[1:], atol=1e-6)
    assert np.allclose([w.y for w in nav], route.lon[1:], atol=1e-6)
    assert all(w.param2 == 4.0 for w in nav)  # acceptance radius
    assert speeds and max(speeds) <= 3.0 + 1e-9 and min(speeds) >= 0.5 - 1e-9
    mission_clear, _ = legs_clearance(grid, [w.x for w in items if w.command == 16],
                                      [w.y for w in items if w.command == 16])  # fmt: skip
    assert mission_clear >= route.clearance - 0.2  # 6 decimals of a degree: 0.1 m


def test_turns_slow_the_legs_into_them():
    grid = GridMap(np.zeros((50, 50), dtype=bool), resolution=10.0)
    square = np.array([[5.0, 5.0], [495.0, 5.0], [495.0, 495.0], [5.0, 495.0]])
    route = build_route(square, grid, FRAME, ExportParams(speed=5.0, max_lateral_accel=0.5))
    # the circle through three corners of the square has radius 490 / sqrt(2) m
    expected = math.sqrt(0.5 * 490 / math.sqrt(2))
    assert route.speed[1] == pytest.approx(min(5.0, expected))
    assert route.speed[-1] == 5.0


def test_antimeridian_route_is_a_multilinestring(tmp_path):
    frame = LocalFrame(-17.0, 180.0)
    grid = GridMap(np.zeros((10, 40), dtype=bool), resolution=1000.0, origin=(-20000.0, -5000.0))
    path = np.array([[-15000.0, 0.0], [15000.0, 0.0]])
    export_route(path, grid, frame, tmp_path / "x.geojson")
    geometry = json.loads((tmp_path / "x.geojson").read_text())["features"][0]["geometry"]
    assert geometry["type"] == "MultiLineString"
    parts = shapely.geometry.shape(geometry)
    assert parts.geoms[0].coords[-1][0] == 180.0 and parts.geoms[1].coords[0][0] == -180.0


def test_cli_plan_in_latlon_and_export(tmp_path, capsys):
    grid = island_map(5)
    save_geo_map(grid, FRAME, tmp_path / "m.yaml")
    start = FRAME.to_geodetic(np.array([-290.0]), np.array([5.0]))
    goal = FRAME.to_geodetic(np.array([285.0]), np.array([5.0]))
    argv = ["plan", str(tmp_path / "m.yaml"), "--start-geo", f"{start[0][0]},{start[1][0]}"]
    argv += ["--goal-geo", f"{goal[0][0]},{goal[1][0]}", "--export", str(tmp_path / "r.gpx")]
    assert main(argv) == 0
    assert "start (1, 20) -> goal (58, 20)" in capsys.readouterr().out
    assert len(gpxpy.parse((tmp_path / "r.gpx").read_text()).routes[0].points) >= 2
    assert main([*argv[:-1], str(tmp_path / "r.csv")]) == 2
    assert main(["plan", str(tmp_path / "m.yaml"), "--start", "1,20", "--goal-geo", "0,0"]) == 2
    assert main(["plan", str(tmp_path / "m.yaml"), "--goal", "1,20"]) == 2
    assert not (tmp_path / "r.csv").exists()


def test_unknown_suffix_is_refused(tmp_path):
    grid = GridMap(np.zeros((3, 3), dtype=bool))
    with pytest.raises(ParameterError, match="unknown route format"):
        export_route(np.array([[0.5, 0.5], [2.5, 2.5]]), grid, FRAME, tmp_path / "r.csv")
