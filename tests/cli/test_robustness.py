"""Every sub-command against malformed input: one line on stderr, exit 2, no output left.

Each case runs ``usvplan.cli.main.main`` in process (an uncaught exception fails the
test, which is what a traceback would be) and checks that stderr is exactly one
``usvplan...: error: ...`` line, the status is 2 and the named output file (and no
temporary file) exists afterwards. One case runs the real console script to check
the same at the process level.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from usvplan.cli.main import main

GOOD_SCENARIO = """\
map: {rows: ["......", "......", "......"]}
start: [0.5, 1.5, 0]
goal: [5.5, 1.5]
time_limit: 20
"""

GOOD_CSV = "MMSI,BaseDateTime,LAT,LON,SOG,COG\n1,2022-01-03T00:00:00,40.0,-74.0,5.0,90.0\n"


@pytest.fixture
def d(tmp_path: Path) -> Path:
    """A folder of good and malformed inputs (names used by CASES)."""
    rng = np.random.default_rng(7)
    (tmp_path / "ok.txt").write_text("..#\n...\n")
    (tmp_path / "water.txt").write_text(("." * 12 + "\n") * 12)
    (tmp_path / "ok.map").write_text("type octile\nheight 2\nwidth 3\nmap\n..@\n...\n")
    (tmp_path / "ok.scen").write_text("version 1\n0\tok.map\t3\t2\t0\t1\t1\t0\t1.41421356\n")
    (tmp_path / "ok.csv").write_text(GOOD_CSV)
    (tmp_path / "good.yaml").write_text(GOOD_SCENARIO)
    (tmp_path / "regular").write_text("a regular file, not a folder\n")
    (tmp_path / "folder.map").mkdir()
    (tmp_path / "folder.yaml").mkdir()
    (tmp_path / "folder.csv").mkdir()
    for suffix in (".map", ".yaml", ".txt", ".png", ".pgm", ".npy", ".scen", ".csv"):
        (tmp_path / f"empty{suffix}").write_bytes(b"")
        (tmp_path / f"garbage{suffix}").write_bytes(rng.integers(0, 256, 512, np.uint8).tobytes())
    img = np.zeros((30, 30), np.uint8)
    Image.fromarray(img).save(tmp_path / "full.pgm")
    Image.fromarray(img).save(tmp_path / "full.png")
    (tmp_path / "cut.pgm").write_bytes((tmp_path / "full.pgm").read_bytes()[:200])
    (tmp_path / "cut.png").write_bytes((tmp_path / "full.png").read_bytes()[:60])
    ros = "image: {img}\nresolution: {res}\norigin: {org}\n"
    for name, img_name, res, org in (
        ("ros_cut", "cut.pgm", "0.1", "[0, 0, 0]"),
        ("ros_nan", "full.pgm", ".nan", "[0, 0, 0]"),
        ("ros_neg", "full.pgm", "-0.5", "[0, 0, 0]"),
        ("ros_str", "full.pgm", "fine", "[0, 0, 0]"),
        ("ros_origin", "full.pgm", "0.1", "5"),
        ("ros_huge", "full.pgm", "1e308", "[1e308, 0, 0]"),
        ("ros_noimage", "missing.pgm", "0.1", "[0, 0, 0]"),
        ("ros_dirimage", "folder.map", "0.1", "[0, 0, 0]"),
    ):
        (tmp_path / f"{name}.yaml").write_text(ros.format(img=img_name, res=res, org=org))
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    (tmp_path / "cut.map").write_text("type octile\nheight 3\nwidth 3\nmap\n...\n..")
    (tmp_path / "wide.map").write_text("type octile\nheight 1\nwidth 3\nmap\n....\n")
    np.save(tmp_path / "cube.npy", np.zeros((2, 2, 2)))
    np.save(tmp_path / "nan.npy", np.full((2, 2), np.nan))
    (tmp_path / "cut.npy").write_bytes((tmp_path / "nan.npy").read_bytes()[:-8])
    (tmp_path / "nan.csv").write_text(GOOD_CSV.replace("40.0", "nan"))
    (tmp_path / "cols.csv").write_text("MMSI,LAT\n1,2\n")
    for name, text in (
        ("sc_unknown", GOOD_SCENARIO + "colour: red\n"),
        ("sc_nan", GOOD_SCENARIO.replace("[0.5, 1.5, 0]", "[.nan, 1.5, 0]")),
        ("sc_negative", GOOD_SCENARIO.replace("time_limit: 20", "time_limit: -5")),
        ("sc_type", GOOD_SCENARIO.replace("time_limit: 20", "time_limit: soon")),
        ("sc_nomap", "start: [0, 0, 0]\ngoal: [1, 1]\n"),
        ("sc_badmap", GOOD_SCENARIO.replace('"......"]', '"..x..."]')),
        ("sc_mapfile", GOOD_SCENARIO.replace('{rows: ["......", "......", "......"]}', "nope.map")),
    ):
        (tmp_path / f"{name}.yaml").write_text(text)
    return tmp_path


MAP_INPUTS = [
    "missing.map",
    "folder.map",
    "folder.yaml",
    *(f"empty{s}" for s in (".map", ".yaml", ".txt", ".png", ".pgm", ".npy")),
    *(f"garbage{s}" for s in (".map", ".yaml", ".txt", ".png", ".pgm", ".npy")),
    "cut.pgm",
    "cut.png",
    "cut.map",
    "wide.map",
    "cut.npy",
    "cube.npy",
    "nan.npy",
    "list.yaml",
    "ros_cut.yaml",
    "ros_nan.yaml",
    "ros_neg.yaml",
    "ros_str.yaml",
    "ros_origin.yaml",
    "ros_huge.yaml",
    "ros_noimage.yaml",
    "ros_dirimage.yaml",
    "regular",
]

COAST = ["coast", "--south", "0", "--west", "0", "--north", "0.01", "--east", "0.01"]
RES = ["--resolution", "100"]
TRAFFIC_OK = ["traffic", "{d}/ok.csv", "--origin", "40,-74", "--out", "{d}/o.yaml"]

# (arguments, output path that must not exist afterwards or None); "{d}" = the folder
CASES = [
    *((["info", f"{{d}}/{m}"], None) for m in MAP_INPUTS),
    *((["convert", f"{{d}}/{m}", "{d}/out.map"], "out.map") for m in MAP_INPUTS),
    *((["plan", f"{{d}}/{m}", "--start", "0,0", "--goal", "1,0"], None) for m in MAP_INPUTS),
    (["info", "{d}/ok.txt", "--resolution", "nan"], None),
    (["info", "{d}/ok.txt", "--resolution", "-1"], None),
    (["info", "{d}/ok.txt", "--resolution", "inf"], None),
    (["info", "{d}/ok.txt", "--resolution", "abc"], None),
    (["info", "{d}/ok.txt", "--origin", "nan,0"], None),
    (["info", "{d}/ok.txt", "--origin", "1,2,3"], None),
    (["info", "{d}/ok.txt", "--threshold", "0.5"], None),
    (["info", "{d}/full.png", "--threshold", "2"], None),
    (["info", "{d}/full.png", "--threshold", "nan"], None),
    (["info", "{d}/ok.txt", "--format", "nope"], None),
    (["info", "{d}/ok.txt", "--format", "ros"], None),
    (["info", "{d}/ok.txt", "--unknown", "maybe"], None),
    (["info"], None),
    (["info", "{d}/ok.txt", "--colour"], None),
    (["convert", "{d}/ok.txt", "{d}/regular/out.map"], "regular/out.map"),
    (["convert", "{d}/ok.txt", "{d}/regular/out.yaml"], "regular/out.yaml"),
    (["convert", "{d}/ok.txt", "{d}/folder.map"], None),
    (["convert", "{d}/ok.txt", "{d}/out.bin"], "out.bin"),
    (["convert", "{d}/ok.txt", "{d}/out.jpg"], "out.jpg"),
    (["convert", "{d}/ok.txt", "{d}/out.map", "--to", "nope"], "out.map"),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "9,9"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "2,1"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "a,b"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--planner", "nope"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--param", "nope=1"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--max-seconds", "nan"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--max-expansions", "-5"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--max-expansions", "9" * 30], None),
    (
        ["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--plot", "{d}/regular/p.png"],
        "regular/p.png",
    ),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--plot", "{d}/folder.map"], None),
    *((["bench", f"{{d}}/{m}", "--scen", "{d}/ok.scen"], None) for m in MAP_INPUTS[:12]),
    *(
        (["bench", "{d}/ok.map", "--scen", f"{{d}}/{s}"], None)
        for s in ("missing.scen", "folder.map", "empty.scen", "garbage.scen", "ok.map")
    ),
    (["bench", "{d}/ok.map", "--scen", "{d}/ok.scen", "--limit", "0"], None),
    ([*COAST, "--resolution", "-1", "{d}/c.map"], "c.map"),
    ([*COAST, "--resolution", "nan", "{d}/c.map"], "c.map"),
    ([*COAST, "--resolution", "100", "{d}/c.bin"], "c.bin"),
    ([*COAST, "--resolution", "100", "{d}/folder.map"], "folder.geo.json"),
    (
        ["coast", "--south", "5", "--west", "0", "--north", "1", "--east", "1", *RES, "{d}/c.map"],
        "c.map",
    ),
    *(
        (["traffic", f"{{d}}/{f}", "--origin", "40,-74", "--out", "{d}/o.yaml"], "o.yaml")
        for f in ("missing.csv", "folder.csv", "empty.csv", "garbage.csv", "nan.csv", "cols.csv")
    ),
    (["traffic", "{d}/ok.csv", "--origin", "nan,-74", "--out", "{d}/o.yaml"], "o.yaml"),
    (["traffic", "{d}/ok.csv", "--origin", "95,0", "--out", "{d}/o.yaml"], "o.yaml"),
    (["traffic", "{d}/ok.csv", "--origin", "40", "--out", "{d}/o.yaml"], "o.yaml"),
    (["traffic", "{d}/ok.csv", "--origin", "40,-74", "--out", "{d}/regular/o.yaml"], None),
    (["traffic", "{d}/ok.csv", "--origin", "40,-74", "--out", "{d}/folder.yaml"], None),
    ([*TRAFFIC_OK, "--min-speed", "nan"], "o.yaml"),
    ([*TRAFFIC_OK, "--margin", "-1"], "o.yaml"),
    ([*TRAFFIC_OK, "--start", "soon"], "o.yaml"),
    (["traffic", "{d}/ok.csv", "--origin", "40,-74", "--out", "{d}/ok.csv"], None),
    (["traffic", "{d}/ok.csv", "--origin", "40,-74", "--out", "{d}/x/../ok.csv"], "x"),
    (["convert", "{d}/ok.txt", "{d}/x/../ok.txt"], "x"),
    (["convert", "{d}/ok.txt", "/dev/null", "--to", "text"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--max-seconds", "inf"], None),
    (["plan", "{d}/ok.map", "--start", "0,0", "--goal", "1,0", "--max-seconds", "1e400"], None),
    (["montecarlo", "{d}/water.txt", "--out", "{d}/mc", "--max-discs", "100000000"], "mc"),
    (["montecarlo", "{d}/water.txt", "--out", "{d}/mc", "--base", "/dev/zero"], "mc"),
    (["simulate", "/dev/zero", "--out", "{d}/run"], "run"),
    (["info", "/dev/zero", "--format", "text"], None),
    *(
        (["simulate", f"{{d}}/{s}", "--out", "{d}/run"], "run")
        for s in (
            "missing.yaml",
            "folder.yaml",
            "empty.yaml",
            "garbage.yaml",
            "list.yaml",
            "ok.txt",
            "sc_unknown.yaml",
            "sc_nan.yaml",
            "sc_negative.yaml",
            "sc_type.yaml",
            "sc_nomap.yaml",
            "sc_badmap.yaml",
            "sc_mapfile.yaml",
        )
    ),
    (["simulate", "{d}/good.yaml", "--out", "{d}/run", "--seed", "-1"], "run"),
    (["simulate", "{d}/good.yaml", "--out", "{d}/regular/run"], None),
    *((["montecarlo", f"{{d}}/{m}", "--out", "{d}/mc"], "mc") for m in MAP_INPUTS),
    *(
        (["montecarlo", "{d}/ok.txt", "--out", "{d}/mc", "--base", f"{{d}}/{s}"], "mc")
        for s in ("missing.yaml", "folder.yaml", "empty.yaml", "garbage.yaml", "list.yaml")
    ),
    (["montecarlo", "{d}/ok.txt", "--out", "{d}/mc", "--base", "{d}/good.yaml"], "mc"),
    (["montecarlo", "{d}/ok.txt", "--out", "{d}/mc"], "mc"),  # no water keeps 36 m
    (["montecarlo", "{d}/water.txt", "--out", "{d}/regular/mc", "--preset", "small"], None),
    (["montecarlo", "{d}/ok.txt", "--out", "{d}/mc", "--runs", "-3"], "mc"),
    (["reproduce", "--out", "{d}/regular/results"], None),
    (["reproduce", "global", "--out", "{d}/ok.txt"], None),
    (["reproduce", "nothing", "--out", "{d}/results"], "results"),
    (["nonsense"], None),
]


def _id(case: tuple[list[str], str | None]) -> str:
    return " ".join(a.replace("{d}/", "") for a in case[0])[:70]


@pytest.mark.parametrize("case", CASES, ids=[_id(c) for c in CASES])
def test_malformed_input_gives_one_line_and_status_2(case, d, capsys):
    argv, output = case
    before = sorted(p.name for p in d.iterdir())
    try:
        status = main([a.replace("{d}", str(d)) for a in argv])
    except SystemExit as exc:  # argparse usage errors exit from inside parse_args
        status = exc.code
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert status == 2, (status, err)
    assert len(lines) == 1, err
    assert lines[0].startswith("usvplan") and ": error: " in lines[0], lines[0]
    assert "Traceback" not in err and out == ""
    if output is not None:
        assert not (d / output).exists(), f"partial output {output} left behind"
    after = sorted(p.name for p in d.iterdir())
    assert after == before, "files were created or removed"  # no temporaries, no outputs


def test_console_script_prints_no_traceback(d):
    """The real process: stderr is one line and the status is 2."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    for args in (["info", str(d / "garbage.png")], ["convert", str(d / "ok.txt"), str(d)]):
        proc = subprocess.run(
            [sys.executable, "-m", "usvplan.cli.main", *args],
            capture_output=True,
            text=True,
            env=env,
            check=False,
        )
        assert proc.returncode == 2 and proc.stdout == ""
        assert len(proc.stderr.splitlines()) == 1 and "Traceback" not in proc.stderr


def test_ros_map_leaves_no_image_when_its_yaml_cannot_be_written(d, capsys):
    (d / "target.yaml").mkdir()
    assert main(["convert", str(d / "ok.txt"), str(d / "target.yaml")]) == 2
    assert capsys.readouterr().err == f"usvplan: error: {d / 'target.yaml'}: Is a directory\n"
    assert not (d / "target.pgm").exists()


def test_outputs_get_ordinary_permissions(d, capsys):
    """Atomic writes must not leave mkstemp's private 0o600 on the user's files."""
    old = os.umask(0o022)
    try:
        assert main(["convert", str(d / "ok.txt"), str(d / "new.map")]) == 0
    finally:
        os.umask(old)
    assert (os.stat(d / "new.map").st_mode & 0o777) == 0o644
    os.chmod(d / "new.map", 0o640)  # replacing a file keeps its mode
    assert main(["convert", str(d / "ok.txt"), str(d / "new.map")]) == 0
    assert (os.stat(d / "new.map").st_mode & 0o777) == 0o640
    capsys.readouterr()


# Scenario files the simulator must refuse in one line, before running.
SIMULATE_CASES = [
    pytest.param("sc_inf.yaml", "run", "time_limit", id="simulate time_limit .inf"),
    pytest.param("deep.yaml", "run", "deep.yaml", id="simulate YAML nested 20000 deep"),
    pytest.param("garbage.yaml", "run", "garbage.yaml", id="simulate binary YAML names the file"),
    pytest.param("good.yaml", "regular", "Not a directory", id="simulate --out a regular file"),
]


@pytest.mark.parametrize(("scenario", "out", "named"), SIMULATE_CASES)
def test_simulate_refuses_in_one_line(d, capsys, scenario, out, named):
    (d / "sc_inf.yaml").write_text(GOOD_SCENARIO.replace("time_limit: 20", "time_limit: .inf"))
    (d / "deep.yaml").write_text("[" * 20000)
    assert main(["simulate", str(d / scenario), "--out", str(d / out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and named in err


@pytest.mark.parametrize(
    ("module", "extra"), [("pyogrio", "geo"), ("pyproj", "geo"), ("global_land_mask", "coast")]
)
def test_a_missing_optional_package_is_one_line_naming_the_extra(
    module, extra, capsys, monkeypatch
):
    """Without the [geo]/[coast] extras, a command that needs one says what to install."""
    from usvplan.cli import main as cli_main

    def run(args):
        raise ModuleNotFoundError(f"No module named {module!r}", name=module)

    monkeypatch.setattr(cli_main, "build_parser", _parser_running(run))
    assert cli_main.main(["anything"]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"usvplan: error: this command needs {module}, not installed: "
        f"pip install 'usvplan[{extra}]'\n"
    )


def test_a_missing_module_of_our_own_is_not_hidden(monkeypatch):
    from usvplan.cli import main as cli_main

    def run(args):
        raise ModuleNotFoundError("No module named 'usvplan.nowhere'", name="usvplan.nowhere")

    monkeypatch.setattr(cli_main, "build_parser", _parser_running(run))
    with pytest.raises(ModuleNotFoundError):
        cli_main.main(["anything"])


def _parser_running(func):
    import argparse

    def build(*_modules):
        parser = argparse.ArgumentParser()
        parser.add_argument("command")
        parser.set_defaults(func=func)
        return parser

    return build


def test_every_command_describes_itself_and_its_help_prints_as_written(capsys):
    """Each sub-command module gives HELP, a description (its docstring after the first
    line) and add_arguments; the description is printed whole; no '%%' in the printed
    help (argparse does not %-format a parser's description)."""
    import importlib

    from usvplan.cli.main import COMMANDS, build_parser, description

    for name in COMMANDS:
        module = importlib.import_module(name)
        assert module.HELP and description(module) and callable(module.add_arguments)
        command = name.rpartition(".")[2].replace("_", "-")
        with pytest.raises(SystemExit) as stop:
            build_parser((name,)).parse_args([command, "--help"])
        assert stop.value.code == 0
        text = capsys.readouterr().out
        assert f"usage: usvplan {command}" in text and "%%" not in text, command
        assert description(module) in text, command
