"""Output safety: no command overwrites its input, writes a device, or leaves part of a set.

Targets are drawn as other spellings of an input (``./``, ``sub/../``, a symlink, a
hard link), FIFOs, devices, folders and paths under a regular file; each must be
refused in one line, before any work, with the input byte for byte unchanged.
Output sets (``simulate``, ``montecarlo``, ``reproduce``) are written whole or not
at all: a failing file leaves nothing, a blocked destination moves nothing.
"""

from __future__ import annotations

import errno
import os
import signal
import stat
import sys
import types
from pathlib import Path

import pytest
from _promises import CASES, run_in_process, run_subprocess, snapshot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from usvplan._atomic import check_target
from usvplan.errors import ParameterError

FUZZ = settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

# command line writing OUT from IN (the name of the input in the case folder)
WRITERS = {
    "convert": (["convert", "IN", "OUT"], "in.txt"),
    "convert to ROS": (["convert", "IN", "OUT", "--to", "ros"], "in.pgm"),
    "traffic": (["traffic", "IN", "--origin", "40,-74", "--out", "OUT"], "in.csv"),
    "plan --plot": (["plan", "IN", "--start", "0,0", "--goal", "1,1", "--plot", "OUT"], "in.png"),
}


def _folder(inputs: Path, name: str) -> Path:
    folder = inputs / name
    folder.mkdir(exist_ok=True)
    for source in ("ok.txt", "ok.csv", "m.pgm"):
        data = (inputs / source).read_bytes()
        (folder / {"ok.txt": "in.txt", "ok.csv": "in.csv", "m.pgm": "in.pgm"}[source]).write_bytes(
            data
        )
    (folder / "in.png").write_bytes(_png())
    (folder / "sub").mkdir(exist_ok=True)
    for link, kind in (("link", "sym"), ("hard", "hard")):
        for name in ("in.txt", "in.csv", "in.pgm", "in.png"):
            target = folder / f"{link}-{name}"
            if not target.exists():
                (os.symlink if kind == "sym" else os.link)(folder / name, target)
    return folder


def _png() -> bytes:
    import io

    import numpy as np
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.full((3, 3), 254, np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


def _argv(command: str, source: Path, out: object) -> list[str]:
    template, _ = WRITERS[command]
    return [str(source) if a == "IN" else str(out) if a == "OUT" else a for a in template]


@FUZZ
@given(
    command=st.sampled_from(sorted(WRITERS)),
    prefix=st.lists(st.sampled_from(["./", "sub/../", "nosuch/../", "sub/./../"]), max_size=3),
    spelling=st.sampled_from(["same", "symlink", "hardlink", "relative"]),
)
def test_an_output_that_is_the_input_is_refused(inputs, capsys, monkeypatch, command, prefix,
                                                spelling):  # fmt: skip
    """``traffic sf.csv --out sf.csv``, ``convert a.txt ./sub/../a.txt``, via links: refused."""
    folder = _folder(inputs, "same")
    name = WRITERS[command][1]
    shown = {"same": name, "symlink": f"link-{name}", "hardlink": f"hard-{name}",
             "relative": name}[spelling]  # fmt: skip
    if command == "convert to ROS":  # the .pgm beside OUT.yaml is the input
        shown = Path(shown).with_suffix(".yaml").name if spelling != "same" else "in.yaml"
        if spelling in ("symlink", "hardlink"):
            shown = "in.yaml"
    out = "".join(prefix) + shown
    monkeypatch.chdir(folder)
    out_path = out if spelling == "relative" else folder / out
    status, _, err = run_in_process(
        _argv(command, folder / name, out_path), capsys, folder, kind="output is the input"
    )
    assert status == 2 and "is an input of this command" in err, err


NOT_REGULAR = ("fifo", "folder", "under a file", "/dev/null", "/dev/full")


@pytest.mark.parametrize("command", sorted(WRITERS))
@pytest.mark.parametrize("target", NOT_REGULAR)
def test_an_output_that_is_not_a_regular_file_is_refused(inputs, capsys, command, target):
    """A device (``/dev/full``), FIFO or folder is refused naming it; a device stays a device."""
    folder = _folder(inputs, "special")
    suffix = {"convert": ".txt", "convert to ROS": ".yaml", "traffic": ".yaml"}.get(command, ".png")
    if target == "fifo":
        out = folder / f"fifo{suffix}"
        if not out.exists():
            os.mkfifo(out)
    elif target == "folder":
        out = folder / f"dir{suffix}"
        out.mkdir(exist_ok=True)
    elif target == "under a file":
        out = folder / "in.txt" / f"x{suffix}"
    else:
        # guard: were the refusal gone, the command would replace the device node
        with pytest.raises(ParameterError):
            check_target(target)
        out = target
    device = os.stat(target).st_rdev if target.startswith("/dev/") else None
    argv = _argv(command, folder / WRITERS[command][1], out)
    if target.startswith("/dev/") and command != "plan --plot":
        argv += ["--to", "text"] if command == "convert" else []
    status, _, err = run_in_process(argv, capsys, folder, kind="output not a regular file")
    assert status == 2, err
    if target.startswith("/dev/"):
        assert stat.S_ISCHR(os.stat(target).st_mode) and os.stat(target).st_rdev == device


SET_COMMANDS = {
    "simulate": ["simulate", "good.yaml", "--out", "OUT"],
    "montecarlo": ["montecarlo", "water.txt", "--out", "OUT", "--preset", "small", "--runs", "1"],
    "reproduce": ["reproduce", "global", "--out", "OUT", "--quick"],
}


@pytest.mark.parametrize("command", sorted(SET_COMMANDS))
@pytest.mark.parametrize("target", ["the input", "a regular file", "under a file", "/dev/null",
                                    "a fifo"])  # fmt: skip
def test_an_output_folder_that_cannot_be_one_is_refused_before_work(inputs, capsys, command,
                                                                   target):  # fmt: skip
    folder = inputs / "sets"
    folder.mkdir(exist_ok=True)
    (folder / "good.yaml").write_bytes((inputs / "good.yaml").read_bytes())
    (folder / "water.txt").write_text(("." * 12 + "\n") * 12)
    if not (folder / "fifo").exists():
        os.mkfifo(folder / "fifo")
    out = {
        "the input": folder / SET_COMMANDS[command][1],
        "a regular file": folder / "good.yaml",
        "under a file": folder / "water.txt" / "run",
        "/dev/null": Path("/dev/null"),
        "a fifo": folder / "fifo",
    }[target]
    if command == "reproduce" and target == "the input":
        out = folder / "water.txt"
    argv = [str(out) if a == "OUT" else str(folder / a) if a in ("good.yaml", "water.txt") else a
            for a in SET_COMMANDS[command]]  # fmt: skip
    status, _, err = run_in_process(argv, capsys, folder, kind="output folder refused")
    assert status == 2 and "Not a directory" in err, err


def _fail_fig15(result, path):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))


def test_simulate_leaves_nothing_when_one_file_cannot_be_written(inputs, capsys, monkeypatch):
    """fig15.png fails (disk full): no trace.csv, no summary.json, no folder, no temporary."""
    monkeypatch.setattr("usvplan.viz.sim_plots.plot_fig15", _fail_fig15)
    out = inputs / "simfail" / "run"
    status, _, err = run_in_process(
        ["simulate", inputs / "good.yaml", "--out", out], capsys, inputs, kind="output sets"
    )
    assert status == 2
    assert err == f"usvplan: error: {out / 'fig15.png'}: No space left on device\n"
    assert not (inputs / "simfail").exists()  # nor the parent folder it made


@pytest.mark.parametrize("name", ["fig15.png", "run.gif", "trace.csv"])
def test_simulate_into_a_folder_with_a_blocked_name_moves_nothing(inputs, capsys, name):
    """run/run.gif is a folder: refused before the run, naming it (not a temporary)."""
    out = inputs / f"blocked-{name}"
    (out / name).mkdir(parents=True, exist_ok=True)
    (out / "keep.txt").write_text("mine")
    argv = ["simulate", inputs / "good.yaml", "--out", out, "--animate"]
    status, _, err = run_in_process(argv, capsys, inputs, kind="output sets")
    assert status == 2 and err == f"usvplan: error: {out / name}: Is a directory\n"
    assert sorted(p.name for p in out.iterdir()) == sorted([name, "keep.txt"])


def test_a_blocked_name_found_only_at_the_end_moves_nothing(tmp_path):
    """A destination that turns bad during the work: the whole set stays out."""
    from usvplan._atomic import atomic_write_text, output_folder

    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(IsADirectoryError, match=r"late\.txt"):
        with output_folder(out) as staging:
            atomic_write_text(staging / "early.txt", "1")
            atomic_write_text(staging / "late.txt", "2")
            (out / "late.txt").mkdir()  # made meanwhile
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt", "late.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no staging folder left
    CASES["output sets"] += 1


def test_simulate_replaces_its_files_and_leaves_others(inputs, capsys):
    """Into an existing folder: the set's files replace their namesakes (keeping their mode)."""
    out = inputs / "again"
    out.mkdir(exist_ok=True)
    (out / "trace.csv").write_text("old")
    os.chmod(out / "trace.csv", 0o640)
    (out / "notes.md").write_text("mine")
    source = inputs / "again-input"  # the folder whose files must stay as they were
    source.mkdir(exist_ok=True)
    (source / "good.yaml").write_bytes((inputs / "good.yaml").read_bytes())
    status, stdout, _ = run_in_process(
        ["simulate", source / "good.yaml", "--out", out],
        capsys,
        source,
        kind="output sets",
    )
    assert status in (0, 1)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["fig14.png", "fig15.png", "notes.md", "run.npz", "summary.json", "trace.csv"]
    assert (out / "notes.md").read_text() == "mine"
    assert (out / "trace.csv").read_text().startswith("t,")
    assert stat.S_IMODE(os.stat(out / "trace.csv").st_mode) == 0o640
    assert str(out / "trace.csv") in stdout.splitlines()  # the printed paths are the final ones


def test_montecarlo_with_a_blocked_summary_moves_nothing(inputs, capsys):
    folder = inputs / "mcblocked"
    (folder / "mc" / "summary.json").mkdir(parents=True, exist_ok=True)
    (folder / "water.txt").write_text(("." * 12 + "\n") * 12)
    argv = ["montecarlo", folder / "water.txt", "--out", folder / "mc", "--preset", "small",
            "--runs", "1", "--no-progress"]  # fmt: skip
    status, _, err = run_in_process(argv, capsys, folder, kind="output sets")
    assert status == 2 and "summary.json: Is a directory" in err
    assert sorted(p.name for p in (folder / "mc").iterdir()) == ["summary.json"]


def _fake_experiment(fail: bool) -> types.ModuleType:
    module = types.ModuleType("fake")

    def run(out, *, quick, progress):
        from usvplan._atomic import atomic_write_text

        atomic_write_text(out / "table.md", "| a |\n")
        if fail:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(out / "fig.png"))
        return [out / "table.md"]

    module.run = run
    return module


@pytest.mark.parametrize("second_fails", [False, True])
def test_reproduce_writes_all_experiments_or_none(inputs, capsys, monkeypatch, second_fails):
    monkeypatch.setitem(sys.modules, "fake_ok", _fake_experiment(False))
    monkeypatch.setitem(sys.modules, "fake_second", _fake_experiment(second_fails))
    monkeypatch.setattr(
        "usvplan.cli.reproduce.EXPERIMENTS", {"global": "fake_ok", "dynamic": "fake_second"}
    )
    folder = inputs / f"repro{second_fails}"
    folder.mkdir(exist_ok=True)
    out = folder / "results"
    status, stdout, err = run_in_process(
        ["reproduce", "all", "--out", out], capsys, folder, ["results"], kind="output sets"
    )
    if second_fails:
        assert status == 2
        assert err == f"usvplan: error: {out / 'dynamic' / 'fig.png'}: No space left on device\n"
        assert not out.exists()
    else:
        assert status == 0
        assert stdout.split() == [
            str(out / "global" / "table.md"),
            str(out / "dynamic" / "table.md"),
        ]
        assert sorted(str(p.relative_to(out)) for p in out.rglob("*.md")) == [
            "dynamic/table.md",
            "global/table.md",
        ]


def test_a_full_disk_names_the_target_not_the_temporary(inputs, capsys, monkeypatch):
    """ENOSPC from the write's fsync names OUT (the temporary file is hidden and removed)."""

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    folder = inputs / "enospc"
    folder.mkdir(exist_ok=True)
    monkeypatch.setattr(os, "fsync", full)
    status, _, err = run_in_process(
        ["convert", inputs / "ok.txt", folder / "o.map"], capsys, folder, kind="output sets"
    )
    assert status == 2 and err == f"usvplan: error: {folder / 'o.map'}: No space left on device\n"


def _small_files() -> None:
    import resource

    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))


def test_a_real_write_error_names_the_target(inputs, tmp_path):
    """A process whose files may not exceed 4 KiB: the failed write names OUT, leaves nothing."""
    import subprocess

    (tmp_path / "big.txt").write_text(("." * 200 + "\n") * 100)  # 20 KB of map
    before = snapshot(tmp_path)
    proc = subprocess.run(
        [sys.executable, "-m", "usvplan.cli.main", "convert", "big.txt", "out.txt"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        preexec_fn=_small_files,
        timeout=180,
        check=False,
    )
    assert proc.returncode == 2 and proc.stderr == "usvplan: error: out.txt: File too large\n"
    assert snapshot(tmp_path) == before
    CASES["output sets"] += 1


def test_stdout_on_a_full_device_is_one_line(inputs):
    """``usvplan info MAP > /dev/full``: the failed print is one line and status 2."""
    with open("/dev/full", "w") as full:
        import subprocess

        proc = subprocess.run(
            [sys.executable, "-m", "usvplan.cli.main", "info", str(inputs / "ok.txt"), "--json"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=180,
            check=False,
        )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "No space left on device" in proc.stderr and "Traceback" not in proc.stderr
    CASES["output sets"] += 1


def test_the_subprocess_harness_sees_refusals(inputs):
    """The same promises through a real process (memory limit, hang guard)."""
    folder = _folder(inputs, "proc")
    run_subprocess(["convert", "in.txt", "./sub/../in.txt"], folder, kind="output is the input")


@pytest.mark.parametrize("out", ["m.yaml", "./m.pgm", "sub/../m.yaml"])
def test_converting_a_ros_map_never_overwrites_its_image(inputs, capsys, out):
    """``convert ros.yaml m.yaml`` would write m.pgm, the image ros.yaml reads: refused."""
    folder = inputs / "rosimage"
    folder.mkdir(exist_ok=True)
    (folder / "sub").mkdir(exist_ok=True)
    (folder / "m.pgm").write_bytes((inputs / "m.pgm").read_bytes())
    (folder / "ros.yaml").write_bytes((inputs / "ros.yaml").read_bytes())
    argv = ["convert", folder / "ros.yaml", folder / out]
    status, _, err = run_in_process(argv, capsys, folder, kind="output is the input")
    assert status == 2 and "m.pgm: is an input of this command" in err, err
