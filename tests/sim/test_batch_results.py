"""Batch results as data: the Parquet dataset, the resume key, code versions, Ctrl-C."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pyarrow.dataset as ds
import pytest
import yaml
from _batch_cases import open_water

import usvplan.sim.batch.jobs as batch_jobs
import usvplan.sim.batch.version as batch_version
from usvplan.errors import ParameterError
from usvplan.sim.batch import BATCH_COLUMNS, job_from_mapping, read_results, run
from usvplan.sim.batch.store import CsvStore, ParquetStore


def scenario(goal_x: float) -> dict:
    return open_water(goal_x, meta={"difficulty": "easy"})


def counting(monkeypatch) -> list:
    calls = []
    real = batch_jobs.run_job
    monkeypatch.setattr(batch_jobs, "run_job", lambda job: calls.append(job.key) or real(job))
    return calls


def with_version(monkeypatch, version: str) -> None:
    """Pretend the code is ``version`` (here and in the rows this process measures)."""
    monkeypatch.setattr(batch_version, "code_version", lambda: version)
    monkeypatch.setattr(batch_jobs, "worker_code_version", lambda: version)


def test_parquet_parts_are_whole_rows_readable_by_pandas_and_pyarrow(tmp_path):
    out = tmp_path / "results"
    jobs = [job_from_mapping(f"g{x}", scenario(x)) for x in (3.5, 4.5, 5.5)]
    rows = run(jobs, out=out, chunk_rows=2)
    parts = sorted(p.name for p in out.iterdir())
    assert len(parts) == 2 and all(p.startswith("part-") for p in parts)  # 2 + 1 rows
    frame = pd.read_parquet(out)
    assert list(frame.columns) == list(BATCH_COLUMNS)
    assert sorted(frame["run_id"]) == ["g3.5", "g4.5", "g5.5"]
    assert set(frame["outcome"]) == {"reached"} and set(frame["params"]) == {"{}"}
    table = ds.dataset(out, format="parquet").to_table()
    assert table.num_rows == 3 and table.schema.field("replans").type == "int64"
    assert read_results(out) == [{**r} for r in read_results(out)]
    by_id = {r["run_id"]: r for r in read_results(out)}
    for row in rows:
        stored = by_id[row["run_id"]]
        assert stored["time_to_goal_s"] == row["time_to_goal_s"]
        assert stored["code_version"] == batch_version.code_version()
        assert stored["git_commit"] == batch_version.git_commit()
        assert stored["host"] and int(stored["worker"]) == os.getpid()
        assert json.loads(stored["meta"]) == {"difficulty": "easy"}


def test_resume_needs_the_same_hash_params_and_code_version(tmp_path, monkeypatch):
    out = tmp_path / "results"
    jobs = [job_from_mapping(f"g{x}", scenario(x)) for x in (3.5, 4.5)]
    with_version(monkeypatch, "1.0+gaaa")
    run(jobs, out=out)
    calls = counting(monkeypatch)
    seen = []
    run(jobs, out=out, on_start=seen.append)
    assert calls == [] and seen[-1] == (2, 2, 0)
    with_version(monkeypatch, "1.0+gbbb")  # new code: the old rows are stale
    run(jobs, out=out, on_start=seen.append)
    assert calls == ["g3.5", "g4.5"] and seen[-1] == (0, 2, 2)
    run(jobs, out=out, on_start=seen.append)
    assert calls == ["g3.5", "g4.5"] and seen[-1] == (2, 2, 0)
    changed = [job_from_mapping("g3.5", {**scenario(3.5), "time_limit": 41})]  # other content
    run(changed, out=out)
    assert calls[-1] == "g3.5" and len(calls) == 3
    run(jobs[:1], out=out, rerun=True)  # forced
    assert len(calls) == 4
    versions = [r["code_version"] for r in read_results(out)]
    assert versions == ["1.0+gaaa"] * 2 + ["1.0+gbbb"] * 4


def test_params_are_part_of_the_key(tmp_path, monkeypatch):
    import dataclasses

    out = tmp_path / "r.csv"  # the CSV store answers the same way
    job = job_from_mapping("a", scenario(4.5))
    tuned = dataclasses.replace(job, params={"dwa.predict_time": 2.0})
    run([job], out=out)
    calls = counting(monkeypatch)
    rows = run([job, tuned], out=out)
    assert calls == ["a"] and json.loads(rows[1]["params"]) == {"dwa.predict_time": 2.0}
    assert [r["params"] for r in CsvStore(out).rows()] == ["{}", '{"dwa.predict_time": 2.0}']


def test_a_foreign_dataset_or_a_file_is_refused(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = tmp_path / "results"
    out.mkdir()
    pq.write_table(pa.table({"a": [1]}), out / "part-0.parquet")
    with pytest.raises(ParameterError, match="not a usvplan results part"):
        run([job_from_mapping("a", scenario(4.5))], out=out)
    (tmp_path / "file").write_text("x")
    with pytest.raises(ParameterError, match="is a file"):
        ParquetStore(tmp_path / "file")


def test_code_version_reads_a_worktree_head(tmp_path, monkeypatch):
    common = tmp_path / "main" / ".git"
    (common / "refs" / "heads").mkdir(parents=True)
    (common / "worktrees" / "wt").mkdir(parents=True)
    (common / "worktrees" / "wt" / "HEAD").write_text("ref: refs/heads/topic\n")
    (common / "worktrees" / "wt" / "commondir").write_text("../..\n")
    (common / "packed-refs").write_text("# pack-refs\n" + "ab" * 20 + " refs/heads/topic\n")
    pkg = tmp_path / "wt" / "src" / "usvplan"
    pkg.mkdir(parents=True)
    (tmp_path / "wt" / ".git").write_text(f"gitdir: {common / 'worktrees' / 'wt'}\n")
    monkeypatch.setattr(batch_version, "_PACKAGE", pkg)
    batch_version.git_commit.cache_clear()
    try:
        assert batch_version.git_commit() == "ab" * 20
        (common / "refs" / "heads" / "topic").write_text("cd" * 20 + "\n")  # a loose ref wins
        batch_version.git_commit.cache_clear()
        assert batch_version.git_commit() == "cd" * 20
    finally:
        batch_version.git_commit.cache_clear()


MAIN = "import sys; from usvplan.cli.main import main; sys.exit(main(sys.argv[1:]))"


def test_ctrl_c_saves_what_is_finished_in_one_line_and_a_rerun_resumes(tmp_path):
    worlds = tmp_path / "runs" / "worlds"
    worlds.mkdir(parents=True)
    for k in range(8):
        (worlds / f"s{k}.yaml").write_text(yaml.safe_dump(scenario(3.5 + 0.5 * k)))
    out = tmp_path / "runs" / "results.csv"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    argv = [sys.executable, "-c", MAIN, "batch", "worlds", "--out", "results.csv", "--jobs", "2"]
    # its own session, and SIGINT to the whole group: what a terminal's Ctrl-C does
    proc = subprocess.Popen(argv, cwd=worlds.parent, env=env, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if out.exists() and len(out.read_text().splitlines()) >= 2:  # header + a row
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    saved = len(CsvStore(out).rows())
    assert proc.returncode == 130, err
    assert err.splitlines() == [
        f"usvplan: interrupted: {saved} of 8 runs saved in results.csv; "
        "run the same `usvplan batch` command again to resume"
    ]
    assert 1 <= saved < 8
    # the same folder from elsewhere (another spelling of the paths): resumed, no duplicates
    again = subprocess.run(
        [sys.executable, "-c", MAIN, "batch", "runs/worlds", "--out", "runs/results.csv",
         "--quiet"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert again.returncode == 0, again.stderr
    assert again.stderr.startswith(f"resuming: {saved} of 8 runs already in the results")
    ids = [r["run_id"] for r in CsvStore(out).rows()]
    assert sorted(ids) == sorted(str((worlds / f"s{k}.yaml").resolve()) for k in range(8))


def test_no_bar_when_stderr_is_not_a_terminal(capsys):
    run([job_from_mapping("a", scenario(3.5))], progress=True)
    assert capsys.readouterr().err == ""  # tqdm's bar only on a terminal


def test_cli_bad_sweep_is_one_line_and_status_2(tmp_path, capsys):
    from usvplan.cli.main import main

    spec = tmp_path / "sweep.yaml"
    spec.write_text("scenarios: [{worlds: clutter, count: 50}]\nrepetitions: 3\nmax_runs: 100\n")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "r")]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"usvplan: error: {spec}: max_runs: the sweep expands to 150 runs, at most 100 "
        "(the spec; see docs/limits.md)"
    ]
    assert not (tmp_path / "r").exists()
