"""Ctrl-C at many moments of a command's start-up: exit 130, one line, nothing left behind.

Each case starts ``python -m usvplan.cli.main`` and sends it SIGINT after a delay,
while it imports its modules, parses, loads the scenario, loads or compiles the
numba kernels, plans or simulates (issue 23: at 2 s, while the kernels loaded,
``simulate --animate`` ended with a segmentation fault). The process must end
with status 130 and exactly the line ``usvplan: interrupted`` on stderr, never a
negative status (death by a signal) or a traceback, and leave its folder as it
was. The earliest delay is 0.3 s: before the interpreter has run usvplan's first
line (50 ms on an idle machine, more under load) SIGINT is Python's own.
"""

from __future__ import annotations

import concurrent.futures
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _promises import CASES, _limits, check_files, snapshot

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
DELAYS_S = (0.3, 0.4, 0.55, 0.75, 1.0, 1.35, 1.8, 2.2, 2.6, 2.8, 3.0)
WORKERS = 2
HANG_GUARD_S = 60.0
SIMULATE = ["simulate", "paper_dynamic.yaml", "--out", "D", "--animate"]
# 50 runs of the small preset (picked for the 40 m map): ~15 s of work on an idle machine
MONTECARLO = ["montecarlo", "paper_40x40.txt", "--out", "mc", "--runs", "50"]
# an interrupted montecarlo keeps its finished runs for the resume, and says so
MONTECARLO_STOP = re.compile(
    r"usvplan: interrupted: (\d+) of 50 runs saved in mc/runs-partial\.csv; "
    r"run the same `usvplan montecarlo` command again to resume\n"
)
# (command line, delay [s]): the paper case at every delay, and the other long commands
CASES_RUN = [(SIMULATE, d) for d in DELAYS_S] + [
    (MONTECARLO, 1.5),
    (MONTECARLO, 4.0),
    (["plan", "paper_40x40.txt", "--start", "0,0", "--goal", "39,39", "--planner", "rrt",
      "--json"], 0.6),
]  # fmt: skip


def _interrupt_at(folder: Path, argv: list[str], delay: float) -> tuple:
    before = snapshot(folder)
    proc = subprocess.Popen(
        [sys.executable, "-m", "usvplan.cli.main", *argv],
        cwd=folder,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_limits,
    )
    time.sleep(delay)
    finished_first = proc.poll() is not None
    if not finished_first:
        os.kill(proc.pid, signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=HANG_GUARD_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        return None, out, err, finished_first, before, snapshot(folder)
    return proc.returncode, out, err, finished_first, before, snapshot(folder)


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory) -> list[tuple]:
    root = tmp_path_factory.mktemp("interrupt")
    folders = []
    for index in range(len(CASES_RUN)):
        folder = root / f"case{index}"
        folder.mkdir()
        shutil.copy(SCENARIOS / "paper_dynamic.yaml", folder)
        (folder / "maps").mkdir()
        shutil.copy(SCENARIOS / "maps" / "paper_40x40.txt", folder / "maps")
        shutil.copy(SCENARIOS / "maps" / "paper_40x40.txt", folder)
        folders.append(folder)
    with concurrent.futures.ThreadPoolExecutor(WORKERS) as pool:
        futures = [
            pool.submit(_interrupt_at, folder, argv, delay)
            for folder, (argv, delay) in zip(folders, CASES_RUN, strict=True)
        ]
        return [future.result() for future in futures]


@pytest.mark.parametrize(
    "index", range(len(CASES_RUN)), ids=[f"{a[0]} at {d} s" for a, d in CASES_RUN]
)
def test_sigint_stops_cleanly(interrupted, index):
    status, out, err, finished_first, before, after = interrupted[index]
    CASES["interrupt (subprocess)"] += 1
    assert status is not None, f"no end within {HANG_GUARD_S} s of SIGINT"
    assert "Traceback" not in out + err and "Exception ignored" not in err, err[-2000:]
    if finished_first:  # the command was done before the signal: its own promises hold
        assert status in (0, 1, 2), err
        return
    assert status == 130, (status, err[-2000:])
    stop = MONTECARLO_STOP.fullmatch(err)
    if stop:  # its saved runs, and nothing else, stay for the resume
        saved = int(stop.group(1))
        kept = {"mc", "mc/runs-partial.csv"} if saved else set()
        assert set(after) - set(before) == kept, sorted(set(after) - set(before))
        after = {k: v for k, v in after.items() if k not in kept}
    else:
        assert err == "usvplan: interrupted\n", err[-2000:]
    check_files(before, after, status)


# (command line, the stream whose first line says the status is decided, that status):
# issue 23 part 3, an error exit of 2 went on into the interpreter's shutdown and a
# SIGINT there killed the process (status -2)
AT_EXIT = [
    (["montecarlo", "paper_40x40.txt", "--out", "mc", "--preset", "harbour"], "stderr", 2),
    (["plan", "paper_40x40.txt", "--start", "0,0", "--goal", "99,99"], "stderr", 2),
    (["plan", "missing.txt", "--start", "0,0", "--goal", "9,9"], "stderr", 2),
    (["plan", "paper_40x40.txt", "--start", "0,0", "--goal", "7,0", "--json"], "stdout", 0),
    (["info"], "stderr", 2),  # argparse's usage error
]
SIGNALS_AT_EXIT = 20


@pytest.mark.parametrize(("argv", "stream", "expected"), AT_EXIT, ids=[a[0][0] for a in AT_EXIT])
def test_sigint_during_shutdown_keeps_the_status(tmp_path, argv, stream, expected):
    """SIGINTs sent as soon as the command has said its result (an error line, or its
    output) change nothing: the status stands and no line is added."""
    shutil.copy(SCENARIOS / "maps" / "paper_40x40.txt", tmp_path)
    before = snapshot(tmp_path)
    proc = subprocess.Popen(
        [sys.executable, "-m", "usvplan.cli.main", *argv], cwd=tmp_path, text=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=_limits,
    )  # fmt: skip
    first = (proc.stderr if stream == "stderr" else proc.stdout).readline()
    for _ in range(SIGNALS_AT_EXIT):  # through the whole way out
        if proc.poll() is not None:
            break
        os.kill(proc.pid, signal.SIGINT)
        time.sleep(0.002)
    out, err = proc.communicate(timeout=HANG_GUARD_S)
    err = first + err if stream == "stderr" else err
    CASES["interrupt (subprocess)"] += 1
    assert "Traceback" not in out + err and "Exception ignored" not in err, err[-2000:]
    if expected == 0 and proc.returncode == 130:  # the signal came before the end: fine too
        assert err == "usvplan: interrupted\n", err
        return
    assert proc.returncode == expected, (proc.returncode, err[-2000:])
    if expected:  # the error's one line, nothing more
        assert err.count("\n") == 1 and err.startswith("usvplan") and ": error: " in err, err
    else:
        assert err == "", err
    check_files(before, snapshot(tmp_path), proc.returncode)


SWALLOWED = """
import os, signal, sys, time, weakref
from usvplan.cli import _interrupt
if sys.argv[1] == "usvplan":
    _interrupt.install()
    _interrupt.running()


class Thing:
    pass


def callback(ref):
    os.kill(os.getpid(), signal.SIGINT)
    for _ in range(10**6):  # the KeyboardInterrupt is raised here, inside the callback
        pass


thing = Thing()
ref = weakref.ref(thing, callback)
try:
    del thing  # Python reports the interrupt as 'Exception ignored' and drops it
    start = time.monotonic()
    while time.monotonic() - start < 2:
        pass
    print("went on")
except KeyboardInterrupt:
    print("interrupted", _interrupt.seen())
"""


@pytest.mark.parametrize(("handler", "out", "reported"), [
    ("python", "went on", True), ("usvplan", "interrupted True", False)])  # fmt: skip
def test_interrupt_swallowed_by_a_callback_is_sent_again(handler, out, reported):
    """Python drops a KeyboardInterrupt raised inside a weakref callback (llvmlite's
    object-cache callback is another); usvplan's handler sends it again, unreported."""
    proc = subprocess.run(
        [sys.executable, "-c", SWALLOWED, handler],
        capture_output=True, text=True, timeout=HANG_GUARD_S, check=False,
    )  # fmt: skip
    assert proc.stdout.strip() == out, (proc.stdout, proc.stderr)
    assert ("Exception ignored" in proc.stderr) is reported, proc.stderr
