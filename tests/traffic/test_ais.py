"""AIS reading and projection, against the raw files and geodesy tables."""

import csv
import math

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from usvplan.cli.main import main
from usvplan.errors import TrafficFormatError, UsvplanError
from usvplan.geo import LocalFrame
from usvplan.traffic.ais import KNOT, read_marinecadastre, tracks_to_obstacles

HEADER = "MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,VesselName,Length,Width\n"


def write(tmp_path, body, name="ais.csv"):
    path = tmp_path / name
    path.write_text(HEADER + body)
    return path


def test_units_and_sentinels(tmp_path):
    path = write(
        tmp_path,
        "1,2022-01-03T00:00:00,40.0,-74.0,10.0,90.0,511,A,100,20\n"
        "1,2022-01-03T00:01:00,40.0,-73.99,102.3,360.0,511,A,100,20\n"
        "2,2022-01-03T00:00:30,40.0,-74.0,0.0,0.0,0,B,,\n",
    )
    one, two = read_marinecadastre(path)
    assert one.mmsi == 1 and two.mmsi == 2
    assert one.speed[0] == pytest.approx(10 * 1852 / 3600)  # knots -> m/s
    assert one.course[0] == pytest.approx(0.0)  # COG 90 (east) -> psi 0
    assert two.course[0] == pytest.approx(math.pi / 2)  # COG 0 (north) -> psi pi/2
    assert math.isnan(one.speed[1]) and math.isnan(one.course[1])  # "not available"
    assert one.time[1] - one.time[0] == 60.0
    assert math.isnan(two.length)


def test_duplicates_dropped_and_order_by_time(tmp_path):
    path = write(
        tmp_path,
        "7,2022-01-03T00:02:00,40.0,-74.0,1,0,0,A,10,5\n"
        "7,2022-01-03T00:00:00,40.1,-74.0,1,0,0,A,10,5\n"
        "7,2022-01-03T00:02:00,40.2,-74.0,1,0,0,A,10,5\n",
    )
    (track,) = read_marinecadastre(path)
    assert np.diff(track.time).tolist() == [120.0]
    assert track.lat.tolist() == [40.1, 40.0]


@pytest.mark.parametrize(
    ("body", "needle"),
    [
        ("x,2022-01-03T00:00:00,40,-74,1,0,0,A,1,1\n", ":2: MMSI"),
        ("1,yesterday,40,-74,1,0,0,A,1,1\n", ":2: BaseDateTime"),
        ("1,2022-01-03T00:00:00,95,-74,1,0,0,A,1,1\n", ":2: position"),
        ("1,2022-01-03T00:00:00,40,-74,fast,0,0,A,1,1\n", ":2: SOG"),
        ("1,2022-01-03T00:00:00,40,-74\n", ":2: wrong number"),
        ("1,2022-01-03T00:00:00,nan,-74,1,0,0,A,1,1\n", ":2: position"),
        ("1,2022-01-03T00:00:00,40,inf,1,0,0,A,1,1\n", ":2: LON must be finite"),
        ("1,2022-01-03T00:00:00,40,-74,inf,0,0,A,1,1\n", ":2: SOG must be finite"),
        ("1,2022-01-03T00:00:00,40,-74,1,-inf,0,A,1,1\n", ":2: COG must be finite"),
        ("0,2022-01-03T00:00:00,40,-74,1,0,0,A,1,1\n", r":2: MMSI must be in \[1, 999999999\]"),
        (f"{'9' * 400},2022-01-03T00:00:00,40,-74,1,0,0,A,1,1\n", ":2: MMSI must be in"),
        ("1,2022-01-03T00:00:00,40,-74,1,0,0,A,-5,1\n", r":2: Length must be in \(0, 1022\]"),
        ("1,2022-01-03T00:00:00,40,-74,1,0,0,A,1,1e400\n", ":2: Width must be finite"),
        ("1,2022-01-03T00:00:00,40,-74,1,0,0,A,1,2000\n", r":2: Width must be in \(0, 1022\]"),
    ],
)
def test_malformed_rows_name_the_line(tmp_path, body, needle):
    with pytest.raises(TrafficFormatError, match=needle):
        read_marinecadastre(write(tmp_path, body))


@pytest.mark.parametrize("column", ["LAT", "MMSI", "VesselName"])
def test_a_column_given_twice_is_refused_by_name(tmp_path, column):
    """csv.DictReader would keep the last of two same-named columns without a word."""
    path = tmp_path / "a.csv"
    header = "MMSI,BaseDateTime,LAT,LON,SOG,COG,VesselName"
    path.write_text(f"{header},{column}\n1,2022-01-03T00:00:00,40,-74,1,0,A,41\n")
    with pytest.raises(TrafficFormatError, match=f"a.csv:1: column\\(s\\) '{column}' given more"):
        read_marinecadastre(path)


def test_zero_hull_size_means_not_reported(tmp_path):
    (track,) = read_marinecadastre(write(tmp_path, "1,2022-01-03T00:00:00,40,-74,1,0,0,A,0,0\n"))
    assert np.isnan(track.length) and np.isnan(track.width)


def test_missing_column(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text("MMSI,LAT,LON\n1,2,3\n")
    with pytest.raises(TrafficFormatError, match="BaseDateTime"):
        read_marinecadastre(path)


def metres_per_degree(lat):
    """The standard WGS-84 series for one degree of latitude and of longitude [m]."""
    phi = math.radians(lat)
    lat_m = 111132.954 - 559.822 * math.cos(2 * phi) + 1.175 * math.cos(4 * phi)
    lon_m = 111412.84 * math.cos(phi) - 93.5 * math.cos(3 * phi) + 0.118 * math.cos(5 * phi)
    return lat_m, lon_m


@pytest.mark.parametrize("lat", [0.0, 30.0, 40.0, 45.0, 60.0])
def test_degree_lengths_match_the_wgs84_series(lat):
    f = LocalFrame(lat, 0.0)
    x, y = f.to_local(np.array([lat, lat + 1e-4]), np.array([1e-4, 0.0]))
    lat_m, lon_m = metres_per_degree(lat)
    assert y[1] * 1e4 == pytest.approx(lat_m, abs=0.05)
    assert x[0] * 1e4 == pytest.approx(lon_m, abs=0.05)


@given(st.floats(-80, 80), st.floats(-179, 179), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2))
def test_projection_round_trip(lat0, lon0, dlat, dlon):
    f = LocalFrame(lat0, lon0)
    x, y = f.to_local(np.array([lat0 + dlat]), np.array([lon0 + dlon]))
    lat, lon = f.to_geodetic(x, y)
    assert lat[0] == pytest.approx(lat0 + dlat, abs=1e-9)
    assert (lon[0] - lon0 - dlon + 180) % 360 - 180 == pytest.approx(0, abs=1e-9)


def test_obstacles_radius_time_and_speed_filter(tmp_path):
    path = write(
        tmp_path,
        "1,2022-01-03T00:00:10,40.0,-74.0,12,90,0,A,100,20\n"
        "1,2022-01-03T00:01:10,40.0,-73.99,12,90,0,A,100,20\n"
        "2,2022-01-03T00:00:00,40.01,-74.0,0,0,0,B,,\n",
    )
    tracks = read_marinecadastre(path)
    obstacles = tracks_to_obstacles(tracks, LocalFrame(40.0, -74.0), default_radius=7.0)
    assert [o["radius"] for o in obstacles] == [50.0, 7.0]
    # a hull reported: a ship (docs/colregs.md), 100 m x 20 m; none reported: a disc
    assert (obstacles[0]["kind"], obstacles[0]["length"], obstacles[0]["beam"]) == (
        "vessel", 100.0, 20.0)  # fmt: skip
    assert "kind" not in obstacles[1] and "length" not in obstacles[1]
    assert obstacles[0]["trajectory"][0][0] == 10.0  # t0 = earliest report (vessel 2)
    north = 0.01 * metres_per_degree(40.005)[0]  # the meridian arc from 40 to 40.01 deg
    expected = [[0.0, 0.0, north], [1.0, 0.0, north]]
    assert np.allclose(obstacles[1]["trajectory"], expected, atol=1e-3)
    moving = tracks_to_obstacles(tracks, LocalFrame(40.0, -74.0), min_speed=1 * KNOT)
    assert len(moving) == 1


def test_real_file_matches_an_independent_count(shared_data):
    path = shared_data / "ais" / "marinecadastre_2022-01-03" / "new_york_harbor.csv"
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    tracks = read_marinecadastre(path)
    assert len(tracks) == len({r["MMSI"] for r in rows}) == 196  # the data README's count
    unique_reports = {(r["MMSI"], r["BaseDateTime"]) for r in rows}
    assert sum(len(t.time) for t in tracks) == len(unique_reports)
    fastest = max(float(r["SOG"]) for r in rows if float(r["SOG"]) < 102.2)
    assert max(t.max_speed for t in tracks) == pytest.approx(fastest * KNOT)


def test_cli_writes_obstacles(tmp_path, capsys):
    path = write(
        tmp_path,
        "1,2022-01-03T00:00:00,40.0,-74.0,12,90,0,A,100,20\n"
        "1,2022-01-03T00:01:00,40.0,-73.99,12,90,0,A,100,20\n",
    )
    out = tmp_path / "obs.yaml"
    assert main(["traffic", str(path), "--origin", "40,-74", "--out", str(out)]) == 0
    doc = yaml.safe_load(out.read_text())
    assert doc["frame"]["lat0"] == 40.0 and len(doc["obstacles"]) == 1
    assert "1 of 1 vessels" in capsys.readouterr().out


def test_cli_bad_input_is_one_line_exit_2(tmp_path, capsys):
    path = write(tmp_path, "1,noon,40,-74,1,0,0,A,1,1\n")
    assert main(["traffic", str(path), "--origin", "40,-74", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "BaseDateTime" in err
    assert not (tmp_path / "o").exists()


def test_binary_and_malformed_csv_are_traffic_format_errors(tmp_path):
    binary = tmp_path / "b.csv"
    binary.write_bytes(b"MMSI,BaseDateTime\n\xff\xfe\x00garbage")
    with pytest.raises(TrafficFormatError, match=r"b\.csv: not a UTF-8 text file \(byte 18\)"):
        read_marinecadastre(binary)
    huge = tmp_path / "q.csv"  # a field beyond csv's limit: csv.Error, not a ValueError
    huge.write_text("MMSI,BaseDateTime,LAT,LON,SOG,COG\n1," + "9" * 200_000 + ",40,-74,1,0\n")
    with pytest.raises(TrafficFormatError, match=r"q\.csv: malformed CSV: field larger"):
        read_marinecadastre(huge)


@pytest.mark.parametrize(("option", "value"), [("--min-speed", "nan"), ("--margin", "inf")])
def test_cli_refuses_non_finite_options(tmp_path, capsys, option, value):
    path = write(tmp_path, "1,2022-01-03T00:00:00,40,-74,1,0,0,A,1,1\n")
    out = tmp_path / "o.yaml"
    argv = ["traffic", str(path), "--origin", "40,-74", "--out", str(out), option, value]
    assert main(argv) == 2
    assert capsys.readouterr().err == (
        f"usvplan: error: {option} must be a finite number >= 0, got {value}\n"
    )
    assert not out.exists()


@pytest.mark.parametrize(
    ("lat0", "lon0"), [(math.nan, 0.0), (95.0, 0.0), (0.0, 181.0), ("north", 0.0), (None, 0.0)]
)
def test_local_frame_refuses_bad_references(lat0, lon0):
    with pytest.raises(UsvplanError, match="is not a valid lat/lon"):
        LocalFrame(lat0, lon0)
