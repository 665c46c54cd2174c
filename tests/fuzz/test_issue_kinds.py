"""Every kind of break listed in issue 9, as a case through a real process.

Each runs ``python -m usvplan.cli.main`` with a memory limit (``RLIMIT_AS``) and a
hang guard (:data:`_promises.HANG_GUARD_S`) and checks the promises of
:mod:`_promises`. Output-set and full-disk kinds are in ``test_fuzz_cli_outputs.py``
(they need a stubbed failure or a file-size limit). Kinds whose fix is on another
branch are marked so; the lead removes the marks when the branches are merged.

The processes run side by side (:data:`WORKERS` at a time, started by a module
fixture) and each test checks its own; the hang guard here is
:data:`HANG_GUARD_S`: every kind is a refusal before work, or a run of the tiny
good scenario, so anything longer is a hang or unbounded work.
"""

from __future__ import annotations

import concurrent.futures
from pathlib import Path

import pytest
from _inputs import GOOD_CSV, GOOD_SCENARIO, make_inputs
from _promises import check_launch, launch

HUGE = "1" + "0" * 400
WORKERS = 4
HANG_GUARD_S = 20.0


def _scenario(**changes: str) -> str:
    text = GOOD_SCENARIO
    for key, value in changes.items():
        text += f"{key}: {value}\n"
    return text


# (id, files to write {name: text}, argv, outputs allowed on success, needle): needle is the
# key a refusal (status 2) must name; "" = valid input that must be accepted (0 or 1);
# None = any status that keeps the promises
KINDS = [
    ("ROS resolution of 400 digits",
     {"r.yaml": f"image: m.pgm\nresolution: {HUGE}\norigin: [0, 0, 0]\n"},
     ["info", "r.yaml"], (), "resolution"),
    ("ROS origin inf", {"r.yaml": "image: m.pgm\nresolution: 0.1\norigin: [.inf, 0, 0]\n"},
     ["info", "r.yaml"], (), "origin"),
    ("ROS origin nan", {"r.yaml": "image: m.pgm\nresolution: 0.1\norigin: [0, .nan, 0]\n"},
     ["info", "r.yaml"], (), "origin"),
    ("PGM of 10^10 pixels", {"h.pgm": "P5\n100000 100000\n255\n"}, ["info", "h.pgm"], (),
     "MAX_CELLS"),
    ("Moving AI of 10^16 cells", {"h.map": "type octile\nheight 100000000\nwidth 100000000\nmap\n"},
     ["info", "h.map"], (), "MAX_CELLS"),
    ("plan --max-seconds inf", {}, ["plan", "ok.map", "--start", "0,0", "--goal", "1,1",
                                    "--max-seconds", "inf"], (), "--max-seconds"),
    ("plan --max-seconds nan", {}, ["plan", "ok.map", "--start", "0,0", "--goal", "1,1",
                                    "--max-seconds", "nan"], (), "--max-seconds"),
    ("plan --max-seconds 1e400", {}, ["plan", "ok.map", "--start", "0,0", "--goal", "1,1",
                                      "--max-seconds", "1e400"], (), "--max-seconds"),
    ("montecarlo --max-discs 100000000", {}, ["montecarlo", "water.txt", "--out", "mc",
                                              "--max-discs", "100000000"], (), "1000"),
    ("montecarlo --runs 10^30", {}, ["montecarlo", "water.txt", "--out", "mc", "--runs",
                                     "1" + "0" * 30], (), "100000"),
    ("AIS CSV with two LAT columns", {"a.csv": GOOD_CSV.replace("COG\n", "COG,LAT\n", 1)
                                      .replace("90.0\n", "90.0,41.0\n")},
     ["traffic", "a.csv", "--origin", "40,-74", "--out", "o.yaml"], (), "'LAT' given more"),
    ("AIS hull length inf", {"a.csv": GOOD_CSV.replace("COG\n", "COG,Length\n", 1)
                             .replace("90.0\n", "90.0,inf\n")},
     ["traffic", "a.csv", "--origin", "40,-74", "--out", "o.yaml"], (), "Length"),
    ("traffic --out its own input", {}, ["traffic", "ok.csv", "--origin", "40,-74", "--out",
                                         "ok.csv"], (), "is an input"),
    ("convert a.txt onto a.txt via sub/../", {}, ["convert", "ok.txt", "nosuch/../ok.txt"], (),
     "is an input"),
    ("convert onto /dev/full", {}, ["convert", "ok.txt", "/dev/full", "--to", "text"], (),
     "character device"),
    ("convert onto /dev/null", {}, ["convert", "ok.txt", "/dev/null", "--to", "text"], (),
     "character device"),
    ("info /dev/zero", {}, ["info", "/dev/zero", "--format", "text"], (), "character device"),
    ("simulate /dev/zero", {}, ["simulate", "/dev/zero", "--out", "run"], (), "character device"),
    pytest.param("scenario obstacle radius of 400 digits",
                 {"s.yaml": _scenario(obstacles=f"[{{radius: {HUGE}, velocity: [0, 0], "
                                                "start: [3, 0.5]}]")},
                 ["simulate", "s.yaml", "--out", "run"], (), "radius"),
    pytest.param("scenario start_time of 400 digits",
                 {"s.yaml": _scenario(obstacles="[{radius: 0.2, velocity: [0, 0], "
                                                f"start: [3, 0.5], start_time: {HUGE}}}]")},
                 ["simulate", "s.yaml", "--out", "run"], (), "start_time"),
    pytest.param("dwa dt 1e-6", {"s.yaml": _scenario(dwa="{dt: 1.0e-6}")},
                 ["simulate", "s.yaml", "--out", "run"], (), "dt"),
    pytest.param("dwa predict_time 1e6", {"s.yaml": _scenario(dwa="{predict_time: 1.0e+6}")},
                 ["simulate", "s.yaml", "--out", "run"], (), "predict_time"),
    pytest.param("start heading 1e300 degrees",
                 {"s.yaml": GOOD_SCENARIO.replace("[0.5, 1.5, 0]", "[0.5, 1.5, 1.0e+300]")},
                 ["simulate", "s.yaml", "--out", "run"], ("run",), None),
    pytest.param("100 000 obstacles (the issue's 800 000 take PyYAML 30 s to parse)",
                 {"s.yaml": _scenario(obstacles="[" + ", ".join(["*o"] * 100_000) + "]")
                  .replace("time_limit: 20\n",
                           "time_limit: 20\nx-o: &o {radius: 0.1, velocity: [0, 0], "
                           "start: [3, 0.5]}\n")},
                 ["simulate", "s.yaml", "--out", "run"], (), "obstacles"),
    pytest.param("current [.inf, 0]", {"s.yaml": _scenario(current="[.inf, 0]")},
                 ["simulate", "s.yaml", "--out", "run"], (), "current"),
    pytest.param("goal_tolerance .inf",
                 {"s.yaml": GOOD_SCENARIO + "goal_tolerance: .inf\n"},
                 ["simulate", "s.yaml", "--out", "run"], (), "goal_tolerance"),
    pytest.param("sensing_noise .inf", {"s.yaml": _scenario(sensing_noise=".inf")},
                 ["simulate", "s.yaml", "--out", "run"], (), "sensing_noise"),
    pytest.param("one-sample trajectory",
                 {"s.yaml": _scenario(obstacles="[{radius: 0.2, trajectory: [[0, 3, 0.5]]}]")},
                 ["simulate", "s.yaml", "--out", "run"], ("run",), ""),
    pytest.param("--param step_cells=1e1",
                 {}, ["plan", "ok.map", "--start", "0,0", "--goal", "1,1", "--planner", "rrt",
                      "--param", "step_cells=1e1"], (), ""),
    pytest.param("coast box wider than 180 degrees", {},
                 ["coast", "--south", "0", "--west", "-170", "--north", "1", "--east", "170",
                  "--resolution", "100000", "c.map"], (), "180"),
]  # fmt: skip


def _as_param(kind):
    """A KINDS entry (a plain tuple, or a pytest.param with marks) with its first value as id."""
    if hasattr(kind, "marks"):
        return pytest.param(*kind.values[1:], id=kind.values[0], marks=kind.marks)
    return pytest.param(*kind[1:], id=kind[0])


PARAMS = [_as_param(k) for k in KINDS]


def _launch_one(root: Path, param) -> tuple:
    files, argv, _, _ = param.values
    folder = make_inputs(root / param.id.replace("/", "_").replace(" ", "_"))
    (folder / "water.txt").write_text(("." * 12 + "\n") * 12)
    for name, text in files.items():
        (folder / name).write_text(text)
    return launch(argv, folder, timeout=HANG_GUARD_S)


@pytest.fixture(scope="module")
def launched(tmp_path_factory) -> dict[str, tuple]:
    """Every kind's process, run :data:`WORKERS` at a time; by case id."""
    root = tmp_path_factory.mktemp("kinds")
    with concurrent.futures.ThreadPoolExecutor(WORKERS) as pool:
        futures = {p.id: pool.submit(_launch_one, root, p) for p in PARAMS}
        return {key: future.result() for key, future in futures.items()}


@pytest.mark.parametrize(("files", "argv", "outputs", "needle"), PARAMS)
def test_issue_kind(request, launched, files, argv, outputs, needle):
    """The process exits 0/1/2 with one line on 2 (naming ``needle``), within the limits."""
    case = request.node.callspec.id
    proc = check_launch(launched[case], outputs, kind="issue kinds (subprocess)")
    if needle == "":  # valid input that was refused before: must be accepted now
        assert proc.returncode in (0, 1), proc.stderr
    elif needle is not None:  # a refusal, and the key it names
        assert proc.returncode == 2 and needle in proc.stderr, proc.stderr
    for device in ("/dev/full", "/dev/null"):
        assert not Path(device).is_file(), f"{device} was replaced by a regular file"
