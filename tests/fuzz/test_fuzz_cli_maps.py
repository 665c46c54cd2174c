"""Hostile map files and map options through ``info``, ``convert``, ``plan`` and ``bench``.

Each example is one command line run in process (``usvplan.cli.main.main``) with
every promise of :mod:`_promises` checked: exit 0/1/2, one stderr line on 2, no
traceback, inputs unchanged, nothing left behind.
"""

from __future__ import annotations

from pathlib import Path

from _promises import run_in_process
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import number_text, yaml_values

FUZZ = settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

ROS_KEYS = ("resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode", "image")


def _case_folder(inputs: Path, name: str) -> Path:
    folder = inputs / name
    folder.mkdir(exist_ok=True)
    return folder


@FUZZ
@given(key=st.sampled_from(ROS_KEYS), value=yaml_values(), origin_slot=st.integers(0, 2))
def test_ros_yaml_with_hostile_values(inputs, capsys, key, value, origin_slot):
    """A 400-digit resolution, origin inf/nan, any type in any key: one line or a map."""
    folder = _case_folder(inputs, "ros")
    (folder / "m.pgm").write_bytes((inputs / "m.pgm").read_bytes())
    entries = {"image": "m.pgm", "resolution": "0.1", "origin": "[0, 0, 0]"}
    if key == "origin" and origin_slot < 2:  # one element of the list
        items = ["0", "0", "0"]
        items[origin_slot] = value
        entries["origin"] = "[" + ", ".join(items) + "]"
    else:
        entries[key] = value
    (folder / "h.yaml").write_text("".join(f"{k}: {v}\n" for k, v in entries.items()))
    run_in_process(["info", folder / "h.yaml"], capsys, folder, kind="ros yaml values")


@FUZZ
@given(
    height=number_text(),
    width=number_text(),
    rows=st.lists(st.text(alphabet=".@TWS#x", max_size=6), max_size=4),
)
def test_movingai_header_sizes(inputs, capsys, height, width, rows):
    """Huge, negative or non-numeric sizes are refused from the header, before allocation."""
    folder = _case_folder(inputs, "movingai")
    body = "\n".join(rows)
    text = f"type octile\nheight {height}\nwidth {width}\nmap\n{body}\n"
    (folder / "h.map").write_text(text, encoding="utf-8", errors="surrogateescape")
    run_in_process(["info", folder / "h.map"], capsys, folder, kind="movingai header")


@FUZZ
@given(
    width=st.one_of(st.integers(0, 10**12), st.sampled_from([0, 1, 2**31, 2**32 + 1])),
    height=st.one_of(st.integers(0, 10**12), st.sampled_from([0, 1, 2**31])),
    maxval=st.sampled_from([1, 255, 256, 65535, 65536, 0]),
    data=st.binary(max_size=64),
    magic=st.sampled_from([b"P5", b"P2", b"P4", b"P6"]),
)
def test_pgm_header_sizes(inputs, capsys, width, height, maxval, data, magic):
    """A PGM header claiming 10^12 pixels is refused before any pixel array exists."""
    folder = _case_folder(inputs, "pgm")
    header = magic + f"\n{width} {height}\n{maxval}\n".encode()
    (folder / "h.pgm").write_bytes(header + data)
    run_in_process(["info", folder / "h.pgm"], capsys, folder, kind="image header")


@FUZZ
@given(
    shape=st.lists(st.integers(0, 10**10), min_size=0, max_size=3),
    descr=st.sampled_from(["|b1", "<f8", "<i8", "|O", "<U3", "<c16", "|V8", "nonsense"]),
    fortran=st.booleans(),
    data=st.binary(max_size=64),
)
def test_npy_header_shapes(inputs, capsys, shape, descr, fortran, data):
    """A ``.npy`` header declaring 10^20 elements is refused from the header, unread."""
    folder = _case_folder(inputs, "npy")
    dims = "".join(f"{d}, " for d in shape) if len(shape) == 1 else ", ".join(map(str, shape))
    header = f"{{'descr': '{descr}', 'fortran_order': {fortran}, 'shape': ({dims}), }}"
    header += " " * (-(len(header) + 11) % 64) + "\n"
    raw = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode() + data
    (folder / "h.npy").write_bytes(raw)
    run_in_process(["info", folder / "h.npy"], capsys, folder, kind="npy header")


OPTION_VALUES = st.one_of(number_text(), st.tuples(number_text(), number_text()).map(",".join))


@FUZZ
@given(
    option=st.sampled_from(["--resolution", "--origin", "--threshold"]),
    value=OPTION_VALUES,
    source=st.sampled_from(["ok.txt", "m.pgm", "ros.yaml", "ok.map"]),
    command=st.sampled_from(["info", "convert"]),
)
def test_load_options(inputs, capsys, option, value, source, command):
    """``--resolution 1e400``, ``--origin nan,0``, ``--threshold 1e1``: refused in one line."""
    argv = [command, inputs / source]
    outputs = []
    if command == "convert":
        argv.append(inputs / "converted.yaml")
        outputs = ["converted.yaml", "converted.pgm"]
    run_in_process([*argv, f"{option}={value}"], capsys, inputs, outputs, kind="map load options")
    for name in outputs:  # clean up a successful conversion for the next example
        (inputs / name).unlink(missing_ok=True)


PLAN_OPTIONS = st.sampled_from(
    ["--max-seconds", "--max-expansions", "--weight", "--seed", "--start", "--goal", "--param"]
)


@FUZZ
@given(
    option=PLAN_OPTIONS,
    value=OPTION_VALUES,
    planner=st.sampled_from(["astar", "weighted_astar", "theta_star", "rrt", "jps", "hybrid"]),
    key=st.sampled_from(["step_size", "max_iterations", "goal_bias", "weight", "margin", "x"]),
)
def test_plan_numbers(inputs, capsys, option, value, planner, key):
    """``--max-seconds inf/nan/1e400``, huge cells, hostile ``--param`` values."""
    argv = ["plan", inputs / "ok.map", "--start", "0,0", "--goal", "1,1", "--planner", planner]
    argv += [option, f"{key}={value}" if option == "--param" else value]
    run_in_process(argv, capsys, inputs, kind="plan numbers")


@FUZZ
@given(
    fields=st.lists(number_text(), min_size=1, max_size=10),
    limit=st.one_of(st.none(), number_text()),
)
def test_bench_scenario_lines(inputs, capsys, fields, limit):
    """A ``.scen`` line of hostile fields (and ``--limit``): a result or one line."""
    folder = _case_folder(inputs, "bench")
    (folder / "h.scen").write_text("version 1\n" + "\t".join(fields) + "\n")
    argv = ["bench", inputs / "ok.map", "--scen", folder / "h.scen"]
    if limit is not None:
        argv += [f"--limit={limit}"]
    run_in_process(argv, capsys, folder, kind="bench scen")
