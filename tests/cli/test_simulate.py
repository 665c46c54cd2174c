"""``usvplan simulate`` and ``usvplan reproduce dynamic``: files, exit codes, errors."""

from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest

from usvplan.cli.main import main
from usvplan.sim.simulator import TRACE_COLUMNS

SCENARIO = """\
name: tiny
map:
  rows: ["..........", "..........", "....##....", "..........", ".........."]
  resolution: 1.0
start: [0.5, 2.5, 0]
goal: [9.5, 2.5]
planner: astar
time_limit: 60
physics_dt: 0.1
control_dt: 0.2
vehicle: {robot_radius: 0.2, v_max: 1.0, max_yaw_rate_deg: 60}
dwa: {dt: 0.2, predict_time: 2.0, v_samples: 6, omega_samples: 7}
obstacles:
  - {radius: 0.3, velocity: [0.0, 0.4], start: [7.0, -1.0]}
"""


@pytest.fixture
def scenario(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(SCENARIO)
    return path


def test_simulate_writes_all_files(scenario, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["simulate", str(scenario), "--out", str(out), "--animate"]) == 0
    printed = capsys.readouterr().out
    assert re.match(r"reached: 0\.\d{3} m from the goal; t = \d+\.\d s, driven ", printed)
    for name in ("trace.csv", "summary.json", "fig14.png", "fig15.png", "run.gif"):
        assert (out / name).stat().st_size > 0, name
        assert name in printed
    rows = list(csv.reader((out / "trace.csv").open()))
    assert tuple(rows[0]) == TRACE_COLUMNS
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"] == "reached" and summary["reached"] is True
    assert summary["events"][-1]["kind"] == "reached"
    assert len(rows) - 1 == pytest.approx(summary["time_s"] / 0.1 + 1, abs=1)
    t = np.array([float(r[0]) for r in rows[1:]])
    assert np.allclose(np.diff(t), 0.1)
    assert summary["global_path"][0] == [0.5, 2.5]
    assert (out / "fig15.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "run.gif").read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    assert not list(out.glob(".*tmp"))  # atomic writes leave no temporaries


def test_same_seed_same_csv(scenario, tmp_path):
    text = SCENARIO + "sensing_noise: 0.05\n"
    scenario.write_text(text)
    for name in ("a", "b"):
        assert main(["simulate", str(scenario), "--out", str(tmp_path / name), "--seed", "5"]) == 0
    assert (tmp_path / "a" / "trace.csv").read_bytes() == (
        tmp_path / "b" / "trace.csv"
    ).read_bytes()


def test_not_reached_exits_1(scenario, tmp_path):
    scenario.write_text(SCENARIO.replace("time_limit: 60", "time_limit: 2"))
    assert main(["simulate", str(scenario), "--out", str(tmp_path / "o")]) == 1
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["outcome"] == "timeout"


def test_bad_scenario_is_one_line_exit_2(scenario, tmp_path, capsys):
    scenario.write_text(
        SCENARIO.replace("speed", "spd").replace(
            "velocity: [0.0, 0.4]", "velocity: [0.0, 0.4], colour: red"
        )
    )
    assert main(["simulate", str(scenario), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "obstacles[0].colour: unknown key" in err
    assert main(["simulate", str(tmp_path / "missing.yaml"), "--out", str(tmp_path)]) == 2
    capsys.readouterr()
    # a block given twice would silently lose the first one: an error naming both lines
    scenario.write_text(SCENARIO + "time_limit: 5\ntime_limit: 6\n")
    assert main(["simulate", str(scenario), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "duplicate key 'time_limit' on line" in err
    assert not (tmp_path / "o").exists()


def test_reproduce_dynamic(tmp_path):
    assert main(["reproduce", "dynamic", "--out", str(tmp_path), "--no-progress"]) == 0
    folder = tmp_path / "dynamic"
    for name in ("trace.csv", "summary.json", "fig14.png", "fig15.png", "comparison.md"):
        assert (folder / name).stat().st_size > 0, name
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["reached"] and not summary["collision"]
    crossing = summary["free_run_crossing"]
    # the obstacle's start time puts it at the route's crossing point with the USV
    assert abs(crossing["t_usv"] - crossing["t_obstacle"]) < 30.0
    assert "650-700" in (folder / "comparison.md").read_text()
