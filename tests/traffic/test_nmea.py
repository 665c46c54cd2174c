"""AIS from raw NMEA through pyais: against pyais's own decoded sample, and self-encoded logs."""

import csv
import math
import subprocess
import sys

import numpy as np
import pytest
from pyais import encode_dict
from pyais.messages import TagBlock

from usvplan.errors import TrafficFormatError
from usvplan.geo import LocalFrame
from usvplan.traffic.ais import KNOT, read_marinecadastre, tracks_to_obstacles
from usvplan.traffic.nmea import read_nmea, read_nmea_reports

T0 = 1_700_000_000  # 2023-11-14T22:13:20Z


def tag(t, **fields):
    return "\\" + TagBlock.create(receiver_timestamp=t, **fields).decode() + "\\"


def position(mmsi, lat, lon, sog, cog, msg_type=1):
    (s,) = encode_dict({"msg_type": msg_type, "mmsi": mmsi, "lat": lat, "lon": lon,
                        "speed": sog, "course": cog}, sentence_type="VDM")  # fmt: skip
    return s


def test_matches_pyais_decoded_sample(shared_data):
    sample = shared_data / "ais" / "pyais_samples"
    reports, _ = read_nmea_reports(sample / "nmea_data_sample.txt")
    with open(sample / "nmea_data_sample_decoded_positions.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["msg_type"] in {"1", "2", "3", "18", "19"}]
    assert len(reports) == len(rows) == 758
    for rep, row in zip(reports, rows, strict=True):
        assert (rep.msg_type, rep.mmsi, rep.second) == (int(row["msg_type"]), int(row["mmsi"]),
                                                        int(row["second"]))  # fmt: skip
        assert rep.lat == pytest.approx(float(row["lat"]), abs=1e-6)
        assert rep.lon == pytest.approx(float(row["lon"]), abs=1e-6)
        cog = float(row["cog"])
        assert math.isnan(rep.cog_deg) if cog >= 360 else rep.cog_deg == pytest.approx(cog)
        sog = float(row["sog"])
        assert math.isnan(rep.sog_kn) if sog >= 102.25 else rep.sog_kn == pytest.approx(sog)
    # this log has no timestamps at all: tracks need them
    with pytest.raises(TrafficFormatError, match="no timestamps"):
        read_nmea(sample / "nmea_data_sample.txt")


def test_tag_blocks_of_the_pyais_sample_give_times(shared_data):
    reports, static = read_nmea_reports(shared_data / "ais" / "pyais_samples" / "mixed.txt")
    timed = {r.mmsi: r.time for r in reports if math.isfinite(r.time)}
    assert timed[367078248] == 12415440354.0  # c: as written (seconds: below 1e11)
    assert 366989380 in static  # a two-part type 5 with a tag-block group


def test_self_encoded_log_with_tag_blocks_and_a_multipart_type_5(tmp_path):
    a, b = 211000001, 366000002
    static = encode_dict({"msg_type": 5, "mmsi": b, "shipname": "TEST TANKER", "to_bow": 60,
                          "to_stern": 20, "to_port": 6, "to_starboard": 8},
                         sentence_type="VDM", seq_id=3)  # fmt: skip
    assert len(static) == 2  # a multi-part message
    lines = [
        tag(T0) + position(a, 54.0, 10.0, 10.0, 90.0),
        tag(T0 + 10) + position(b, 54.01, 10.0, 5.0, 180.0, msg_type=3),
        tag(T0 + 12, group="1-2-77") + static[0],
        "\\" + TagBlock.create(group="2-2-77").decode() + "\\" + static[1],
        tag(T0 + 20) + position(a, 54.0, 10.002, 10.0, 90.0),
        tag(T0 + 20) + position(a, 54.0, 10.009, 10.0, 90.0),  # repeated time: dropped
        tag((T0 + 30) * 1000) + position(b, 54.0095, 10.0, 5.0, 180.0, msg_type=3),  # in ms
    ]
    path = tmp_path / "log.nmea"
    path.write_text("\n".join(lines) + "\n")
    ta, tb = read_nmea(path)
    assert (ta.mmsi, tb.mmsi) == (a, b)
    np.testing.assert_allclose(ta.time, [T0, T0 + 20])
    np.testing.assert_allclose(ta.lon, [10.0, 10.002], atol=1e-6)
    np.testing.assert_allclose(ta.speed, 10.0 * KNOT, rtol=1e-3)
    np.testing.assert_allclose(ta.course, 0.0, atol=1e-3)  # COG 90 (east) = psi 0
    np.testing.assert_allclose(tb.course, -math.pi / 2, atol=1e-3)  # south
    assert (tb.name, tb.length, tb.width) == ("TEST TANKER", 80.0, 14.0)
    np.testing.assert_allclose(tb.time, [T0 + 10, T0 + 30])
    assert math.isnan(ta.length)


def test_class_b_and_type_24_dimensions_and_a_time_column(tmp_path):
    mmsi = 338000003
    part_b = encode_dict({"msg_type": 24, "mmsi": mmsi, "partno": 1, "to_bow": 7,
                          "to_stern": 5, "to_port": 2, "to_starboard": 2},
                         sentence_type="VDM")[0]  # fmt: skip
    part_a = encode_dict({"msg_type": 24, "mmsi": mmsi, "partno": 0, "shipname": "SKIFF"},
                         sentence_type="VDM")[0]  # fmt: skip
    lines = [
        "2024-01-01T00:00:00Z," + position(mmsi, 40.0, -74.0, 4.0, 0.0, msg_type=18),
        "2024-01-01T00:00:05Z " + part_a,
        "2024-01-01T00:00:06Z\t" + part_b,
        "1704067210.5;" + position(mmsi, 40.0005, -74.0, 4.0, 0.0, msg_type=18),
    ]
    path = tmp_path / "log.txt"
    path.write_text("\n".join(lines) + "\n")
    (tr,) = read_nmea(path)
    np.testing.assert_allclose(tr.time, [1704067200.0, 1704067210.5])
    assert (tr.name, tr.length, tr.width) == ("SKIFF", 12.0, 4.0)
    np.testing.assert_allclose(tr.course, math.pi / 2, atol=1e-3)  # north


def test_same_obstacles_as_the_csv_path(tmp_path):
    mmsi = 211000009
    lines = [tag(T0 + 60 * k) + position(mmsi, 54.0 + 0.001 * k, 10.0, 6.5, 0.0)
             for k in range(4)]  # fmt: skip
    static = encode_dict({"msg_type": 5, "mmsi": mmsi, "shipname": "FERRY", "to_bow": 30,
                          "to_stern": 10, "to_port": 5, "to_starboard": 5},
                         sentence_type="VDM")  # fmt: skip
    (tmp_path / "log.nmea").write_text("\n".join([*static, *lines]) + "\n")
    from datetime import UTC, datetime

    rows = ["MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,VesselName,Length,Width"]
    for k in range(4):
        stamp = datetime.fromtimestamp(T0 + 60 * k, UTC).strftime("%Y-%m-%dT%H:%M:%S")
        rows.append(f"{mmsi},{stamp},{54.0 + 0.001 * k:.6f},10.0,6.5,0.0,0,FERRY,40,10")
    (tmp_path / "log.csv").write_text("\n".join(rows) + "\n")
    frame = LocalFrame(54.0, 10.0)
    from_nmea = tracks_to_obstacles(read_nmea(tmp_path / "log.nmea"), frame)
    from_csv = tracks_to_obstacles(read_marinecadastre(tmp_path / "log.csv"), frame)
    assert from_nmea == from_csv
    assert from_nmea[0]["radius"] == 20.0


def test_bad_logs_are_refused_with_the_line(tmp_path):
    bad = tmp_path / "bad.nmea"
    bad.write_text("yesterday " + position(1, 0.0, 0.0, 1.0, 0.0) + "\n")
    with pytest.raises(TrafficFormatError, match=r"bad.nmea:1: time column"):
        read_nmea(bad)
    binary = tmp_path / "bin.nmea"
    binary.write_bytes(b"!AIVDM\xff\xfe\n")
    with pytest.raises(TrafficFormatError, match="not an ASCII"):
        read_nmea(binary)
    empty = tmp_path / "empty.nmea"
    empty.write_text("# nothing\n\n")
    assert read_nmea(empty) == []


def test_cli_reads_nmea_by_suffix(tmp_path):
    log = tmp_path / "log.nmea"
    lines = [tag(T0 + 10 * k) + position(211000001, 54.0, 10.0 + 0.001 * k, 8.0, 90.0)
             for k in range(3)]  # fmt: skip
    log.write_text("\n".join(lines) + "\n")
    out = tmp_path / "o.yaml"
    cli = [sys.executable, "-c", "from usvplan.cli.main import main; raise SystemExit(main())"]
    run = subprocess.run([*cli, "traffic", str(log), "--origin", "54,10", "--out", str(out)],
                         capture_output=True, text=True)  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "1 of 1 vessels" in run.stdout and "trajectory" in out.read_text()
    run = subprocess.run([*cli, "traffic", str(log), "--format", "csv", "--origin", "54,10",
                          "--out", str(out)], capture_output=True, text=True)  # fmt: skip
    assert run.returncode == 2 and run.stderr.count("\n") == 1, run.stderr
