"""Hostile command lines for every sub-command, each through a real process.

The in-process cases cannot limit memory or catch a hang; these can. Each of
:data:`SWEEP` runs in ``python -m usvplan.cli.main`` under ``RLIMIT_AS`` with a
hang guard, :data:`WORKERS` side by side; each test checks one of them. The
inputs are drawn once from a fixed seed: random bytes under each map suffix and
hostile numbers for each numeric option.
"""

from __future__ import annotations

import concurrent.futures
import random
from pathlib import Path

import pytest
from _inputs import make_inputs
from _promises import check_launch, launch
from strategies import SPECIAL_TEXT

WORKERS = 4
HANG_GUARD_S = 60.0
SUFFIXES = (".map", ".yaml", ".txt", ".png", ".pgm", ".npy", ".csv", ".scen")
NUMBERS = ("1e400", "nan", "-inf", "1" + "0" * 400, "-1", "0", "abc")


def _sweep() -> list[tuple[str, list[str]]]:
    rng = random.Random(9)
    cases = [(f"info garbage{s}", ["info", f"garbage{s}"]) for s in SUFFIXES[:6]]
    cases += [(f"convert garbage{s}", ["convert", f"garbage{s}", "out.map"]) for s in SUFFIXES[:6]]
    cases += [("traffic garbage.csv", ["traffic", "garbage.csv", "--origin", "40,-74",
                                        "--out", "o.yaml"])]  # fmt: skip
    cases += [("bench garbage.scen", ["bench", "ok.map", "--scen", "garbage.scen"])]
    cases += [("simulate garbage.yaml", ["simulate", "garbage.yaml", "--out", "run"])]
    cases += [("montecarlo garbage.map", ["montecarlo", "garbage.map", "--out", "mc"])]
    options = [
        ("info --resolution", ["info", "ok.txt", "--resolution"]),
        ("info --origin", ["info", "ok.txt", "--origin"]),
        ("plan --max-seconds", ["plan", "ok.map", "--start", "0,0", "--goal", "1,1",
                                "--max-seconds"]),
        ("plan --max-expansions", ["plan", "ok.map", "--start", "0,0", "--goal", "1,1",
                                   "--max-expansions"]),
        ("plan --start", ["plan", "ok.map", "--goal", "1,1", "--start"]),
        ("bench --limit", ["bench", "ok.map", "--scen", "ok.scen", "--limit"]),
        ("coast --resolution", ["coast", "--south", "0", "--west", "0", "--north", "0.01",
                                "--east", "0.01", "c.map", "--resolution"]),
        ("coast --north", ["coast", "--south", "0", "--west", "0", "--east", "0.01",
                           "--resolution", "100", "c.map", "--north"]),
        ("traffic --margin", ["traffic", "ok.csv", "--origin", "40,-74", "--out", "o.yaml",
                              "--margin"]),
        ("traffic --origin", ["traffic", "ok.csv", "--out", "o.yaml", "--origin"]),
        ("simulate --seed", ["simulate", "good.yaml", "--out", "run", "--seed"]),
        ("montecarlo --runs", ["montecarlo", "water.txt", "--out", "mc", "--runs"]),
        ("montecarlo --max-discs", ["montecarlo", "water.txt", "--out", "mc", "--max-discs"]),
        ("montecarlo --disc-speed", ["montecarlo", "water.txt", "--out", "mc", "--disc-speed"]),
    ]  # fmt: skip
    for name, argv in options:
        usable = [v for v in NUMBERS + SPECIAL_TEXT if "\x00" not in v]  # exec refuses NUL
        for value in rng.sample(usable, 1):
            pair = name.endswith(("--origin", "--start", "--disc-speed"))
            text = f"{value},{value}" if pair else value
            cases.append((f"{name} {text[:12]!r}", [*argv[:-1], f"{argv[-1]}={text}"]))
    return cases


SWEEP = _sweep()


def _launch_one(root: Path, index: int, argv: list[str]) -> tuple:
    folder = make_inputs(root / f"case{index}")
    (folder / "water.txt").write_text(("." * 12 + "\n") * 12)
    rng = random.Random(index)
    for suffix in SUFFIXES:
        (folder / f"garbage{suffix}").write_bytes(bytes(rng.randrange(256) for _ in range(300)))
    return launch(argv, folder, timeout=HANG_GUARD_S)


@pytest.fixture(scope="module")
def launched(tmp_path_factory) -> list[tuple]:
    root = tmp_path_factory.mktemp("sweep")
    with concurrent.futures.ThreadPoolExecutor(WORKERS) as pool:
        futures = [pool.submit(_launch_one, root, i, argv) for i, (_, argv) in enumerate(SWEEP)]
        return [future.result() for future in futures]


@pytest.mark.parametrize("index", range(len(SWEEP)), ids=[name for name, _ in SWEEP])
def test_hostile_command_line_in_a_process(launched, index):
    outputs = ("out.map", "o.yaml", "run", "mc", "c.map", "c.geo.json")
    check_launch(launched[index], outputs, kind="subprocess sweep")
