"""Inputs that are not regular files (a FIFO would block, ``/dev/zero`` never ends).

Every input of every sub-command, given a FIFO, a character device or a folder,
is refused in one line before it is opened. In process, with an alarm as the
hang guard (a FIFO that is opened blocks for ever).
"""

from __future__ import annotations

import os
import signal

import pytest
from _promises import run_in_process

HANG_GUARD_S = 60

# command lines with one input replaced by X
COMMANDS = {
    "info": ["info", "X", "--format", "text"],
    "convert": ["convert", "X", "out.txt", "--format", "text"],
    "plan": ["plan", "X", "--start", "0,0", "--goal", "1,1"],
    "bench map": ["bench", "X", "--scen", "ok.scen"],
    "bench scen": ["bench", "ok.map", "--scen", "X"],
    "traffic": ["traffic", "X", "--origin", "40,-74", "--out", "o.yaml"],
    "simulate": ["simulate", "X", "--out", "run"],
    "simulate map file": ["simulate", "s.yaml", "--out", "run"],
    "montecarlo map": ["montecarlo", "X", "--out", "mc"],
    "montecarlo base": ["montecarlo", "water.txt", "--out", "mc", "--base", "X"],
}


def _alarm(signum, frame):
    raise TimeoutError(f"no answer within {HANG_GUARD_S} s: an input was opened and blocked")


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "/dev/null", "folder"])
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_an_input_that_is_not_a_regular_file_is_refused(inputs, capsys, monkeypatch, command,
                                                        kind):  # fmt: skip
    folder = inputs / "not-regular"
    folder.mkdir(exist_ok=True)
    for name in ("ok.scen", "ok.map"):
        (folder / name).write_bytes((inputs / name).read_bytes())
    (folder / "water.txt").write_text(("." * 12 + "\n") * 12)
    if not (folder / "fifo").exists():
        os.mkfifo(folder / "fifo")
    (folder / "folder").mkdir(exist_ok=True)
    source = {"fifo": "fifo", "folder": "folder"}.get(kind, kind)
    (folder / "s.yaml").write_text(
        f"map: {{file: {source if source.startswith('/') else folder / source}, format: text}}\n"
        "start: [0.5, 0.5, 0]\ngoal: [1.5, 0.5]\n"
    )
    monkeypatch.chdir(folder)
    argv = [source if a == "X" else a for a in COMMANDS[command]]
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_GUARD_S)
    try:
        status, _, err = run_in_process(argv, capsys, folder, kind="input not a regular file")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert status == 2, err
    words = "Is a directory" if kind == "folder" else "not a regular file"
    # plan and montecarlo take no --format: a name without extension is refused first
    assert words in err or "unknown map format '(none)'" in err, err
