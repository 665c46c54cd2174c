"""``usvplan ocean``: output, exports read back by independent readers, one-line errors.

Short routes across the Strait of Dover keep the suite fast (the OSM polygons load
once per process). Ground truth: the library's own route (the CLI adds nothing to
it), gpxpy / shapely / pymavlink reading the files, the land polygons (shapely) and
the full-resolution point mask.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("roaring_landmask", reason="optional dependency usvplan[geo] not installed")
gpxpy = pytest.importorskip("gpxpy", reason="optional dependency usvplan[geo] not installed")
shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")
mavwp = pytest.importorskip("pymavlink.mavwp", reason="usvplan[geo] not installed")

from _cli import run  # noqa: E402

from usvplan.maps.coast import _point_mask  # noqa: E402
from usvplan.maps.landtiles import land_pieces  # noqa: E402
from usvplan.planning.ocean import ocean_route  # noqa: E402

DOVER, CALAIS = (51.05, 1.45), (50.97, 1.80)  # both on water, the strait between
ARGS = ("ocean", "--start-geo", "51.05,1.45", "--goal-geo", "50.97,1.80")
ECHO = ("start: 51°03.000'N 001°27.000'E (51.05, 1.45)\n"
        "goal: 50°58.200'N 001°48.000'E (50.97, 1.8)\n")  # fmt: skip


@pytest.fixture(scope="module")
def route():
    return ocean_route(DOVER, CALAIS)


def test_json_is_the_library_route(capsys, route):
    code, out, err = run(capsys, *ARGS, "--json")
    assert code == 0 and err == ECHO
    data = json.loads(out)
    assert set(data) == {
        "status", "length_m", "waypoints", "start_offset_m", "goal_offset_m", "land_samples",
        "samples", "land_legs", "times_s", "clearance_m", "clearance_requested_m", "shortfalls",
    }  # fmt: skip
    # the certified bound (828 m off Calais) is below the default mile: one stretch, named
    assert data["clearance_requested_m"] == 1852.0 and 0 < data["clearance_m"] < 1852.0
    assert [round(f["clearance"]) for f in data["shortfalls"]] == [round(data["clearance_m"])]
    near = data["clearance_m"] / 111_700.0  # no land polygon nearer the route than that
    line = shapely.LineString(np.array(data["waypoints"])[:, ::-1])
    assert land_pieces("Osm").polygon_tree.query(line, "dwithin", distance=near).size == 0
    assert data["status"] == "found" and data["length_m"] == route.length
    assert data["waypoints"] == [[a, b] for a, b in zip(route.lat, route.lon, strict=True)]
    assert data["waypoints"][0] == list(DOVER) and data["waypoints"][-1] == list(CALAIS)
    assert data["start_offset_m"] == 0.0 and data["goal_offset_m"] == 0.0
    assert data["land_samples"] == 0 and data["land_legs"] == []
    assert data["samples"] >= route.length / 10.0
    assert set(data["times_s"]) == {"total", "coarse", "refine", "prune", "check", "load",
                                    "clearance"}  # fmt: skip


def test_text_names_length_land_check_and_times(capsys, route):
    code, out, err = run(capsys, *ARGS)
    assert code == 0 and err == ECHO
    lines = out.splitlines()
    assert (
        lines[0] == f"ocean: found, length {route.length / 1000:.3f} km, {len(route.lat)} waypoints"
    )
    assert lines[1].startswith("  land check: no land (0 of ")
    assert lines[2] == "  ends moved onto water: start 0 m, goal 0 m"
    assert lines[3].startswith("  time ")


def _on_route(lat, lon, route):
    """The route's own waypoints are among the exported ones, in order, and every
    other exported point lies on the geodesic leg it splits (the pieces add up)."""
    from pyproj import Geod

    geod = Geod(ellps="WGS84")
    pairs = zip(route.lat, route.lon, strict=True)
    index = [int(np.argmin(np.hypot(lat - a, lon - b))) for a, b in pairs]
    assert np.allclose(lat[index], route.lat, atol=1e-9) and index == sorted(index)
    assert index[0] == 0 and index[-1] == len(lat) - 1
    for k in range(len(index) - 1):
        i, j = index[k], index[k + 1]
        whole = geod.inv(lon[i], lat[i], lon[j], lat[j])[2]
        parts = geod.inv(lon[i:j], lat[i:j], lon[i + 1 : j + 1], lat[i + 1 : j + 1])[2]
        assert np.sum(parts) == pytest.approx(whole, abs=1e-3 * (j - i))


def test_gpx_geojson_and_mission_read_back(tmp_path, capsys, route):
    for suffix in (".gpx", ".geojson", ".waypoints"):
        out = tmp_path / f"r{suffix}"
        code, text, err = run(capsys, *ARGS, "--export", out, "--export-speed", "3",
                              "--export-radius", "25")  # fmt: skip
        assert code == 0 and err == ECHO, suffix
        assert f"exported -> {out}: " in text and "legs rhumb, clearance " in text
        assert "under every leg reading (geodesic, rhumb, local, latlon)" in text

    points = gpxpy.parse((tmp_path / "r.gpx").read_text()).routes[0].points
    lat, lon = np.array([p.latitude for p in points]), np.array([p.longitude for p in points])
    _on_route(lat, lon, route)
    assert len(lat) > len(route.lat)  # legs of ~10 km at 51 N: readings 10 m apart, split

    feature = json.loads((tmp_path / "r.geojson").read_text())["features"][0]
    line = shapely.geometry.shape(feature["geometry"])
    assert line.geom_type == "LineString"
    assert np.allclose(np.asarray(line.coords), np.column_stack([lon, lat]))
    props = feature["properties"]
    assert props["length"] == route.length and props["planner"] == "ocean"
    assert props["acceptance_radius"] == 25.0 and props["speed"] == [3.0] * len(lat)
    assert props["legs"] == "rhumb" and props["leg_spread"] <= 10.0
    # the clearance holds for every reading: no land polygon is nearer than it to the
    # line read back (a degree, either way, is at most 111.7 km: land d degrees away
    # is within 111.7 d km), nor to its rhumb-line reading
    near = props["clearance"] / 111_700.0
    assert 0.0 < near and props["clearance_readings"] == ["geodesic", "rhumb", "local", "latlon"]
    from usvplan.export.certify import reading_polyline

    rl_lat, rl_lon, _ = reading_polyline("rhumb", lat, lon, 100.0)
    rhumb = shapely.LineString(np.column_stack([rl_lon, rl_lat]))
    for geometry in (line, rhumb):
        assert land_pieces("Osm").polygon_tree.query(geometry, "dwithin", distance=near).size == 0

    loader = mavwp.MAVWPLoader()
    assert loader.load(str(tmp_path / "r.waypoints")) == loader.count()
    items = [loader.wp(k) for k in range(loader.count())]
    nav = [w for w in items if w.command == 16]
    speeds = [w.param2 for w in items if w.command == 178]
    assert (items[0].command, items[0].current) == (16, 1)
    assert np.allclose([w.x for w in nav], lat, atol=1e-6)
    assert np.allclose([w.y for w in nav], lon, atol=1e-6)
    assert all(w.param2 == 25.0 for w in nav[1:]) and speeds == [3.0]


def test_check_agrees_with_the_export(tmp_path, capsys, route):
    out = tmp_path / "r.rtz"
    code, text, _ = run(capsys, *ARGS, "--export", out, "--json")
    written = json.loads(text)["clearance_m"]
    code, text, _ = run(capsys, "check", out, "--map", "osm", "--json")
    assert code == 0
    data = json.loads(text)
    assert data["legs_declared"] == "rhumb"
    assert min(r["clearance_m"] for r in data["readings"].values()) == pytest.approx(
        written, abs=1e-3
    )


def test_a_route_through_land_data_that_close_it_exits_1(capsys):
    # the Panama Canal is land in the OSM coastline (tests/planning/test_ocean.py)
    code, out, err = run(capsys, "ocean", "--start-geo", "8.85,-79.5", "--goal-geo",
                         "9.45,-79.95", "--levels", "2")  # fmt: skip
    assert code == 1 and out == ""
    assert err.splitlines()[2:] == [
        "usvplan: no path: no way over water between the two points (a canal the "
        "coastline closes, a lake)"
    ]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (("--start-geo", "86,0", "--goal-geo", "0,1"), "start: expected (lat, lon) [deg] within"),
        (("--start-geo", "95,0", "--goal-geo", "0,1"), "latitude 95 is beyond 90"),
        (("--start-geo", "151.3,-33.85", "--goal-geo", "0,1"), "did you mean -33.85,151.3"),
        (
            ("--start-geo", "40.4,-3.7", "--goal-geo", "51.05,1.45"),
            "start: 40°24.000'N 003°42.000'W (40.4, -3.7) is on land; the nearest open water is",
        ),
        (("--start-geo", "51.05,1.45", "--goal-geo", "51.05,1.45"), "the same point"),
        (("--start-geo", "23,10", "--goal-geo", "51.05,1.45"), "start: no open water within"),
        (
            ("--start-geo", "51.05,1.45", "--goal-geo", "50.97,1.8", "--coarse-deg", "5"),
            "coarse_deg: must be <= 1.0",
        ),
        (
            ("--start-geo", "0,-100", "--goal-geo", "0,60", "--coarse-deg", "0.001"),
            "MAX_COARSE_CELLS",
        ),
        (
            ("--start-geo", "51.05,1.45", "--goal-geo", "50.97,1.8", "--export", "r.csv"),
            "unknown route format",
        ),
        (
            (
                "--start-geo",
                "51.05,1.45",
                "--goal-geo",
                "50.97,1.8",
                "--export",
                "r.gpx",
                "--export-speed",
                "-1",
            ),
            "speed: must be > 0.0",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "ocean", *argv)
    assert code == 2 and out == ""
    # the positions understood (when they were read) come first, then the one error line
    *echo, last = err.splitlines()
    assert all(line.startswith(("start: ", "goal: ")) for line in echo) and len(echo) <= 2
    assert last.startswith("usvplan") and "error: " in last and message in last
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_the_sahara_is_far_from_water():
    assert _point_mask("Osm").contains(10.0, 23.0)  # the start of the case above is on land
