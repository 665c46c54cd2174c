"""The COLREGs cost in closed loop (the stand-in controller of the benchmark), judged.

Drives own ship with ``colregs_cost`` + the goal bearing (``benchmarks/colregs_critic_loop.py``)
through single-target Imazu cases and asserts that the independent judge finds it
compliant, with no domain intrusion.
"""

import importlib.util
from pathlib import Path

import pytest

LOOP = Path(__file__).resolve().parents[2] / "benchmarks" / "colregs_critic_loop.py"


@pytest.fixture(scope="module")
def loop():
    spec = importlib.util.spec_from_file_location("colregs_critic_loop", LOOP)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    ("case", "rule"),
    [(1, "head-on"), (2, "crossing-give-way"), (3, "overtaking"), (4, "crossing-stand-on")],
)
def test_single_target_imazu_cases_are_compliant(loop, case, rule):
    (verdict,), t_end = loop.run(case)
    assert verdict.rule == rule
    assert verdict.compliant, verdict.reasons
    assert verdict.domain_intrusion == 0.0
    assert t_end < 4 * loop.SC.tcpa  # the goal is reached
    if rule in ("head-on", "crossing-give-way"):
        assert verdict.course_change_deg >= 20.0  # a readily apparent turn to starboard
    if rule == "head-on":
        assert verdict.passed_side == "port"
    if rule == "crossing-give-way":
        assert verdict.crossed_ahead is not True
