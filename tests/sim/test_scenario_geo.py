"""Scenario start_geo / goal_geo and `usvplan simulate --export`."""

import numpy as np
import pytest
import yaml

pytest.importorskip("pyproj", reason="optional dependency usvplan[geo] not installed")
gpxpy = pytest.importorskip("gpxpy", reason="optional dependency usvplan[geo] not installed")

from usvplan.cli.main import main  # noqa: E402
from usvplan.errors import ScenarioError  # noqa: E402
from usvplan.geo import LocalFrame  # noqa: E402
from usvplan.maps.georef import save_geo_map  # noqa: E402
from usvplan.maps.grid import GridMap  # noqa: E402
from usvplan.sim.scenario import load_scenario  # noqa: E402

FRAME = LocalFrame(43.3, 5.35)


def write_scenario(tmp_path, **keys):
    occ = np.zeros((12, 30), dtype=bool)
    occ[4:8, 12:16] = True
    save_geo_map(GridMap(occ, resolution=2.0), FRAME, tmp_path / "harbour.yaml")
    doc = {"map": "harbour.yaml", "planner": "astar", "time_limit": 60.0, **keys}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(doc))
    return tmp_path / "s.yaml"


def latlon(x, y):
    lat, lon = FRAME.to_geodetic(np.array([x]), np.array([y]))
    return [float(lat[0]), float(lon[0])]


def test_geo_endpoints_become_world_points(tmp_path):
    path = write_scenario(tmp_path, start_geo=[*latlon(3.0, 12.0), 0.0], goal_geo=latlon(55, 12))
    sc = load_scenario(path)
    assert sc.start[:2] == pytest.approx((3.0, 12.0), abs=1e-6)
    assert sc.goal == pytest.approx((55.0, 12.0), abs=1e-6)


@pytest.mark.parametrize(
    ("keys", "needle"),
    [
        ({"start": [3, 12, 0], "start_geo": [43.3, 5.35, 0], "goal": [5, 5]}, "not both"),
        ({"start_geo": [43.3, 5.35], "goal": [5, 5]}, "lat, lon, heading_deg"),
        ({"start_geo": [95.0, 5.35, 0], "goal": [5, 5]}, "not a latitude"),
    ],
)
def test_bad_geo_endpoints(tmp_path, keys, needle):
    with pytest.raises(ScenarioError, match=needle):
        load_scenario(write_scenario(tmp_path, **keys))


def test_plain_map_has_no_georeference(tmp_path):
    doc = {"map": {"rows": ["...", "..."]}, "start_geo": [0, 0, 0], "goal": [2.5, 0.5]}
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(ScenarioError, match="no georeference"):
        load_scenario(tmp_path / "p.yaml")


def test_simulate_exports_the_global_route(tmp_path):
    path = write_scenario(tmp_path, start_geo=[*latlon(3.0, 12.0), 0.0], goal_geo=latlon(20, 20))
    out = tmp_path / "route.gpx"
    assert main(["simulate", str(path), "--out", str(tmp_path / "run"), "--export", str(out)]) == 0
    points = gpxpy.parse(out.read_text()).routes[0].points
    assert [points[0].latitude, points[0].longitude] == pytest.approx(latlon(3.0, 12.0), abs=1e-6)
    bad = str(tmp_path / "x.csv")  # not a route format (.kml is one since the RTZ/KML work)
    assert main(["simulate", str(path), "--out", str(tmp_path / "r2"), "--export", bad]) == 2


@pytest.mark.parametrize(("course", "heading"), [(0.0, 90.0), (90.0, 0.0), (225.0, -135.0)])
def test_a_compass_course_becomes_the_heading(tmp_path, course, heading):
    # a compass course is clockwise from true north; the heading counter-clockwise from
    # east (x); a local frame's grid north is true north up to the meridian convergence,
    # under 1e-4 degrees 12 m from its origin
    path = write_scenario(tmp_path, start_geo=latlon(3.0, 12.0), course_deg=course,
                          goal_geo=latlon(55, 12))  # fmt: skip
    assert np.degrees(load_scenario(path).start[2]) == pytest.approx(heading, abs=1e-3)


@pytest.mark.parametrize(
    ("keys", "needle"),
    [
        ({"start": [3, 12, 0], "goal": [5, 5], "course_deg": 90}, "goes with start_geo"),
        ({"start_geo": [43.3, 5.35, 0], "course_deg": 90, "goal": [5, 5]}, r"\[lat, lon\]"),
        ({"start_geo": [43.3, 5.35], "course_deg": "east", "goal": [5, 5]}, "compass course"),
    ],
)
def test_bad_courses_say_why(tmp_path, keys, needle):
    with pytest.raises(ScenarioError, match=needle):
        load_scenario(write_scenario(tmp_path, **keys))
