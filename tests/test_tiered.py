"""Tiered kernels (usvplan._tiered): the Python tier gives what the compiled tier gives.

A small call in a fresh process runs a kernel's Python source instead of setting
numba's code generator up; these tests hold the two tiers to the same answers on
the planners and smoothers whose kernels are tiered, check the ski-rental rule
that picks the tier, and that a fresh ``usvplan plan`` on a small map never sets
numba up (what makes it start fast; the time itself is benchmarks/startup.py's).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan import _tiered
from usvplan._tiered import forced_tier, tiered
from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.maps.io import load_map
from usvplan.planning.api import plan

ROOT = Path(__file__).resolve().parents[1]
PLANNERS_ON_TIERED_KERNELS = (
    "astar",
    "dijkstra",
    "weighted_astar",
    "improved_astar",
    "improved_astar+prune",
    "improved_astar+prune+bezier_paper",
    "hybrid",
)


def _both_tiers(planner: str, occ: np.ndarray, start, goal, **params):
    results = []
    for tier in ("compiled", "interpreted"):
        with forced_tier(tier):
            results.append(plan(GridMap(occ), start, goal, planner, **params))
    return results


def _free_pair(occ: np.ndarray, seed: int):
    ys, xs = np.nonzero(~occ)
    rng = np.random.default_rng(seed)
    i, j = rng.choice(len(xs), size=2, replace=False)
    return (int(xs[i]), int(ys[i])), (int(xs[j]), int(ys[j]))


@pytest.mark.parametrize("planner", PLANNERS_ON_TIERED_KERNELS)
@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), density=st.sampled_from([0.0, 0.15, 0.3]))
def test_both_tiers_give_the_same_plan(planner, seed, density):
    rng = np.random.default_rng(seed)
    occ = rng.random((14, 17)) < density
    occ[0, 0] = occ[-1, -1] = False
    start, goal = _free_pair(occ, seed)
    compiled, interpreted = _both_tiers(planner, occ, start, goal)
    assert interpreted.status == compiled.status
    assert interpreted.expansions == compiled.expansions
    np.testing.assert_array_equal(interpreted.path, compiled.path)
    if compiled.cells is None:
        assert interpreted.cells is None
    else:
        np.testing.assert_array_equal(interpreted.cells, compiled.cells)


@pytest.mark.parametrize("smoothing", ["g2", "bezier_paper", "none"])
def test_both_tiers_give_the_same_smoothed_path_on_the_paper_map(smoothing):
    occ = load_map(ROOT / "scenarios" / "maps" / "paper_40x40.txt").occupancy
    compiled, interpreted = _both_tiers("hybrid", occ, (0, 0), (39, 39), smoothing=smoothing)
    assert compiled.status == interpreted.status
    np.testing.assert_array_equal(interpreted.path, compiled.path)


def test_a_tiered_kernel_is_callable_from_a_compiled_kernel():
    @tiered(cache=False)
    def twice(x):
        return 2.0 * x

    @numba.njit(cache=False)
    def twice_plus_one(x):
        return twice(x) + 1.0

    assert twice_plus_one(3.0) == 7.0
    with forced_tier("interpreted"):
        assert twice(3.0) == 6.0


def test_the_python_tier_calls_the_python_tier_of_the_kernels_it_calls():
    calls = []

    @tiered(cache=False)
    def inner(x):
        calls.append(x)  # only plain Python can do this: a compiled inner would fail
        return x + 1

    @tiered(cache=False)
    def outer(x):
        return inner(x) * 10

    with forced_tier("interpreted"):
        assert outer(4) == 50
    assert calls == [4]


class _FreshProcess:
    """The tier state of a one-shot process that has not set numba up (and spent nothing)."""

    compiled = False
    python_allowed = True
    forced = None
    interpreted_s = 0.0


@pytest.fixture
def fresh(monkeypatch):
    state = _FreshProcess()
    monkeypatch.setattr(_tiered, "_TIER", state)
    monkeypatch.setattr(_tiered, "_NUMBA_SET_UP_MARK", "usvplan.no such module")
    return state


def test_a_small_call_in_a_fresh_process_runs_as_python(fresh):
    assert _tiered._interpret((np.zeros(_tiered.SMALL_WORK),)) is True
    assert fresh.compiled is False


def test_outside_a_one_shot_process_every_call_is_compiled(fresh):
    fresh.python_allowed = False
    assert _tiered._interpret((np.zeros(4),)) is False
    assert fresh.compiled is True


def test_a_large_call_buys_the_compiled_tier_for_good(fresh):
    big = np.zeros((_tiered.SMALL_WORK // 2 + 1, 2))  # elements of a tuple's arrays count too
    assert _tiered._interpret((3, (big, "x"))) is False
    assert fresh.compiled is True


def test_a_spent_budget_buys_the_compiled_tier(fresh):
    fresh.interpreted_s = _tiered.INTERPRET_BUDGET_S
    assert _tiered._interpret((np.zeros(4),)) is False
    assert fresh.compiled is True


def test_once_numba_is_set_up_every_call_is_compiled(fresh, monkeypatch):
    monkeypatch.setattr(_tiered, "_NUMBA_SET_UP_MARK", "numba")
    assert _tiered._interpret((np.zeros(4),)) is False


def test_forced_tier_names_one_of_two():
    with pytest.raises(ParameterError, match="tier: expected one of compiled, interpreted"):
        with forced_tier("python"):
            pass


def test_a_bad_tier_in_the_environment_is_one_line_naming_it():
    out = subprocess.run(
        [sys.executable, "-m", "usvplan.cli.main", "plan", "m.txt", "--start", "0,0"],
        capture_output=True,
        text=True,
        env={**os.environ, "USVPLAN_KERNELS": "fast"},
    )
    assert out.returncode == 2
    assert out.stderr == (
        "usvplan: error: USVPLAN_KERNELS: expected one of compiled, interpreted, got 'fast'\n"
    )


def test_a_fresh_small_plan_never_sets_numba_up():
    script = (
        "import sys\n"
        "from usvplan.cli.main import main\n"
        f"code = main(['plan', {str(ROOT / 'scenarios/maps/paper_40x40.txt')!r}, '--start', "
        "'0,0', '--goal', '39,39', '--planner', 'hybrid', '--json'])\n"
        f"print(code, {_tiered._NUMBA_SET_UP_MARK!r} in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines()[-1] == "0 False"
