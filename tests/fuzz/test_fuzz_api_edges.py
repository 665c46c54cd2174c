"""Python API edges of issue 9: a typed error (a ``UsvplanError``) or a result, nothing else."""

from __future__ import annotations

import numpy as np
import pytest
from _inputs import GOOD_SCENARIO
from _promises import CASES

import usvplan
from usvplan.errors import UsvplanError
from usvplan.maps import GridMap

GRID = GridMap(np.zeros((4, 4), dtype=bool))


def _budget(value):

    return usvplan.plan(GRID, (0, 0), (3, 3), planner="astar", budget=value)


def _simulate_seed(seed):
    import yaml

    return usvplan.simulate(yaml.safe_load(GOOD_SCENARIO), seed=seed)


CALLS = [
    pytest.param(lambda: _budget({"max_expansions": 10}), id="Budget as a dict"),
    pytest.param(lambda: _budget(10), id="Budget as an int"),
    pytest.param(
        lambda: usvplan.plan(GRID, np.array([0, 0]), np.array([3, 3])), id="numpy-array cells"
    ),
    pytest.param(
        lambda: usvplan.plan(GRID, (np.int64(0), np.int64(0)), (3, 3)), id="numpy integer cells"
    ),
    pytest.param(
        lambda: usvplan.plan(
            GRID, (0, 0), (3, 3), planner="weighted_astar", weight=np.float32(1.5)
        ),
        id="np.float32 parameter",
    ),
    pytest.param(lambda: _simulate_seed(-1), id="simulate(seed=-1)"),
    pytest.param(lambda: _simulate_seed(2**70), id="simulate(seed=2**70)"),
]


@pytest.mark.parametrize("call", CALLS)
def test_api_edge_gives_a_result_or_a_typed_error(call):
    CASES["python api edges"] += 1
    try:
        call()
    except UsvplanError:
        pass  # typed, a ValueError: the CLI would print it in one line
