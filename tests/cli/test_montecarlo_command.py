"""``usvplan montecarlo``: the batch files, determinism, and bad input."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from usvplan.cli.main import main
from usvplan.sim.montecarlo import RUN_COLUMNS

HANG_GUARD_S = 120.0
"""A guard against a hang (never a timing assertion)."""

BASE = """\
physics_dt: 0.1
control_dt: 0.2
goal_tolerance: 0.4
vehicle: {robot_radius: 0.3, v_max: 1.0, a_v_max: 0.5, max_yaw_rate_deg: 45}
dwa: {dt: 0.2, predict_time: 3.0, v_samples: 6, omega_samples: 9, stuck_time: 8.0}
"""


@pytest.fixture()
def files(tmp_path):
    rows = ["." * 24] * 16
    rows[5] = "......####......##......"
    rows[11] = "...##..........####....."
    (tmp_path / "bay.txt").write_text("\n".join(rows) + "\n")
    (tmp_path / "base.yaml").write_text(BASE)
    return tmp_path


def run(files, *extra):
    argv = ["montecarlo", str(files / "bay.txt"), "--base", str(files / "base.yaml")]
    return main([*argv, "--no-progress", "--runs", "3", *extra])


def test_writes_one_row_per_run_and_a_summary(files, capsys):
    assert run(files, "--out", str(files / "a")) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("3 runs: reached 3; least gap to the map ")
    assert printed[1:] == [str(files / "a" / "runs.csv"), str(files / "a" / "summary.json")]
    with open(files / "a" / "runs.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == list(RUN_COLUMNS) and len(table) == 3
    assert [r["run"] for r in table] == ["0", "1", "2"]
    summary = json.loads((files / "a" / "summary.json").read_text())
    assert summary["runs"] == 3 and summary["outcomes"] == {"reached": 3}
    assert summary["min_dist_static_m"] == min(float(r["min_dist_static_m"]) for r in table)
    assert summary["min_dist_static_m"] >= 0.1 - 1e-3  # the default static_margin


def test_same_seed_same_runs(files, capsys):
    assert run(files, "--out", str(files / "a"), "--seed", "4") == 0
    assert run(files, "--out", str(files / "b"), "--seed", "4") == 0
    assert run(files, "--out", str(files / "c"), "--seed", "5") == 0

    def rows(name):
        with open(files / name / "runs.csv", newline="") as f:
            return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in csv.DictReader(f)]

    assert rows("a") == rows("b") and rows("a") != rows("c")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--runs", "0"], "--runs: must be in [1, 100000], got 0"),
        (["--max-discs", "-2"], "--max-discs: must be in [0, 1000], got -2"),
        (["--max-discs", "100000000"], "--max-discs: must be in [0, 1000], got 100000000"),
        (["--runs", "9" * 30], f"--runs: must be in [1, 100000], got {'9' * 30}"),
        (["--disc-speed", "2,1"], "--disc-speed: need finite LO <= HI"),
        (["--disc-radius", "0,1"], "--disc-radius: need finite LO <= HI with LO > 0"),
        (["--disc-radius", "nan,1"], "--disc-radius: need finite LO <= HI"),
        (["--disc-speed", "1"], "expected two numbers 'A,B', got '1'"),
        (["--seed", "-1"], "--seed: must be >= 0"),
        (["--preset", "boat"], "invalid choice"),
    ],
)
def test_bad_options_are_one_line_and_exit_2(files, capsys, extra, message):
    out = files / "never"
    try:
        status = run(files, "--out", str(out), *extra)
    except SystemExit as exc:  # argparse rejects some itself
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and message in err, err
    assert not out.exists()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("dwa: {dt: 0.2}\ndwa: {dt: 0.1}\n", "duplicate key 'dwa' on line 2 (first on line 1)"),
        ("goal: [1, 2]\n", "goal: drawn for every run, not part of the base scenario"),
        ("vehicle: {radius: 1}\n", "vehicle.radius: unknown parameter"),
        ("dwa: [1, 2\n", "not valid YAML"),
        ("- 1\n- 2\n", "a base scenario must be a mapping of keys"),
    ],
)
def test_bad_base_is_one_line_naming_the_file(files, capsys, text, message):
    (files / "base.yaml").write_text(text)
    out = files / "never"
    assert run(files, "--out", str(out)) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usvplan: error: {files / 'base.yaml'}: ") and message in err, err
    assert err.count("\n") == 1 and not out.exists()


RESUME_RUNS = 16


def _table(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_interrupted_then_run_again_resumes_to_the_uninterrupted_result(files, capsys):
    """Ctrl-C (SIGINT to a real process group, as a terminal sends it) keeps the finished
    runs; the same command again runs only the others and writes what an uninterrupted
    run with the seed writes. (The pool's rows are those of one process:
    tests/sim/test_batch.py; its Ctrl-C: tests/sim/test_batch_dask.py.)"""
    argv = ["montecarlo", str(files / "bay.txt"), "--base", str(files / "base.yaml"),
            "--no-progress", "--runs", str(RESUME_RUNS), "--seed", "3"]  # fmt: skip
    partial = files / "a" / "runs-partial.csv"
    proc = subprocess.Popen(
        [sys.executable, "-m", "usvplan.cli.main", *argv, "--out", str(files / "a")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + HANG_GUARD_S
    while proc.poll() is None and time.monotonic() < deadline:
        if partial.exists() and partial.read_text().count("\n") >= 3:  # header + 2 runs
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=HANG_GUARD_S)
    saved = {r["run_id"]: r for r in _table(partial)}
    assert proc.returncode == 130 and out == "", (proc.returncode, err)
    assert err == (
        f"usvplan: interrupted: {len(saved)} of {RESUME_RUNS} runs saved in {partial}; "
        "run the same `usvplan montecarlo` command again to resume\n"
    )
    assert 2 <= len(saved) < RESUME_RUNS and not (files / "a" / "runs.csv").exists()

    assert main([*argv, "--out", str(files / "a")]) == 0
    resumed_err = capsys.readouterr().err
    assert resumed_err == (
        f"resuming: {len(saved)} of {RESUME_RUNS} runs already in {partial} "
        "(same scenario, parameters and code)\n"
    )
    assert main([*argv, "--out", str(files / "b")]) == 0  # uninterrupted
    resumed, whole = _table(files / "a" / "runs.csv"), _table(files / "b" / "runs.csv")
    for row in resumed:  # the saved runs were not run again: their own wall times
        if f"run {row['run']}" in saved:
            assert row["wall_time_s"] == saved[f"run {row['run']}"]["wall_time_s"]

    def same(rows):
        return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]

    assert len(whole) == RESUME_RUNS and same(resumed) == same(whole)
    assert not partial.exists()  # runs.csv holds them all
    summaries = [json.loads((files / f / "summary.json").read_text()) for f in "ab"]
    assert summaries[0]["outcomes"] == summaries[1]["outcomes"]
