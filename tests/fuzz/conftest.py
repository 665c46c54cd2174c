"""Fuzz suite fixtures: a folder of good inputs, and the count of cases in the summary."""

from __future__ import annotations

from pathlib import Path

import pytest
from _inputs import make_inputs
from _promises import CASES, MIN_CASES, case_count_shortfall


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
