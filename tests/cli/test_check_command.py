"""``usvplan check``: agrees with an independent polygon test on files usvplan writes and
on hand-made bad files (a leg cut across a headland is found, with its position).

Ground truth: shapely on the leg densified every 5 m along its reading and the land in
a transverse Mercator frame at the scene (not the checker's chords and bounds); the
map of a `plan` export is a geo-referenced grid whose blocked squares are the land.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")
pyproj = pytest.importorskip("pyproj", reason="optional dependency usvplan[geo] not installed")
gpxpy = pytest.importorskip("gpxpy", reason="optional dependency usvplan[geo] not installed")

from _cli import run  # noqa: E402

from usvplan.export import EXPORTERS  # noqa: E402
from usvplan.export.certify import reading_polyline  # noqa: E402
from usvplan.export.route import Route  # noqa: E402
from usvplan.geo import LocalFrame  # noqa: E402
from usvplan.maps.georef import save_geo_map  # noqa: E402
from usvplan.maps.grid import GridMap  # noqa: E402

# a headland reaching north-east into the sea off 50 N: a 2 x 3 km block and a spit
HEADLAND = shapely.Polygon([(0.0, 50.0), (0.03, 50.0), (0.03, 50.02), (0.045, 50.028),
                            (0.02, 50.027), (0.0, 50.027)])  # fmt: skip
FRAME = pyproj.Proj("+proj=tmerc +ellps=WGS84 +lat_0=50.02 +lon_0=0.02")


def write_land(tmp_path):
    doc = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "properties": {}, "geometry": shapely.geometry.mapping(HEADLAND)}
        ],
    }
    (tmp_path / "land.geojson").write_text(json.dumps(doc))
    return tmp_path / "land.geojson"


def independent(lat, lon, reading):
    """(distance [m], first land point (lat, lon) or None) by shapely in FRAME."""
    la, lo, _ = reading_polyline(reading, np.asarray(lat, float), np.asarray(lon, float), 5.0)
    line = shapely.LineString(np.column_stack(FRAME(lo, la)))
    land = shapely.transform(shapely.segmentize(HEADLAND, 5e-5),
                             lambda c: np.column_stack(FRAME(*c.T)))  # fmt: skip
    inter = line.intersection(land)
    if inter.is_empty:
        return line.distance(land), None
    first = min(shapely.get_parts(inter), key=lambda g: line.project(shapely.Point(g.coords[0])))
    x, y = first.coords[0]
    lo, la = FRAME(x, y, inverse=True)
    return 0.0, (la, lo)


def fake_route(lat, lon):
    n = len(lat)
    return Route(np.full((n, 2), np.nan), np.asarray(lat, float), np.asarray(lon, float),
                 np.full(n, 2.0), 0.0, 0.0, 5.0, "hand-made", "rhumb")  # fmt: skip


CUT = ([50.035, 50.035, 50.015], [-0.01, 0.05, 0.035])  # the second leg cuts the spit by 25 m
CLEAR = ([50.035, 50.035, 50.01], [-0.01, 0.06, 0.06])


@pytest.mark.parametrize("suffix", [".gpx", ".rtz", ".geojson", ".waypoints", ".kml"])
def test_a_leg_cut_across_a_headland_is_found_with_its_position(tmp_path, capsys, suffix):
    land = write_land(tmp_path)
    EXPORTERS[suffix](fake_route(*CUT), tmp_path / f"cut{suffix}")
    code, out, err = run(capsys, "check", tmp_path / f"cut{suffix}", "--map", land, "--json")
    assert code == 1 and err == ""
    data = json.loads(out)
    assert not data["clear"]
    for reading, r in data["readings"].items():
        _, first = independent(*CUT, reading)
        assert first is not None and r["land_legs"] == [1]
        # the entry point onto land, to a metre (5 m sampling of the independent line)
        lat, lon = r["land_at"]
        gap = pyproj.Geod(ellps="WGS84").inv(lon, lat, first[1], first[0])[2]
        assert gap < 3.0, (reading, gap)


@pytest.mark.parametrize("suffix", [".gpx", ".rtz", ".geojson"])
def test_a_clear_route_has_the_clearance_shapely_finds(tmp_path, capsys, suffix):
    land = write_land(tmp_path)
    EXPORTERS[suffix](fake_route(*CLEAR), tmp_path / f"ok{suffix}")
    code, out, _ = run(capsys, "check", tmp_path / f"ok{suffix}", "--map", land, "--json")
    assert code == 0
    for reading, r in json.loads(out)["readings"].items():
        distance, first = independent(*CLEAR, reading)
        assert first is None and r["clearance_m"] == pytest.approx(distance, abs=0.05)
    code, out, _ = run(capsys, "check", tmp_path / f"ok{suffix}", "--map", land)
    assert out.splitlines()[-1] == "  verdict: clear under every reading"


def island_map():
    occ = np.zeros((60, 80), dtype=bool)
    yy, xx = np.mgrid[:60, :80]
    occ |= (xx - 40) ** 2 + (yy - 30) ** 2 <= 15**2  # a round island in the middle
    return GridMap(occ, resolution=10.0, origin=(-400.0, -300.0))


def test_a_plan_export_is_clear_under_every_reading_of_its_own_map(tmp_path, capsys):
    grid, frame = island_map(), LocalFrame(-33.9, 18.4)
    save_geo_map(grid, frame, tmp_path / "m.yaml")
    lat, lon = frame.to_geodetic(np.array([-380.0, 380.0]), np.array([0.0, 0.0]))
    ends = [f"--start-geo={lat[0]},{lon[0]}", f"--goal-geo={lat[1]},{lon[1]}"]  # 33.9 S
    ys, xs = np.nonzero(grid.occupancy)
    squares = shapely.union_all(shapely.box(xs * 10 - 400, ys * 10 - 300,
                                            xs * 10 - 390, ys * 10 - 290))  # fmt: skip
    for suffix in (".rtz", ".gpx"):
        out = tmp_path / f"r{suffix}"
        code, _, err = run(capsys, "plan", tmp_path / "m.yaml", "--planner", "theta_star",
                           *ends, "--export", out)  # fmt: skip
        assert code == 0 and "under every leg reading" in err
        code, text, _ = run(capsys, "check", out, "--map", tmp_path / "m.yaml", "--json")
        assert code == 0
        readings = json.loads(text)["readings"]
        # independent: the waypoints read back (ElementTree), in the map frame, against
        # the blocked squares (shapely)
        import xml.etree.ElementTree as ET

        tag = "rtept" if suffix == ".gpx" else "position"
        pts = [e for e in ET.parse(out).getroot().iter() if e.tag.endswith(tag)]
        x, y = frame.to_local(np.array([float(e.get("lat")) for e in pts]),
                              np.array([float(e.get("lon")) for e in pts]))  # fmt: skip
        exact = shapely.LineString(np.column_stack([x, y])).distance(squares)
        assert exact > 0
        for reading, r in readings.items():
            assert r["clearance_m"] == pytest.approx(exact, abs=0.01), reading
    stated = gpxpy.parse((tmp_path / "r.gpx").read_text()).routes[0].description
    assert f"clearance {min(r['clearance_m'] for r in readings.values()):.2f} m holds" in stated


def test_rtz_cross_track_limits_are_each_legs_own_clearance(tmp_path):
    import xml.etree.ElementTree as ET

    from usvplan.export import write_route
    from usvplan.export.certify import polygon_land

    route = fake_route([50.035, 50.035, 50.05, 50.09], [-0.01, 0.05, 0.1, 0.1])
    written = write_route(route, tmp_path / "r.rtz", polygon_land([HEADLAND]))
    root = ET.parse(tmp_path / "r.rtz").getroot()
    xtd = [float(e.get("portsideXTD")) * 1852 for e in root.iter() if e.tag.endswith("leg")]
    assert len(xtd) == len(written.lat) - 1
    assert min(xtd) == pytest.approx(written.clearance, abs=0.01)
    assert max(xtd) > 2 * min(xtd)  # the legs far from the headland get more room
    for k, limit in enumerate(xtd):  # each leg's limit is no more than its own clearance
        distance, first = independent(written.lat[k : k + 2], written.lon[k : k + 2], "rhumb")
        assert first is None and limit <= distance + 0.01


@pytest.mark.parametrize(
    "argv, message",
    [
        (["missing.gpx", "--map", "osm"], "no such file"),
        (["r.txt", "--map", "osm"], "unknown route format"),
        (["ok.gpx", "--map", "nowhere.geojson"], "neither osm"),
        (["ok.gpx", "--map", "LAND", "--readings", "straight"], "expected readings"),
        (["ok.gpx", "--map", "LAND", "--spacing", "0"], "--spacing"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    land = write_land(tmp_path)
    EXPORTERS[".gpx"](fake_route(*CLEAR), tmp_path / "ok.gpx")
    (tmp_path / "r.txt").write_text("")
    argv = [str(land) if a == "LAND" else (str(tmp_path / a) if "." in a else a) for a in argv]
    code, _, err = run(capsys, "check", *argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
