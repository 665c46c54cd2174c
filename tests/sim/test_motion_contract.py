"""Conformance suite of the motion models: every model of MOTION_MODELS, as registered.

A model registered later runs here without a test being edited: it brings its own
``example`` item, and the suite checks what the simulator and the scenario loader
rely on.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from usvplan.errors import ScenarioError
from usvplan.limits import MAX_SPEED
from usvplan.sim.motion import MOTION_MODELS
from usvplan.sim.obstacles import MovingObstacle
from usvplan.sim.scenario import Scenario

NAMES = MOTION_MODELS.names()
BASE = {"map": {"rows": ["." * 10] * 10}, "start": [0.5, 0.5, 0], "goal": [9.5, 9.5]}
TIMES = st.lists(st.floats(0.0, 500.0, allow_nan=False), min_size=1, max_size=20)


def _built(name: str, radius: float = 0.4) -> MovingObstacle:
    model = MOTION_MODELS.get(name)
    return model(model.parse(model.example, "obstacles[0]")).obstacle(radius)


@pytest.mark.parametrize("name", NAMES)
def test_a_model_declares_its_name_keys_params_and_a_valid_example(name):
    model = MOTION_MODELS.get(name)
    assert model.name == name and name in model.keys  # its name is its YAML key
    assert dataclasses.is_dataclass(model.Params)
    assert set(model.example) <= model.keys and name in model.example
    params = model.parse(model.example, "obstacles[0]")
    assert isinstance(params, model.Params)
    ob = model(params).obstacle(0.4)
    assert isinstance(ob, MovingObstacle) and ob.radius == 0.4


@pytest.mark.parametrize("name", NAMES)
def test_the_scenario_loader_builds_the_same_obstacle_as_the_model(name):
    model = MOTION_MODELS.get(name)
    sc = Scenario.from_dict({**BASE, "obstacles": [{"radius": 0.4, **model.example}]})
    t = np.linspace(0.0, 60.0, 121)
    np.testing.assert_array_equal(sc.obstacles[0].position(t), _built(name).position(t))


@pytest.mark.parametrize("name", NAMES)
@given(times=TIMES)
def test_positions_are_finite_vectorised_and_deterministic(name, times):
    ob, again = _built(name), _built(name)
    t = np.array(times)
    xy = ob.position(t)
    assert xy.shape == (t.size, 2) and np.isfinite(xy).all()
    np.testing.assert_array_equal(xy, again.position(t))
    np.testing.assert_array_equal(xy[0], ob.position(float(t[0])).reshape(-1)[:2])
    v = ob.velocity(t)
    assert v.shape == (t.size, 2) and np.isfinite(v).all()


@pytest.mark.parametrize("name", NAMES)
def test_velocity_is_the_derivative_of_position_and_within_the_speed_limit(name):
    ob = _built(name)
    t = np.arange(0.0, 60.0, 0.01)
    xy = ob.position(t)
    step = np.hypot(*np.diff(xy, axis=0).T) / 0.01
    assert step.max() <= MAX_SPEED
    # between the knots (where it is smooth) the finite difference is the velocity
    mid = 0.5 * (t[1:] + t[:-1])
    v = ob.velocity(mid)
    fd = np.diff(xy, axis=0) / 0.01
    smooth = np.hypot(*(ob.velocity(t[1:]) - ob.velocity(t[:-1])).T) < 1e-9
    assert smooth.mean() > 0.9  # the check below covers most of the run
    np.testing.assert_allclose(v[smooth], fd[smooth], atol=1e-6)


@pytest.mark.parametrize("name", NAMES)
def test_a_bad_value_for_every_key_is_refused_naming_its_path(name):
    model = MOTION_MODELS.get(name)
    for key in model.example:
        item = {**model.example, key: "fast"}
        with pytest.raises(ScenarioError, match=rf"^obstacles\[0\]\.{key}\b"):
            Scenario.from_dict({**BASE, "obstacles": [{"radius": 0.4, **item}]})
