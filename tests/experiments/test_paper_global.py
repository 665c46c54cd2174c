"""The paper's global experiments: our maps reproduce its trends; run() writes everything."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

import usvplan
from usvplan.experiments.paper_global import load_config, one_cell_gaps, run, vertex_grazes
from usvplan.planning import PLANNERS

MAPS = Path(__file__).resolve().parents[2] / "scenarios" / "maps"
S2 = math.sqrt(2.0)


def plan(name, grid, start, goal, **params):
    return PLANNERS.make({"type": name, **params}).plan(grid, start, goal)


@pytest.fixture(scope="module")
def maps():
    return {n: usvplan.load_map(MAPS / f"paper_{n}.txt") for n in ("10x10", "20x20", "40x40")}


def test_maps_as_designed(maps):
    for name, size in (("10x10", 10), ("20x20", 20), ("40x40", 40)):
        assert maps[name].shape == (size, size) and maps[name].resolution == 1.0
    g40 = maps["40x40"]
    for cell in ((0, 0), (39, 39), (18, 23), (29, 15)):  # issue 5 uses these
        assert g40.is_free(cell)
    # SPEC section 2 check: A* lengths 10 + 12 sqrt2 and 10 + 34 sqrt2
    a20 = plan("astar", maps["20x20"], (1, 1), (18, 18), corner="cut")
    a40 = plan("astar", g40, (0, 0), (39, 39), corner="cut")
    assert a20.length == pytest.approx(10 + 12 * S2, abs=1e-9)
    assert a40.length == pytest.approx(10 + 34 * S2, abs=1e-9)
    # and the shortest path under that rule is no shorter (Dijkstra)
    d40 = plan("dijkstra", g40, (0, 0), (39, 39), corner="cut")
    assert d40.length == pytest.approx(a40.length, abs=1e-9)


@pytest.mark.parametrize(
    ("size", "start", "goal"),
    [("10x10", (0, 0), (7, 8)), ("20x20", (1, 1), (18, 18)), ("20x20", (0, 0), (19, 16)),
     ("40x40", (0, 0), (39, 39))],
)  # fmt: skip
def test_paper_trends_hold(maps, size, start, goal):
    grid = maps[size]
    occ = grid.occupancy
    astar = plan("astar", grid, start, goal, corner="cut")
    impr1 = plan("improved_astar", grid, start, goal)
    impr2 = plan("improved_astar+prune", grid, start, goal)
    impr3 = plan("improved_astar+prune+bezier_paper", grid, start, goal)
    ours = plan("hybrid", grid, start, goal)
    # traditional A* crosses obstacle vertices and one-cell gaps ...
    assert vertex_grazes(occ, astar.cells) >= 1 and one_cell_gaps(occ, astar.cells) >= 1
    # ... improvement 1 never does, at the price of a longer path
    assert vertex_grazes(occ, impr1.cells) == 0 and one_cell_gaps(occ, impr1.cells) == 0
    assert impr1.length > astar.length
    # improvement 2: fewer turning points, shorter than improvement 1, safe radius kept
    assert impr2.turning_points < impr1.turning_points
    assert impr2.length <= impr1.length
    assert impr2.info["clearance"] >= 0.4 - 1e-9
    # improvement 3 and ours: smooth (curves), not longer than improvement 2, clear of land
    for smooth in (impr3, ours):
        assert smooth.length <= impr2.length + 1e-9
        assert smooth.turning_points == impr2.turning_points
        assert smooth.info["clearance"] >= 0.3 - 1e-9
    assert ours.info["continuity"] == "G2"


def test_table1_and_3_numbers_match_the_paper_where_designed(maps):
    grid = maps["20x20"]
    assert plan("improved_astar", grid, (1, 1), (18, 18)).length == pytest.approx(
        29.31, abs=5e-3
    )  # the paper's improvement 1: 29.31
    for h in ("euclidean", "chebyshev", "octile"):
        r = plan("astar", grid, (1, 1), (18, 18), corner="cut", heuristic=h)
        assert r.length == pytest.approx(10 + 12 * S2, abs=1e-9)


def test_config_is_consistent():
    cfg = load_config()
    assert set(cfg["tables"]) == {"table1", "table3", "table4"}
    assert set(cfg["figures"]) == {"fig2", "fig5", "fig8", "fig12", "fig13"}
    for table in cfg["tables"].values():
        for row in table["rows"]:
            PLANNERS.make(row["planner"])  # every spec is valid


def test_run_quick_writes_tables_figures_and_true_values(tmp_path, maps):
    written = run(tmp_path, quick=True, progress=False)
    names = {p.name for p in written}
    for stem in ("table1", "table3", "table4"):
        assert {f"{stem}.md", f"{stem}.csv"} <= names
    for fig in ("fig2", "fig5", "fig8", "fig12", "fig13"):
        assert (tmp_path / f"{fig}.png").read_bytes()[:4] == b"\x89PNG"
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["quick"] is True and summary["runs"] == 5
    assert "QUICK MODE" in (tmp_path / "table4.md").read_text()
    cfg = load_config()
    for tid, table in cfg["tables"].items():
        grid = usvplan.load_map(cfg["maps"][table["map"]])
        with open(tmp_path / f"{tid}.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        assert [r["label"] for r in rows] == [r["label"] for r in table["rows"]]
        for row, spec in zip(rows, table["rows"], strict=True):
            result = PLANNERS.make(spec["planner"]).plan(grid, table["start"], table["goal"])
            assert float(row["length"]) == result.length
            assert int(row["turning_points"]) == result.turning_points
            assert float(row["time_median_ms"]) > 0 and int(row["runs"]) == 5
            paper = spec["paper"]
            if paper["length"] is not None:
                assert float(row["paper_length"]) == paper["length"]
    np.testing.assert_equal(len(summary["tables"]["table4"]["rows"]), 7)


def test_full_run_times_50_runs_after_warmup_and_csv_holds_the_measured_values(
    tmp_path, maps, monkeypatch
):
    from usvplan.experiments import paper_global

    calls = []

    def fake_timing(fn, runs=50, warmup=3):
        calls.append((runs, warmup))
        fn()  # the timed callable really plans
        return {"median_s": 0.25e-3, "mean_s": 0.5e-3, "min_s": 0.0, "max_s": 1.0, "runs": runs}

    monkeypatch.setattr(paper_global, "timing_stats", fake_timing)
    run(tmp_path, quick=False, progress=False)
    cfg = load_config()
    assert len(calls) == sum(len(t["rows"]) for t in cfg["tables"].values())
    assert all(runs >= 50 and warmup >= 1 for runs, warmup in calls)
    assert "QUICK MODE" not in (tmp_path / "table4.md").read_text()
    for tid, table in cfg["tables"].items():
        grid = usvplan.load_map(cfg["maps"][table["map"]])
        with open(tmp_path / f"{tid}.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        for row, spec in zip(rows, table["rows"], strict=True):
            result = PLANNERS.make(spec["planner"]).plan(grid, table["start"], table["goal"])
            expected = paper_global.measure(result, grid)
            assert row["status"] == expected["status"] == "found"
            assert float(row["length"]) == expected["length"] == result.length
            assert int(row["turning_points"]) == result.turning_points
            assert float(row["max_curvature"]) == expected["max_curvature"]
            assert float(row["clearance"]) == expected["clearance"]
            assert float(row["heading_change_deg"]) == expected["heading_change_deg"]
            assert row["continuity"] == expected["continuity"]
            assert float(row["time_median_ms"]) == 0.25 and float(row["time_mean_ms"]) == 0.5
            assert int(row["runs"]) == 50
