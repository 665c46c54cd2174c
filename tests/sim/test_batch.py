"""``usvplan.sim.batch`` and ``usvplan batch``: rows equal single runs, resume, summary."""

from __future__ import annotations

import csv
import json

import pytest
from _batch_cases import open_water

import usvplan.sim.batch as batch
import usvplan.sim.batch.jobs as batch_jobs
from usvplan.cli.main import main
from usvplan.errors import ParameterError, ScenarioError
from usvplan.sim.api import simulate
from usvplan.sim.batch import (
    BATCH_COLUMNS,
    job_from_mapping,
    job_from_path,
    run_jobs,
    summarize,
)


def scenario(goal_x: float, blocked: bool = False, **extra) -> dict:
    sc = open_water(goal_x, **extra)
    if blocked:
        sc["map"] = {"rows": ["...#...."] * 3}
    return sc


SCENARIOS = {
    "near": scenario(4.5, meta={"difficulty": "easy", "fill": 0.1}),
    "far": scenario(7.5, meta={"difficulty": "hard"}),
    "wall": scenario(7.5, blocked=True, meta={"difficulty": "hard"}),
    "disc": scenario(7.5, obstacles=[{"radius": 0.2, "velocity": [0.0, 0.1], "start": [6.0, 0.2]}]),
}


def test_rows_are_the_single_runs_in_job_order():
    jobs = [job_from_mapping(k, v) for k, v in SCENARIOS.items()]
    rows = run_jobs(jobs)
    assert [r["scenario"] for r in rows] == list(SCENARIOS)
    for row, (name, sc) in zip(rows, SCENARIOS.items(), strict=True):
        res = simulate(sc)
        s = res.summary()
        assert row["outcome"] == res.outcome
        assert row["path_length_m"] == s["driven_length_m"]
        assert row["min_clearance_map_m"] == s["min_dist_static_m"]
        assert row["min_clearance_moving_m"] == s["min_dist_moving_m"]
        assert row["events"] == ";".join(f"{e.kind}@{e.t:.2f}" for e in res.events)
        assert row["difficulty"] == sc.get("meta", {}).get("difficulty")
        assert json.loads(row["meta"]) == sc.get("meta", {})
        reached = [e.t for e in res.events if e.kind == "reached"]
        assert row["time_to_goal_s"] == (reached[0] if reached else None), name
    assert [r["outcome"] for r in rows[:3]] == ["reached", "reached", "no_path"]
    assert rows[0]["time_to_goal_s"] < rows[1]["time_to_goal_s"]
    assert rows[3]["min_clearance_moving_m"] is not None


def test_summary_rates_by_difficulty():
    rows = [
        {"outcome": "reached", "difficulty": "easy", "time_to_goal_s": 10.0},
        {"outcome": "reached", "difficulty": "easy", "time_to_goal_s": 20.0},
        {"outcome": "collision", "difficulty": "easy", "time_to_goal_s": None},
        {"outcome": "timeout", "difficulty": "hard", "time_to_goal_s": None},
        {"outcome": "no_path", "difficulty": None, "time_to_goal_s": None},
    ]
    s = summarize(rows)
    assert s["runs"] == 5 and s["counts"]["reached"] == 2
    assert s["rates"]["reached"] == 0.4 and s["rates"]["no_path"] == 0.2
    assert s["mean_time_to_goal_s"] == 15.0
    easy = s["by_difficulty"]["easy"]
    assert easy["runs"] == 3 and easy["rates"]["collision"] == pytest.approx(1 / 3)
    assert s["by_difficulty"]["hard"]["rates"]["timeout"] == 1.0
    assert s["by_difficulty"]["-"]["runs"] == 1
    assert "all" in batch.format_summary(s).splitlines()[-1]


def test_resume_skips_done_rows_and_reruns_a_torn_line(tmp_path, monkeypatch):
    out = tmp_path / "results.csv"
    jobs = [job_from_mapping(k, v) for k, v in SCENARIOS.items()]
    first = run_jobs(jobs[:2], out=out)
    calls = []
    real = batch_jobs.run_job
    monkeypatch.setattr(batch_jobs, "run_job", lambda job: calls.append(job.key) or real(job))
    rows = run_jobs(jobs, out=out)
    assert calls == ["wall", "disc"]  # the first two came from the file
    assert [r["outcome"] for r in rows[:2]] == [r["outcome"] for r in first]
    assert rows[0]["time_to_goal_s"] == pytest.approx(first[0]["time_to_goal_s"])
    with open(out, newline="") as f:
        table = list(csv.DictReader(f))
    assert [r["scenario"] for r in table] == ["near", "far", "wall", "disc"]
    assert tuple(table[0]) == BATCH_COLUMNS
    # an interrupt in the middle of the last line: that run is done again
    text = out.read_text()
    out.write_text(text[: len(text) - 20])
    calls.clear()
    again = run_jobs(jobs, out=out)
    assert calls == ["disc"]
    assert [r["outcome"] for r in again] == [r["outcome"] for r in rows]
    with open(out, newline="") as f:
        assert [r["scenario"] for r in csv.DictReader(f)] == ["near", "far", "wall", "disc"]
    # the same name with other content is another scenario: run again
    calls.clear()
    changed = job_from_mapping("near", scenario(5.5))
    run_jobs([changed], out=out)
    assert calls == ["near"]


def test_a_raising_run_is_an_error_row_and_is_rerun(tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
    bad = job_from_mapping("bad", {**scenario(4.5), "planner": "nonesuch"})
    (row,) = run_jobs([bad], out=out)
    assert row["outcome"] == "error" and "nonesuch" in row["detail"]
    calls = []
    real = batch_jobs.run_job
    monkeypatch.setattr(batch_jobs, "run_job", lambda job: calls.append(job.key) or real(job))
    run_jobs([bad], out=out)
    assert calls == ["bad"]


def test_misuse_raises():
    job = job_from_mapping("a", scenario(4.5))
    with pytest.raises(ParameterError, match="--jobs"):
        run_jobs([job], workers=0)
    with pytest.raises(ParameterError, match="given twice"):
        run_jobs([job, job])
    with pytest.raises(ScenarioError, match="meta: expected a mapping"):
        job_from_mapping("m", {**scenario(4.5), "meta": [1, 2]})


def test_foreign_csv_is_refused(tmp_path):
    out = tmp_path / "other.csv"
    out.write_text("a,b\n1,2\n")
    with pytest.raises(ParameterError, match="not a usvplan batch file"):
        run_jobs([job_from_mapping("a", scenario(4.5))], out=out)


def write_scenarios(tmp_path) -> list:
    import yaml

    paths = []
    for name in ("near", "wall"):
        p = tmp_path / f"{name}.yaml"
        p.write_text(yaml.safe_dump(SCENARIOS[name]))
        paths.append(p)
    return paths


def test_job_from_path_hash_follows_the_content(tmp_path):
    p, _ = write_scenarios(tmp_path)
    a = job_from_path(p)
    assert a.key == str(p) and a.run_id == a.source == str(p.resolve())
    assert a.meta == {"difficulty": "easy", "fill": 0.1}
    assert job_from_path(p).digest == a.digest
    p.write_text(p.read_text().replace("4.5", "5.5"))
    assert job_from_path(p).digest != a.digest


def test_cli_runs_a_folder_resumes_and_prints_the_table(tmp_path, capsys):
    write_scenarios(tmp_path)
    out = tmp_path / "out" / "results.csv"
    assert main(["batch", str(tmp_path), "--out", str(out), "--no-progress"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:3] == ["difficulty", "runs", "success"]
    easy = next(line for line in lines if line.startswith("easy"))
    hard = next(line for line in lines if line.startswith("hard"))
    assert easy.split()[1:3] == ["1", "1.000"] and hard.split()[1:3] == ["1", "0.000"]
    assert hard.split()[5] == "1.000"  # the walled-off goal: no_path
    before = out.read_text()
    assert main(["batch", str(tmp_path), "--out", str(out), "--no-progress"]) == 0
    assert out.read_text() == before  # nothing run again


def test_cli_bad_input_is_one_line_and_status_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("map: {rows: ['...']}\nstart: [0.5, 0.5, 0]\ngoal: [2.5, 0.5]\nspeed: 3\n")
    assert main(["batch", str(bad), "--out", str(tmp_path / "r.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "speed: unknown key" in err[0]
    assert not (tmp_path / "r.csv").exists()
    good = write_scenarios(tmp_path)[0]
    assert main(["batch", str(good), "--out", str(tmp_path / "r.csv"), "--jobs", "0"]) == 2
    assert "--jobs" in capsys.readouterr().err


def test_montecarlo_rows_do_not_depend_on_the_worker_count():
    import numpy as np

    from usvplan.maps.grid import GridMap
    from usvplan.sim.montecarlo import run_batch

    occ = np.zeros((12, 20), dtype=bool)
    occ[4:8, 9:11] = True
    grid = GridMap(occ, resolution=1.0)
    base = {
        "vehicle": {"robot_radius": 0.3, "v_max": 1.0, "max_yaw_rate_deg": 45},
        "physics_dt": 0.1,
        "control_dt": 0.2,
        "goal_tolerance": 0.4,
        "dwa": {"dt": 0.2, "predict_time": 3.0, "v_samples": 6, "omega_samples": 9},
        "planner": "astar",
    }

    def runs(workers):
        rows = run_batch(grid, base, 3, np.random.default_rng(5), workers=workers)
        return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]

    serial = runs(1)
    assert runs(2) == serial  # spawned workers: same draws, same runs, same rows
    assert [r["run"] for r in serial] == [0, 1, 2]


def test_montecarlo_cli_refuses_a_bad_job_count(tmp_path, capsys):
    (tmp_path / "bay.txt").write_text(("." * 12 + "\n") * 8)
    argv = ["montecarlo", str(tmp_path / "bay.txt"), "--out", str(tmp_path / "o"), "--jobs", "0"]
    assert main(argv) == 2
    assert "--jobs: must be in [1, 64]" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def _register_plugin(name: str) -> None:
    """A plug-in controller (the DWA under another name), registered once per process."""
    from usvplan.control.base import CONTROLLERS

    if name not in CONTROLLERS:
        CONTROLLERS.register(name, "usvplan.control.dwa.controller:DWA")


@pytest.mark.parametrize("workers", [1, 2])
def test_an_initializer_registers_a_plug_in_in_every_worker(workers):
    from usvplan.control.base import CONTROLLERS

    jobs = [job_from_mapping(k, {**SCENARIOS[k], "controller": {"type": "dwa_plugin"}})
            for k in ("near", "far")]  # fmt: skip
    try:
        rows = run_jobs(jobs, workers, initializer=_register_plugin, initargs=("dwa_plugin",))
        assert [r["outcome"] for r in rows] == ["reached", "reached"]
    finally:
        if "dwa_plugin" in CONTROLLERS:
            CONTROLLERS.unregister("dwa_plugin")
    # without it the workers (or this process) do not know the name: error rows
    rows = run_jobs(jobs, workers)
    assert [r["outcome"] for r in rows] == ["error", "error"]
    assert "unknown controller 'dwa_plugin'" in rows[0]["detail"]
