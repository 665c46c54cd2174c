"""The CLI's promises, checked on every fuzz case, and the count of cases run.

A case is one command line against one set of input files. Whatever the input,
``usvplan`` must exit 0, 1 or 2; on 2 print exactly one ``usvplan...: error:``
line on stderr; never print a traceback; leave its inputs byte for byte as they
were; and leave no file behind (no output, no hidden temporary) unless it
succeeded, and then only the files it names. Subprocess cases also run under a
memory limit (``RLIMIT_AS``) and a timeout that only guards against a hang.
"""

from __future__ import annotations

import collections
import hashlib
import os
import resource
import subprocess
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path

from usvplan.cli.main import main

CASES: collections.Counter[str] = collections.Counter()
"""Cases run in this session, by kind (checked when the session ends, ``conftest.py``)."""

MIN_CASES = 1000
"""Generated cases one full run of ``tests/fuzz`` must reach."""

KINDS = (
    "ros yaml values", "movingai header", "image header", "npy header", "map load options",
    "plan numbers", "bench scen", "ais csv", "traffic options", "scenario yaml values",
    "output is the input", "output not a regular file", "output folder refused", "output sets",
    "issue kinds (subprocess)", "python api edges", "input not a regular file",
    "subprocess sweep", "interrupt (subprocess)", "input bounds",
)  # fmt: skip
"""Every kind of case; when all of them ran, the session holds the full suite."""


def case_count_shortfall(cases: collections.Counter[str]) -> str:
    """Why the cases run fall short of :data:`MIN_CASES` ("" if they do not, or if only
    part of ``tests/fuzz`` ran: some kind has no case)."""
    if any(k not in cases for k in KINDS):
        return ""
    total = sum(cases.values())
    return "" if total >= MIN_CASES else f"{total} fuzz cases, fewer than {MIN_CASES}"


HANG_GUARD_S = 180.0
"""Subprocess timeout: a guard against a hang, not a timing assertion."""

MEMORY_LIMIT_BYTES = 3 * 2**30
"""Address space of a child process: numba and LLVM need ~1 GiB of it to start."""


def snapshot(folder: Path) -> dict[str, str]:
    """Every entry under ``folder``: a file's SHA-256, ``dir``, a link's target or ``special``."""
    entries = {}
    for path in sorted(folder.rglob("*")):
        name = str(path.relative_to(folder))
        if path.is_symlink():
            entries[name] = f"link -> {os.readlink(path)}"
        elif path.is_file():
            entries[name] = hashlib.sha256(path.read_bytes()).hexdigest()
        elif path.is_dir():
            entries[name] = "dir"
        else:
            entries[name] = "special"
    return entries


def check_streams(status: object, out: str, err: str) -> None:
    """Exit status in {0, 1, 2}; one error line for 2; no traceback anywhere."""
    assert status in (0, 1, 2), (status, err[-2000:])
    assert "Traceback" not in out and "Traceback" not in err, err[-2000:]
    if status == 2:
        lines = err.splitlines()
        assert len(lines) == 1, err[-2000:]
        assert lines[0].startswith("usvplan") and ": error: " in lines[0], lines[0]


def check_files(
    before: dict[str, str], after: dict[str, str], status: object, outputs: Iterable[str] = ()
) -> None:
    """Inputs unchanged; nothing new unless status 0, and then only ``outputs`` (and below)."""
    for name, digest in before.items():
        assert after.get(name) == digest, f"input {name} was changed, replaced or removed"
    new = sorted(set(after) - set(before))
    hidden = [n for n in new if any(part.startswith(".") for part in Path(n).parts)]
    assert not hidden, f"temporary files left behind: {hidden}"
    if status != 0:
        assert not new, f"status {status} but files were left behind: {new}"
        return
    allowed = tuple(outputs)
    stray = [n for n in new if not any(n == o or n.startswith(f"{o}/") for o in allowed)]
    assert not stray, f"files written that the command does not name: {stray}"


def run_in_process(
    argv: Sequence[str], capsys, folder: Path, outputs: Iterable[str] = (), kind: str = "cli"
) -> tuple[int, str, str]:
    """Run ``usvplan ARGV`` in this process; check every promise; return (status, out, err)."""
    before = snapshot(folder)
    try:
        status = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse exits from inside parse_args
        status = exc.code
    out, err = capsys.readouterr()
    check_streams(status, out, err)
    check_files(before, snapshot(folder), status, outputs)
    CASES[kind] += 1
    return status, out, err


def _limits() -> None:  # runs in the child, before exec
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT_BYTES, MEMORY_LIMIT_BYTES))


def launch(
    argv: Sequence[str], folder: Path, timeout: float = HANG_GUARD_S
) -> tuple[subprocess.CompletedProcess | subprocess.TimeoutExpired, dict, dict]:
    """Run ``python -m usvplan.cli.main ARGV`` in ``folder`` under the memory limit.

    Returns the finished process (or the :class:`subprocess.TimeoutExpired` of a
    hang) and the snapshots of ``folder`` before and after; checks nothing, so
    that cases can run side by side and be checked one by one.
    """
    before = snapshot(folder)
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "usvplan.cli.main", *map(str, argv)],
            cwd=folder,
            capture_output=True,
            text=True,
            timeout=timeout,
            preexec_fn=_limits,
            env={**os.environ, "PYTHONFAULTHANDLER": "1"},
            check=False,
        )
    except subprocess.TimeoutExpired as exc:
        return exc, before, snapshot(folder)
    return proc, before, snapshot(folder)


def check_launch(
    launched: tuple, outputs: Iterable[str] = (), kind: str = "subprocess"
) -> subprocess.CompletedProcess:
    """Check every promise on the result of :func:`launch`; count the case."""
    proc, before, after = launched
    CASES[kind] += 1
    if isinstance(proc, subprocess.TimeoutExpired):
        raise AssertionError(f"no answer within the hang guard of {proc.timeout} s: {proc.cmd}")
    check_streams(proc.returncode, proc.stdout, proc.stderr)
    check_files(before, after, proc.returncode, outputs)
    return proc


def run_subprocess(
    argv: Sequence[str], folder: Path, outputs: Iterable[str] = (), kind: str = "subprocess"
) -> subprocess.CompletedProcess:
    """:func:`launch` and :func:`check_launch` one case."""
    return check_launch(launch(argv, folder), outputs, kind)
