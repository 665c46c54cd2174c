"""``engine="dask"``: a real LocalCluster, a real ``dask scheduler`` + ``dask worker``,
a worker killed mid-run (retried, then an error row; never lost)."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from _batch_cases import open_water

from usvplan.cli.main import main
from usvplan.sim.batch import job_from_mapping, read_results, run
from usvplan.sim.batch.dask_engine import dask_client


def scenario(goal_x: float, cells: int = 8) -> dict:
    return open_water(goal_x, cells, time_limit=120, meta={"difficulty": "easy"})


def same(rows: list[dict]) -> list[tuple]:
    return [(r["run_id"], r["outcome"], r["time_to_goal_s"], r["path_length_m"]) for r in rows]


@pytest.fixture(scope="module")
def cluster():
    with dask_client(2, retries=1) as client:  # 2 single-threaded worker processes
        yield client


def test_two_workers_give_the_rows_of_a_serial_run(cluster, tmp_path):
    jobs = [job_from_mapping(f"g{x}", scenario(x)) for x in (3.5, 5.5, 7.5)]
    rows = run(jobs, out=tmp_path / "results", engine="dask", client=cluster)
    assert same(rows) == same(run(jobs))
    workers = {r["worker"] for r in rows}
    assert str(os.getpid()) not in workers and 1 <= len(workers) <= 2
    # the dataset holds the rows in the order they finished (two workers: either order)
    assert sorted(same(read_results(tmp_path / "results"))) == sorted(same(rows))


def _kill_a_busy_worker(client, killed: list) -> None:
    """Wait until a run is assigned to a worker, then SIGKILL that worker process.

    At once: a task assigned to a worker that dies counts against it whether it had
    started or not, and these runs take only 0.4-0.7 s on an idle machine (a pause
    "into the run" of 0.3 s sometimes came after its end: the kill then cost nothing).
    """
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not killed:
        busy = [w for w, tasks in client.processing().items() if tasks]
        if busy:
            pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)
        time.sleep(0.05)


def _allowed_failures(client, n: int) -> None:
    def setter(dask_scheduler=None):
        dask_scheduler.allowed_failures = n

    client.run_on_scheduler(setter)


def test_a_killed_worker_loses_nothing(cluster, tmp_path):
    out = tmp_path / "results"
    jobs = [job_from_mapping(f"long{x}", scenario(x, cells=40)) for x in (30.5, 38.5)]
    for allowed, expect_error in ((1, False), (0, True)):
        _allowed_failures(cluster, allowed)
        killed: list = []
        killer = threading.Thread(target=_kill_a_busy_worker, args=(cluster, killed))
        killer.start()
        rows = run(jobs, out=out, engine="dask", client=cluster, rerun=True)
        killer.join()
        assert killed, "no worker was busy"
        assert [r["run_id"] for r in rows] == [j.run_id for j in jobs]
        errors = [r for r in rows if r["outcome"] == "error"]
        if expect_error:  # no retry left: the runs it held are error rows naming the error
            assert 1 <= len(errors) <= 2  # the one running, and the one queued there
            assert all("KilledWorker" in r["detail"] for r in errors)
        else:  # the scheduler ran it again on the other (or the restarted) worker
            assert errors == [] and str(killed[0]) not in {r["worker"] for r in rows}
    _allowed_failures(cluster, 1)
    again = run(jobs, out=out, engine="dask", client=cluster)  # the error row is run again
    assert [r["outcome"] for r in again] == ["reached"] * 2


def test_the_cli_on_a_scheduler_and_worker_started_apart(tmp_path):
    folder = tmp_path / "worlds"
    folder.mkdir()
    for x in (3.5, 5.5):
        (folder / f"g{x}.yaml").write_text(yaml.safe_dump(scenario(x)))
    info = tmp_path / "scheduler.json"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    dask = [sys.executable]
    procs = [
        subprocess.Popen([dask[0], "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                          "--port", "0", "--no-dashboard", "--scheduler-file", str(info)],
                         env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL),
    ]  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(
            subprocess.Popen([dask[0], "-m", "distributed.cli.dask_worker", address,
                              "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
                             env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        )  # fmt: skip
        out = tmp_path / "results"
        argv = ["batch", str(folder), "--out", str(out), "--engine", "dask", "--quiet"]
        assert main([*argv, "--scheduler", address]) == 0
        rows = read_results(out)
        assert sorted(r["scenario"] for r in rows) == sorted(str(p) for p in folder.iterdir())
        assert {r["outcome"] for r in rows} == {"reached"}
        assert main([*argv, "--scheduler", str(info)]) == 0  # the scheduler file: resumed
        assert len(read_results(out)) == 2
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def _group(pgid: int) -> dict[int, str]:
    """The processes of process group ``pgid``: pid -> state (``Z``: a zombie)."""
    found = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                stat = Path(f"/proc/{name}/stat").read_text()
            except OSError:
                continue  # gone meanwhile
            fields = stat[stat.rfind(")") + 2 :].split()  # after "pid (comm) "
            if int(fields[2]) == pgid:
                found[int(name)] = fields[0]
    return found


# moments of the start-up, seen from outside: (engine, processes in the group besides
# the command, then seconds more): a first child spawning (the resource tracker, a
# worker importing), both workers importing (the driver warming up), the workers joining
START_UP = [("dask", 1, 0.0), ("dask", 3, 0.0), ("dask", 3, 0.8),
            ("processes", 3, 0.0), ("processes", 3, 0.4)]  # fmt: skip
STOP_LINE = re.compile(
    r"usvplan: interrupted(: 0 of 3 runs saved in results; run the same `usvplan batch` "
    r"command again to resume)?\n"
)


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads the process table in /proc")
@pytest.mark.parametrize(("engine", "children", "then"), START_UP)
def test_ctrl_c_during_the_start_up_is_one_line(tmp_path, engine, children, then):
    """SIGINT to the whole process group (a terminal's Ctrl-C) while the LocalCluster
    (or the pool) starts: exit 130, one line, no traceback from any process, no
    process left. Before, a Dask worker interrupted in its imports printed its
    traceback, a LocalCluster interrupted half-built left its queues to the resource
    tracker's "leaked semaphore objects" warning, and the pool's idle workers could
    outlive the command, waiting for jobs for ever."""
    folder = tmp_path / "worlds"
    folder.mkdir()
    for x in (3.5, 5.5, 7.5):
        (folder / f"g{x}.yaml").write_text(yaml.safe_dump(scenario(x)))
    argv = [sys.executable, "-m", "usvplan.cli.main", "batch", "worlds", "--out", "results",
            "--engine", engine, "--jobs", "2", "--quiet"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.Popen(argv, cwd=tmp_path, env=env, start_new_session=True, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while proc.poll() is None and time.monotonic() < deadline:
            if len(_group(proc.pid)) > children:
                break
            time.sleep(0.005)
        time.sleep(then)
        assert proc.poll() is None, "the batch ended before the interrupt"
        os.killpg(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=120)  # to the end of every process's stderr
        assert proc.returncode == 130 and out == "", (proc.returncode, err[-3000:])
        assert STOP_LINE.fullmatch(err), err[-3000:]
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and set(_group(proc.pid).values()) - {"Z"}:
            time.sleep(0.1)
        assert set(_group(proc.pid).values()) <= {"Z"}, _group(proc.pid)  # zombies: reaped
    finally:
        if proc.poll() is None or set(_group(proc.pid).values()) - {"Z"}:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
