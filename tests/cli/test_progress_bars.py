"""Progress bars: tqdm's, on stderr, when it is a terminal (a pseudo-terminal here)."""

from __future__ import annotations

import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios

import pytest

HANG_GUARD_S = 120.0
"""A guard against a hang (never a timing assertion)."""


def _on_a_terminal(argv: list[str], cwd) -> tuple[int, str, str]:
    """Run ``usvplan ARGV`` with stderr on a pseudo-terminal; (status, stdout, stderr)."""
    master, slave = pty.openpty()
    # a terminal of 100 x 24 (a new pseudo-terminal has 0 columns: tqdm draws nothing there)
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-m", "usvplan.cli.main", *argv], cwd=cwd, stdout=subprocess.PIPE,
        stderr=slave, text=True,
    )  # fmt: skip
    out = proc.communicate(timeout=HANG_GUARD_S)[0]
    os.close(slave)  # only now: closed, Linux may drop what the master has not read
    os.set_blocking(master, False)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except (BlockingIOError, OSError):  # all read (or EIO: nothing more)
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return proc.returncode, out, b"".join(chunks).decode(errors="replace")


@pytest.mark.parametrize(("kind", "worlds", "quiet"), [
    ("encounters", 6, False), ("encounters", 6, True), ("clutter", 2, False),
    ("dynamic", 2, False)])  # fmt: skip
def test_worlds_show_a_bar_on_a_terminal(tmp_path, kind, worlds, quiet):
    argv = ["worlds", kind, "--count", "2", "--out", "w", *(["--quiet"] * quiet)]
    status, out, err = _on_a_terminal(argv, tmp_path)
    assert status == 0 and out == f"{worlds} {kind} worlds in w\n", (status, out, err)
    if quiet:
        assert err == ""
    else:  # to the end (encounters: 2 of each kind), with tqdm's rate
        assert f"worlds {kind}: 100%" in err and f" {worlds}/{worlds} " in err, err
        assert "world/s" in err, err


def test_worlds_encounters_has_no_bar_off_a_terminal(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "usvplan.cli.main", "worlds", "encounters", "--count", "1",
         "--out", "enc"], cwd=tmp_path, capture_output=True, text=True, timeout=HANG_GUARD_S,
    )  # fmt: skip
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
