"""``usvplan plan`` and ``usvplan bench``: JSON keys, exit codes, one-line errors."""

from __future__ import annotations

import json

import pytest
from _cli import run

from usvplan.cli.main import main

# Moving AI map, rows top-down: the file's first row is y = 3 (SPEC section 1).
MAP = """type octile
height 4
width 5
map
.....
.@@@.
.....
@....
"""
# version line, then: bucket map width height sx sy gx gy optimal (file rows, y down)
SCEN = """version 1
0\tm.map\t5\t4\t0\t0\t4\t2\t6.00000000
0\tm.map\t5\t4\t1\t3\t3\t3\t2.00000000
"""


@pytest.fixture
def files(tmp_path):
    m = tmp_path / "m.map"
    m.write_text(MAP)
    s = tmp_path / "m.map.scen"
    s.write_text(SCEN)
    return m, s


def test_plan_json(files, capsys):
    m, _ = files
    code, out, err = run(capsys, "plan", m, "--start", "0,3", "--goal", "4,1", "--json")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert set(data) == {
        "status", "planner", "path", "cells", "length", "turning_points", "expansions",
        "planning_time_s",
    }  # fmt: skip
    assert data["status"] == "found" and data["planner"] == "astar"
    assert data["path"][0] == [0.5, 3.5] and data["path"][-1] == [4.5, 1.5]
    assert data["cells"][0] == [0, 3] and data["cells"][-1] == [4, 1]
    assert data["length"] == 6.0  # round the wall: the no-cut rule forbids (3,3)->(4,2)


def test_plan_human_summary_and_plot(files, capsys, tmp_path):
    m, _ = files
    png = tmp_path / "out" / "plan.png"
    code, out, _ = run(
        capsys, "plan", m, "--start", "0,3", "--goal", "4,1", "--planner", "theta_star",
        "--plot", png,
    )  # fmt: skip
    assert code == 0
    assert out.startswith("theta_star: found, length ")
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_plan_parameters_flow_and_are_checked(files, capsys):
    m, _ = files
    code, out, _ = run(
        capsys, "plan", m, "--start", "0,3", "--goal", "4,1", "--planner", "weighted_astar",
        "--weight", "2.5", "--corner", "cut", "--json",
    )  # fmt: skip
    assert code == 0 and json.loads(out)["planner"] == "weighted_astar"
    code, out, err = run(capsys, "plan", m, "--start", "0,3", "--goal", "4,1", "--weight", "2")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "weight" in err and "unknown parameter" in err
    code, _, err = run(
        capsys, "plan", m, "--start", "0,3", "--goal", "4,1", "--planner", "rrt",
        "--param", "step_cells=-1",
    )  # fmt: skip
    assert code == 2 and "step_cells" in err and err.count("\n") == 1


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--start", "0,0", "--goal", "4,1"], "start (0, 0) is an obstacle"),
        (["--start", "9,3", "--goal", "4,1"], "outside"),
        (["--start", "a,b", "--goal", "4,1"], "X,Y"),
        (["--start", "0,3", "--goal", "4,1", "--planner", "nope"], "unknown planner"),
        (["--start", "0,3", "--goal", "4,1", "--max-expansions", "0"], "max_expansions"),
    ],
)
def test_plan_bad_input_is_one_line_exit_2(files, capsys, args, needle):
    m, _ = files
    code, out, err = run(capsys, "plan", m, *args)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and needle in err


def test_plan_no_path_and_budget_exit_1(tmp_path, capsys):
    m = tmp_path / "wall.map"
    m.write_text("type octile\nheight 3\nwidth 3\nmap\n.@.\n.@.\n.@.\n")
    code, out, err = run(capsys, "plan", m, "--start", "0,0", "--goal", "2,0", "--json")
    assert code == 1 and json.loads(out)["status"] == "no_path" and "no path" in err
    assert json.loads(out)["length"] is None
    open_map = tmp_path / "open.txt"
    open_map.write_text("\n".join(["." * 30] * 30) + "\n")
    code, _, err = run(
        capsys, "plan", open_map, "--start", "0,0", "--goal", "29,29", "--max-expansions", "3"
    )
    assert code == 1 and "budget spent" in err


def test_bench_json_and_text(files, capsys):
    m, s = files
    code, out, _ = run(capsys, "bench", m, "--scen", s, "--planner", "jps", "--json")
    assert code == 0
    data = json.loads(out)
    rows = data["scenarios"]
    assert [r["index"] for r in rows] == [0, 1]
    assert {"index", "start", "goal", "optimal", "length", "time_s"} <= set(rows[0])
    assert rows[0]["start"] == [0, 3] and rows[0]["goal"] == [4, 1]  # converted to y up
    assert rows[0]["length"] == 6.0 and rows[1]["length"] == 2.0
    assert data["summary"]["count"] == 2 and data["summary"]["mismatches"] == 0
    code, out, _ = run(capsys, "bench", m, "--scen", s, "--limit", "1")
    lines = out.strip().splitlines()
    assert code == 0 and len(lines) == 2
    assert lines[0].split()[0] == "0" and "optimal 6.00000000" in lines[0]
    assert lines[-1].startswith("1 scenarios, 0 mismatches")


def test_bench_mismatch_exit_1(files, capsys):
    m, s = files
    s.write_text(SCEN.replace("6.00000000", "6.00001000"))
    code, out, _ = run(capsys, "bench", m, "--scen", s)
    assert code == 1 and "MISMATCH" in out and "1 mismatches" in out


@pytest.mark.parametrize(
    ("scen", "needle"),
    [
        # the map's size but a start on one of its rocks: a .scen of another map
        ("version 1\n0\tm.map\t5\t4\t1\t1\t4\t2\t5.0\n", "scenario 0: start (1, 2) is an obstacle"),
        ("version 1\n0\tm.map\t5\t9\t0\t0\t4\t2\t6.0\n", "height 9 differs"),
        ("version 1\n0\tm.map\t5\t4\t0\t0\n", "9 tab-separated fields"),
        ("version 1\n0\tm.map\t5\t4\t0\t0\t4\t2\tnan\n", "optimal_length"),
        ("0\tm.map\t5\t4\t0\t0\t4\t2\t6.0\n", "version"),
    ],
)
def test_bench_bad_scen_is_one_line_exit_2(files, capsys, scen, needle):
    m, s = files
    s.write_text(scen)
    code, out, err = run(capsys, "bench", m, "--scen", s)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and needle in err, err


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "missing.map", "--start", "0,3", "--goal", "4,1"],
        ["plan", "{m}", "--start", "1.5,3", "--goal", "4,1"],
        ["plan", "{m}", "--start", "0,3,1", "--goal", "4,1"],
        ["plan", "{m}", "--start", "", "--goal", "4,1"],
        ["plan", "{m}", "--start", "1" + "0" * 400 + ",1", "--goal", "4,1"],
        ["plan", "{m}", "--start", "0,3", "--goal", "-" + "9" * 30 + ",1"],
        ["plan", "{m}", "--start", "0,3", "--goal", "4,1", "--max-seconds", "nan"],
        ["plan", "{m}", "--start", "0,3", "--goal", "4,1", "--weight", "x"],
        ["plan", "{m}", "--start", "0,3", "--goal", "4,1", "--param", "nokey"],
        ["plan", "{s}", "--start", "0,3", "--goal", "4,1"],
        ["bench", "{m}", "--scen", "missing.scen"],
        ["bench", "{m}", "--scen", "{s}", "--limit", "0"],
        ["bench", "{s}", "--scen", "{s}"],
    ],
)
def test_garbage_is_one_line_exit_2(files, capsys, argv):
    m, s = files
    code, out, err = run(capsys, *(a.format(m=m, s=s) for a in argv))
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert "Traceback" not in err


def test_plot_must_be_a_png_and_is_refused_before_planning(tmp_path, capsys):

    grid_file = tmp_path / "m.txt"
    grid_file.write_text("...\n...\n")
    out = tmp_path / "fig.bin"
    assert (
        main(["plan", str(grid_file), "--start", "0,0", "--goal", "2,1", "--plot", str(out)]) == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and ".png" in err
    assert not out.exists()
