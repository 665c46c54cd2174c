"""Fuzz suite fixtures: a folder of good inputs, and the count of cases in the summary."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _promises import CASES, MIN_CASES, case_count_shortfall
from PIL import Image

GOOD_SCENARIO = """\
map: {rows: ["......", "......", "......"]}
start: [0.5, 1.5, 0]
goal: [5.5, 1.5]
time_limit: 20
"""

GOOD_CSV = "MMSI,BaseDateTime,LAT,LON,SOG,COG\n1,2022-01-03T00:00:00,40.0,-74.0,5.0,90.0\n"


def make_inputs(folder: Path) -> Path:
    """Good inputs every fuzz case may read (never write)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "ok.txt").write_text("..#\n...\n")
    (folder / "ok.map").write_text("type octile\nheight 2\nwidth 3\nmap\n..@\n...\n")
    (folder / "ok.scen").write_text("version 1\n0\tok.map\t3\t2\t0\t1\t1\t0\t1.41421356\n")
    (folder / "ok.csv").write_text(GOOD_CSV)
    (folder / "good.yaml").write_text(GOOD_SCENARIO)
    Image.fromarray(np.full((4, 4), 254, np.uint8)).save(folder / "m.pgm")
    (folder / "ros.yaml").write_text("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    return folder


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """A module-wide folder of good inputs (cases add their own files beside them)."""
    return make_inputs(tmp_path_factory.mktemp("fuzz"))


def pytest_sessionfinish(session, exitstatus) -> None:
    """The full fuzz suite must reach MIN_CASES: checked once every test has run, whatever
    their order (a test file named to run last would depend on pytest's ordering)."""
    why = case_count_shortfall(CASES)
    if why and session.exitstatus == 0:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
        session.config.pluginmanager.get_plugin("terminalreporter").write_line(f"FAILED: {why}")


def pytest_terminal_summary(terminalreporter) -> None:
    if CASES:
        kinds = ", ".join(f"{k} {v}" for k, v in sorted(CASES.items()))
        total = sum(CASES.values())
        terminalreporter.write_line(
            f"fuzz: {total} cases run (target >= {MIN_CASES}); by kind: {kinds}"
        )
