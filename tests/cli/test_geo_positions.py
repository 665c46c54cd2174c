"""Positions in and out: `--start-geo` as a skipper types it, lat/lon in every message
about an end, `--snap`, `plan --json` and the simulator's trace in latitude/longitude,
the driven track as GPX.

Ground truth: hand-computed degrees (33 51.0 S = -33.85 exactly), the frame's own
projection (pyproj) for cells and positions, gpxpy reading the files back.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

pytest.importorskip("pyproj", reason="optional dependency usvplan[geo] not installed")
gpxpy = pytest.importorskip("gpxpy", reason="optional dependency usvplan[geo] not installed")

from _cli import run  # noqa: E402

from usvplan.errors import ParameterError  # noqa: E402
from usvplan.geo import LocalFrame  # noqa: E402
from usvplan.maps.georef import save_geo_map  # noqa: E402
from usvplan.maps.grid import GridMap  # noqa: E402
from usvplan.marine import format_position, parse_length, parse_position  # noqa: E402

SYDNEY = LocalFrame(-33.85, 151.25)  # a southern, eastern map: negative latitudes


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("-33.85,151.25", (-33.85, 151.25)),
        ("33.85S,151.25E", (-33.85, 151.25)),
        ("S33.85 E151.25", (-33.85, 151.25)),
        ("33 51.0 S, 151 15.0 E", (-33.85, 151.25)),
        ("33°51'S 151°15'E", (-33.85, 151.25)),
        ("151°15.0'E, 33°51.0'S", (-33.85, 151.25)),
        ("50°47'24\"N, 001°06'36\"W", (50.79, -1.11)),
        ("0,-0.5", (0.0, -0.5)),
    ],
)
def test_positions_as_written(text, expected):
    assert parse_position(text) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("151.25,-33.85", "latitude 151.25 is beyond 90; did you mean -33.85,151.25"),
        ("95,10", "latitude 95 is beyond 90"),
        ("10,190", "longitude 190 is beyond 180"),
        ("33 S, 40 N", "two latitudes"),
        ("33 61 S, 151 E", "minutes are below 60"),
        ("-33 S, 151 E", "a minus sign and a hemisphere letter"),
        ("33.85;151.25", "expected LAT,LON"),
        ("abc,def", "is not degrees"),
    ],
)
def test_impossible_positions_say_why(text, needle):
    with pytest.raises(ParameterError, match=needle.replace("(", r"\(").replace("?", r"\?")):
        parse_position(text)


@given(st.floats(-89.99, 89.99), st.floats(-179.99, 179.99))
def test_degrees_minutes_read_back(lat, lon):
    # format_position rounds to 0.001' = 1/60000 degree; reading it back loses no more
    back = parse_position(format_position(lat, lon).replace(" ", ", "))
    assert back == pytest.approx((lat, lon), abs=0.5 / 60000 + 1e-9)


def test_lengths_in_marine_units():
    assert parse_length("1 nm") == 1852.0 and parse_length("3 cables") == pytest.approx(555.6)
    with pytest.raises(ParameterError, match="expected a number with a unit"):
        parse_length("3 furlongs")


def sydney_map(tmp_path, land_x=None):
    """A 2 km x 1 km map at 10 m on SYDNEY: water, with land east of ``land_x`` [m]."""
    occ = np.zeros((100, 200), dtype=bool)
    if land_x is not None:
        occ[:, int((land_x + 1000) / 10) :] = True
    save_geo_map(GridMap(occ, resolution=10.0, origin=(-1000.0, -500.0)), SYDNEY,
                 tmp_path / "m.yaml")  # fmt: skip
    return tmp_path / "m.yaml"


def geo(x, y):
    lat, lon = SYDNEY.to_geodetic(np.array([float(x)]), np.array([float(y)]))
    return f"{lat[0]:.7f},{lon[0]:.7f}"


def test_negative_positions_as_separate_words_echo_and_json(tmp_path, capsys):
    path = sydney_map(tmp_path)
    code, out, err = run(capsys, "plan", path, "--start-geo", geo(-795, 5), "--goal-geo",
                         geo(800, 100), "--json")  # fmt: skip
    assert code == 0
    assert err.splitlines()[0].startswith("start: 33°50.997'S 151°14.48")
    data = json.loads(out)
    lat, lon = np.array(data["path_geo"]).T
    x, y = SYDNEY.to_local(lat, lon)
    assert np.allclose(np.column_stack([x, y]), data["path"], atol=1e-6)
    assert data["start_geo"][0] < 0 and data["path_geo"][0] == data["start_geo"]


def test_swapped_and_outside_positions_are_refused(tmp_path, capsys):
    path = sydney_map(tmp_path)
    code, _, err = run(capsys, "plan", path, "--start-geo", "151.25,-33.85", "--goal-geo",
                       geo(0, 0))  # fmt: skip
    assert code == 2 and "did you mean -33.85,151.25" in err
    lat, lon = (float(v) for v in geo(0, 0).split(","))
    code, _, err = run(capsys, "plan", path, "--start-geo", "-33.95,151.25", "--goal-geo",
                       f"{lon - 117.4},{lat + 117.4}")  # fmt: skip
    assert code == 2 and "--start-geo: 33°57.000'S 151°15.000'E (-33.95, 151.25) is outside" in err


def test_an_end_just_inland_is_snapped_far_inland_refused(tmp_path, capsys):
    path = sydney_map(tmp_path, land_x=500.0)  # land from x = 500 m eastwards
    code, out, err = run(capsys, "plan", path, "--start-geo", geo(-795, 5), "--goal-geo",
                         geo(525, 5), "--json")  # fmt: skip
    assert code == 0
    data = json.loads(out)
    # 30 m inland: the goal cell (152, 50) moves to the last water cell (149, 50)
    assert data["path"][-1] == pytest.approx([495.0, 5.0])
    assert "goal: on land or a shore cell at 33°50.997'S" in err and "moved 30 m to water at" in err
    code, _, err = run(capsys, "plan", path, "--start-geo", geo(-795, 5), "--goal-geo",
                       geo(905, 5))  # fmt: skip
    assert code == 2 and "goal 33°50.997'S" in err and "within --snap 185.2 m" in err
    assert "the nearest water is 410 m away" in err and "--snap 410" in err
    code, _, err = run(capsys, "plan", path, "--start-geo", geo(-795, 5), "--goal-geo",
                       geo(525, 5), "--snap", "0")  # fmt: skip
    assert code == 2 and "is on land or a shore cell (blocked)" in err
    code, _, _ = run(capsys, "plan", path, "--start-geo", geo(-795, 5), "--goal-geo",
                     geo(905, 5), "--snap", "0.25nm")  # fmt: skip
    assert code == 0


def test_simulate_trace_in_latlon_and_driven_track_gpx(tmp_path, capsys):
    occ = np.zeros((12, 30), dtype=bool)
    save_geo_map(GridMap(occ, resolution=2.0), SYDNEY, tmp_path / "harbour.yaml")
    lat, lon = SYDNEY.to_geodetic(np.array([3.0, 40.0]), np.array([12.0, 12.0]))
    doc = {"map": "harbour.yaml", "planner": "astar", "time_limit": 60.0,
           "start_geo": [float(lat[0]), float(lon[0]), 0.0],
           "goal_geo": [float(lat[1]), float(lon[1])]}  # fmt: skip
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(doc))
    track = tmp_path / "driven.gpx"
    code, out, _ = run(capsys, "simulate", tmp_path / "s.yaml", "--out", tmp_path / "run",
                       "--track", track)  # fmt: skip
    assert code == 0 and str(track) in out
    table = np.genfromtxt(tmp_path / "run" / "trace.csv", delimiter=",", names=True)
    x, y = SYDNEY.to_local(table["lat"], table["lon"])
    assert np.allclose(x, table["x"], atol=1e-3) and np.allclose(y, table["y"], atol=1e-3)
    # heading psi counter-clockwise from east; the course clockwise from true north
    # (a local frame's grid north is true north at its origin)
    expected = np.degrees(math.pi / 2 - table["psi"]) % 360.0
    assert np.allclose((table["course_deg"] - expected + 180) % 360 - 180, 0.0, atol=0.05)
    points = gpxpy.parse(track.read_text()).tracks[0].segments[0].points
    assert len(points) == len(table)
    assert np.allclose([p.latitude for p in points], table["lat"], atol=1e-7)
    code, _, err = run(capsys, "simulate", tmp_path / "s.yaml", "--out", tmp_path / "r2",
                       "--track", tmp_path / "t.kml")  # fmt: skip
    assert code == 2 and "--track: the driven track is written as GPX" in err


def test_knots_on_the_command_line(tmp_path, capsys):
    path = sydney_map(tmp_path)
    out = tmp_path / "r.geojson"
    code, _, _ = run(capsys, "plan", path, "--start-geo", geo(-795, 5), "--goal-geo",
                     geo(795, 5), "--export", out, "--export-speed", "4kn")  # fmt: skip
    assert code == 0
    speeds = json.loads(out.read_text())["features"][0]["properties"]["speed"]
    assert max(speeds) == pytest.approx(4 * 1852 / 3600)  # a straight run at the cruise speed
    code, _, err = run(capsys, "plan", path, "--start-geo", geo(-795, 5), "--goal-geo",
                       geo(795, 5), "--export", out, "--export-speed", "4 furlongs")  # fmt: skip
    assert code == 2 and "expected a number with a unit" in err


def test_a_first_compilation_is_announced_on_a_terminal(monkeypatch):
    import io

    import numba

    from usvplan.cli import _compile_notice

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    screen = Terminal()
    monkeypatch.setattr("sys.stderr", screen)
    monkeypatch.setattr(_compile_notice, "_installed", [])
    _compile_notice.install()
    try:
        numba.njit(lambda x: x + 1)(1)  # not cached: compiled here
    finally:
        from numba.core import event

        event.unregister("numba:compile", _compile_notice._installed[0])
    assert screen.getvalue().startswith("usvplan: compiling numba kernels (first run only")
    assert "kernels compiled" in screen.getvalue()


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("map: harbour.yaml\nstart: [1, 2, 0]\n", "harbour.yaml"),
        ("start: [1, 2, 0]\nobstacles:\n  - {radius: 1, start: [0, 0]}\nmap: h.yaml\n", "h.yaml"),
        ("map: {file: h.tif, x: 1}\n", {"file": "h.tif"}),
        ("map: {a: {b: 1}, file: z.yaml}\n", {"file": "z.yaml"}),
        ("map: {rows: ['...']}\n", None),
        ("name: x\nmeta: {map: no.yaml}\nmap: yes.yaml\n", "yes.yaml"),
        ("- a\n- b\n", None),
        ("map: [1, 2\n", None),  # not YAML: no frame (the scenario loader says why)
    ],
)
def test_the_trace_frame_is_found_without_parsing_the_whole_scenario(tmp_path, text, expected):
    from usvplan.cli._geo import _top_level_map

    (tmp_path / "s.yaml").write_text(text)
    assert _top_level_map(tmp_path / "s.yaml") == expected
