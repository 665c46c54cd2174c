"""docs/architecture.md, *Adding a component*: every worked example runs and does what it says.

Each ``# example: <kind>`` block is executed as written (it registers its part from outside
the package); the part is then used the way a user would, and unregistered again.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import usvplan
from usvplan.control.base import CONTROLLERS
from usvplan.control.dwa.critics import CRITICS
from usvplan.maps.io import FORMATS, load_map, save_map
from usvplan.prediction.predictors import PREDICTORS

DOC = Path(__file__).resolve().parent.parent / "docs" / "architecture.md"
FAST = {"time_limit": 120, "physics_dt": 0.1, "control_dt": 0.2}
BLOCKS = dict(re.findall(r"```python\n# example: ([\w ]+)\n(.*?)```", DOC.read_text(), re.S))


def run_block(kind: str, registry, name: str) -> dict:
    assert kind in BLOCKS, f"docs/architecture.md has no '# example: {kind}' block"
    namespace: dict = {}
    exec(compile(BLOCKS[kind], f"{DOC.name}:{kind}", "exec"), namespace)
    assert name in registry
    return namespace


@pytest.fixture
def unregister():
    added = []
    yield added.append
    for registry, name in added:
        registry.unregister(name)


def test_the_critic_example_steers_a_dwa_run(unregister):
    ns = run_block("critic", CRITICS, "starboard")
    unregister((CRITICS, "starboard"))
    res = usvplan.simulate({**ns["scenario"], **FAST})
    assert res.reached, res.events
    critics = res.scenario.make_controller().critics
    weights = [(c.name, c.weight) for c in critics]
    assert weights == [("heading", 1.0), ("velocity", 0.4), ("starboard", 0.3)]  # own defaults
    assert res.trace["y"].min() < 4.5 - 0.05  # pulled to starboard of the straight path


def test_the_predictor_example_is_chosen_by_name(unregister):
    ns = run_block("predictor", PREDICTORS, "moored")
    unregister((PREDICTORS, "moored"))
    from usvplan.sim.scenario import Scenario

    sc = Scenario.from_dict({**ns["scenario"], **FAST})
    ctl = sc.make_controller()
    assert type(ctl.predictor).__name__ == "Moored"
    res = usvplan.simulate(sc)
    assert res.reached and res.summary()["min_dist_moving_m"] >= 0.4 - 1e-3


def test_the_controller_example_drives_the_same_simulator(unregister):
    ns = run_block("controller", CONTROLLERS, "head_for_goal")
    unregister((CONTROLLERS, "head_for_goal"))
    res = usvplan.simulate({**ns["scenario"], **FAST})
    assert res.reached, res.events
    assert np.isclose(res.trace["cmd_v"][1:].max(), 0.8)


def test_the_map_format_example_is_found_by_its_extension(unregister, tmp_path):
    run_block("map format", FORMATS, "csv")
    unregister((FORMATS, "csv"))
    grid = usvplan.GridMap(np.array([[True, False], [False, False], [False, True]]))
    save_map(grid, tmp_path / "g.csv")
    assert (tmp_path / "g.csv").read_text().splitlines()[0] == "0,1"
    assert load_map(tmp_path / "g.csv") == grid
