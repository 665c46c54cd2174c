"""The viewer's data and files without a browser: usvplan.view.rundata/document/html, the CLI."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from usvplan.cli.main import main
from usvplan.errors import UsvplanError
from usvplan.view.document import MAX_FRAMES, frame_rows, run_document
from usvplan.view.html import write_view
from usvplan.view.rundata import load_run


def _document(html_text):
    data = re.search(
        r'<script id="usv-data" type="application/json">(.*?)</script>', html_text, re.S
    )
    return json.loads(data.group(1).replace("<\\/", "</"))


def test_run_folder_round_trip(harbour_result, harbour_run):
    run = load_run(harbour_run)
    assert run.outcome == harbour_result.outcome
    assert run.obstacle_names == ["Ferry One", "buoy"]
    assert run.obstacle_vessel.tolist() == [True, False]
    assert run.colregs and run.frame is None
    np.testing.assert_allclose(run.obstacle_tracks, harbour_result.obstacle_tracks, atol=1e-5)
    np.testing.assert_array_equal(run.occupancy, harbour_result.scenario.grid.occupancy)
    assert len(run.paths) == len(harbour_result.paths)
    for got, want in zip(run.paths, harbour_result.paths, strict=True):
        np.testing.assert_array_equal(got, want)
    # the CSV keeps 9 significant digits
    np.testing.assert_allclose(run.trace["x"], harbour_result.trace["x"], rtol=1e-8)


@pytest.mark.parametrize("n_rows, n_obs", [(1, 0), (2, 0), (1999, 3), (2001, 0), (10**6, 250)])
def test_frame_rows_bounded_and_cover_the_run(n_rows, n_obs):
    rows = frame_rows(n_rows, n_obs)
    assert rows[0] == 0 and rows[-1] == n_rows - 1
    assert np.all(np.diff(rows) > 0)
    assert len(rows) <= MAX_FRAMES and len(rows) * max(1, 2 * n_obs) <= 400_000 + 2 * n_obs


def test_document_positions_are_the_trace(harbour_run):
    run = load_run(harbour_run)
    doc = run_document(run)
    assert doc["mode"] == "metric"
    rows = np.array(doc["rows"])
    own = np.array(doc["own"]["pos"])  # [y, x]
    np.testing.assert_allclose(own[:, 1], run.trace["x"][rows], atol=1e-3)
    np.testing.assert_allclose(own[:, 0], run.trace["y"][rows], atol=1e-3)
    np.testing.assert_allclose(doc["times"], run.trace["t"][rows], atol=1e-3)
    ferry = doc["obstacles"][0]
    assert ferry["name"] == "Ferry One" and "domain" in ferry  # COLREGs ran: its domain
    assert "domain" not in doc["obstacles"][1]  # a buoy has none
    # heading of a ferry going west at constant speed: pi
    np.testing.assert_allclose(np.abs(ferry["heading"]), np.pi, atol=1e-3)
    assert doc["encounters"][0]["type"] == "head_on"
    # the closest approach is the trace's least moving gap
    best = min(c["gap"] for c in doc["cpa"])
    assert best == pytest.approx(run.summary["min_dist_moving_m"], abs=1e-3)


def test_geo_document_is_in_lat_lon(harbour_geo_run, geo_frame):
    FRAME = geo_frame
    run = load_run(harbour_geo_run)
    assert run.frame == FRAME
    doc = run_document(run)
    assert doc["mode"] == "geo"
    rows = np.array(doc["rows"])
    lat, lon = FRAME.to_geodetic(run.trace["x"][rows], run.trace["y"][rows])
    own = np.array(doc["own"]["pos"])
    np.testing.assert_allclose(own[:, 0], lat, atol=1e-7)
    np.testing.assert_allclose(own[:, 1], lon, atol=1e-7)
    (s, w), (n, e) = doc["map"]["bounds"]
    assert s < lat.min() < lat.max() < n and w < lon.min() < lon.max() < e


def test_page_is_self_contained(harbour_run, tmp_path):
    (page,) = write_view(harbour_run, tmp_path / "v.html")
    text = page.read_text()
    assert "Leaflet 1.9.4" in text and "usvView" in text
    # nothing fetched: no external script, style or image
    assert not re.search(r'<(script|link|img)[^>]+(src|href)="(https?:)?//', text)
    assert "sourceMappingURL" not in text
    assert _document(text)["title"] == "harbour"


def test_route_file_and_folder_of_runs(harbour_run, harbour_geo_run, tmp_path):
    route = tmp_path / "route.geojson"
    coords = [[-122.42, 37.80], [-122.41, 37.805], [-122.40, 37.81]]
    route.write_text(
        json.dumps({"type": "Feature", "geometry": {"type": "LineString", "coordinates": coords}})
    )
    (page,) = write_view(route)
    assert page == tmp_path / "route.html"
    assert _document(page.read_text())["paths"][0]["points"] == [[c[1], c[0]] for c in coords]
    batch = tmp_path / "batch"
    batch.mkdir()
    for name, src in (("a", harbour_run), ("b", harbour_geo_run)):
        (batch / name).mkdir()
        for f in ("trace.csv", "summary.json", "run.npz"):
            (batch / name / f).write_bytes((src / f).read_bytes())
    written = write_view(batch)
    assert written == [batch / "index.html", batch / "a" / "view.html", batch / "b" / "view.html"]
    index = written[0].read_text()
    assert 'href="a/view.html"' in index and 'href="b/view.html"' in index


def test_cli_view(harbour_run, tmp_path, capsys):
    out = tmp_path / "page.html"
    assert main(["view", str(harbour_run), "--out", str(out)]) == 0
    assert capsys.readouterr().out == f"{out}\n"
    assert out.stat().st_size > 100_000  # Leaflet alone is 150 kB


@pytest.mark.parametrize(
    "args, message",
    [
        (["nowhere"], "nowhere: not a run folder, a folder of runs or a .gpx/.geojson route"),
        (["{tmp}", "--tiles", "https://x/tiles.png"], "--tiles: expected a URL template"),
        (["{tmp}"], "no trace.csv and no sub-folder with a summary.json"),
    ],
)
def test_cli_view_bad_input(args, message, tmp_path, capsys):
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    assert main(["view", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_broken_run_folder_is_a_typed_error(tmp_path):
    (tmp_path / "trace.csv").write_text("a,b\n1,2\n")
    (tmp_path / "summary.json").write_text("{}")
    with pytest.raises(UsvplanError, match="not a usvplan trace"):
        load_run(tmp_path)


def test_a_trace_larger_than_any_run_is_refused_before_reading(tmp_path, monkeypatch):
    import usvplan.limits

    (tmp_path / "trace.csv").write_text("t,x\n" + "0,0\n" * 300)  # 1 204 bytes > 561
    (tmp_path / "summary.json").write_text("{}")
    monkeypatch.setattr(usvplan.limits, "MAX_PHYSICS_STEPS", 1)
    with pytest.raises(UsvplanError, match="more than a run of MAX_PHYSICS_STEPS = 1 steps"):
        load_run(tmp_path)
