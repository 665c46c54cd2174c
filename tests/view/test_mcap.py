"""MCAP export (usvplan.view.mcap): read back with the mcap reader and the protobuf decoder."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from usvplan.cli.main import main
from usvplan.view.mcap import write_mcap
from usvplan.view.rundata import load_run


class _JsonDecoders(McapDecoderFactory):
    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


def _messages(path):
    with open(path, "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory(), _JsonDecoders()])
        out = {}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((schema.name, message.log_time, decoded))
        return out


@pytest.fixture(scope="module")
def geo_mcap(harbour_geo_run, tmp_path_factory):
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    counts = write_mcap(load_run(harbour_geo_run), path)
    return path, counts, load_run(harbour_geo_run)


def test_every_trace_sample_is_in_the_file(geo_mcap):
    path, counts, run = geo_mcap
    msgs = _messages(path)
    n = len(run.trace["t"])
    assert counts == {topic: len(items) for topic, items in msgs.items()}
    for topic in ("/usv/pose", "/usv/trace", "/usv/location", "/obstacles"):
        assert len(msgs[topic]) == n, topic
    schema, _, _ = msgs["/usv/pose"][0]
    assert schema == "foxglove.PoseInFrame"
    times = np.array([t for _, t, _ in msgs["/usv/pose"]])
    np.testing.assert_array_equal(times, np.round(run.trace["t"] * 1e9).astype(np.int64))
    x = np.array([m.pose.position.x for _, _, m in msgs["/usv/pose"]])
    y = np.array([m.pose.position.y for _, _, m in msgs["/usv/pose"]])
    yaw = np.array(
        [
            2 * math.atan2(m.pose.orientation.z, m.pose.orientation.w)
            for _, _, m in msgs["/usv/pose"]
        ]
    )
    np.testing.assert_allclose(x, run.trace["x"], atol=1e-9)
    np.testing.assert_allclose(y, run.trace["y"], atol=1e-9)
    np.testing.assert_allclose(np.angle(np.exp(1j * (yaw - run.trace["psi"]))), 0, atol=1e-9)
    rows = [m for _, _, m in msgs["/usv/trace"]]
    for column in ("t", "u", "cmd_v", "dist_static"):
        np.testing.assert_allclose([r[column] for r in rows], run.trace[column], atol=1e-12)
    lat, lon = run.frame.to_geodetic(run.trace["x"], run.trace["y"])
    np.testing.assert_allclose([m.latitude for _, _, m in msgs["/usv/location"]], lat, atol=1e-9)
    np.testing.assert_allclose([m.longitude for _, _, m in msgs["/usv/location"]], lon, atol=1e-9)


def test_obstacles_paths_map_events(geo_mcap):
    path, _, run = geo_mcap
    msgs = _messages(path)
    k = len(run.trace["t"]) // 2
    _, _, scene = msgs["/obstacles"][k]
    assert [e.id for e in scene.entities] == ["obstacle/0", "obstacle/1"]
    for j, entity in enumerate(scene.entities):
        (cyl,) = entity.cylinders
        assert cyl.pose.position.x == pytest.approx(run.obstacle_tracks[k, j, 0], abs=1e-6)
        assert cyl.pose.position.y == pytest.approx(run.obstacle_tracks[k, j, 1], abs=1e-6)
        assert cyl.size.x == pytest.approx(2 * run.obstacle_radii[j])
        assert entity.texts[0].text == run.obstacle_names[j]
    assert len(scene.entities[0].cubes) == 1 and not scene.entities[1].cubes  # the ferry's hull
    assert scene.entities[0].cubes[0].size.x == pytest.approx(3.0)
    (path_msg,) = msgs["/paths"]  # no replan in this run
    pts = np.array([[p.position.x, p.position.y] for p in path_msg[2].poses])
    np.testing.assert_allclose(pts, run.paths[0])
    ((_, _, grid),) = msgs["/map"]
    cells = np.frombuffer(grid.data, dtype=np.uint8).reshape(run.occupancy.shape)
    np.testing.assert_array_equal(cells == 100, run.occupancy)
    logged = [m.message.partition(":")[0] for _, _, m in msgs["/events"]]
    assert logged == [e["kind"] for e in run.summary["events"]]


def test_export_run_cli(harbour_run, tmp_path, capsys):
    out = tmp_path / "x.mcap"
    assert main(["export-run", str(harbour_run), "--mcap", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == str(out) and printed[1].startswith("/usv/pose ")
    assert "/usv/location" not in _messages(out)  # a run without a geo frame
    assert main(["export-run", str(tmp_path), "--mcap", str(out)]) == 2
    assert "no trace.csv" in capsys.readouterr().err


def test_simulate_mcap_option(tmp_path, capsys):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        "map: {rows: ['......', '......', '......']}\nplanner: astar\nstart: [0.5, 1.5, 0]\n"
        "goal: [5.5, 1.5]\nvehicle: {v_max: 0.5}\ntime_limit: 60\ncontrol_dt: 0.2\n"
    )
    out = tmp_path / "run.mcap"
    assert main(["simulate", str(scenario), "--out", str(tmp_path / "o"), "--mcap", str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == str(out)
    n = len((tmp_path / "o" / "trace.csv").read_text().splitlines()) - 1
    assert len(_messages(out)["/usv/pose"]) == n
    # a folder as the MCAP target fails before the run
    assert (
        main(["simulate", str(scenario), "--out", str(tmp_path / "p"), "--mcap", str(tmp_path)])
        == 2
    )
    assert not (tmp_path / "p").exists()
