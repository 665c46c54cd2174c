"""Each critic alone, with exact expected values; the registry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from usvplan.control.dwa.critics import CRITICS, CriticContext
from usvplan.control.dwa.generator import Trajectories
from usvplan.errors import ParameterError, UnknownComponent

CTX = CriticContext(
    x=0.0,
    y=0.0,
    psi=0.0,
    target=np.array([4.0, 0.0]),
    v_max=2.0,
    horizon=3.0,
    robot_radius=0.2,
    reach=6.0,
)


def rollouts(**kw):
    n = 4
    base = {
        "v": np.array([2.0, 1.0, 0.5, 0.0]),
        "omega": np.zeros(n),
        "end_pose": np.array(
            [
                [6.0, 0.0, 0.0],  # past the target facing away from it (bearing pi)
                [3.0, 0.0, 0.0],  # short of it, facing it
                [2.0, 2.0, -math.pi / 2],  # bearing -45 deg, heading -90 deg
                [0.0, 0.0, math.pi / 2],  # bearing 0, heading 90 deg
            ]
        ),
        "gap": np.array([0.1, 0.7, 3.0, -0.2]),
        "time_to_caution": np.array([3.0, 1.5, 0.3, 0.0]),
    }
    base.update(kw)
    return Trajectories(**base)


def test_heading():
    h = CRITICS.make("heading").score(CTX, rollouts())
    assert h.tolist() == pytest.approx([0.0, 1.0, 0.75, 0.5])


def test_heading_at_target_is_perfect():
    r = rollouts(end_pose=np.array([[4.0, 0.0, 2.0]] * 4))
    assert CRITICS.make("heading").score(CTX, r).tolist() == [1.0] * 4


def test_heading_counts_arrival_at_the_goal_as_perfect():
    # target (4, 0) is the goal: ends within the tolerance have arrived, whatever
    # their heading; the one 0.31 m away is still scored by its bearing (pi away)
    ends = np.array([[3.8, 0.0, math.pi], [4.0, 0.29, 1.0], [4.31, 0.0, 0.0], [0.0, 0.0, 0.0]])
    ctx = dataclasses.replace(CTX, goal_tolerance=0.3)
    h = CRITICS.make("heading").score(ctx, rollouts(end_pose=ends))
    assert h.tolist() == pytest.approx([1.0, 1.0, 0.0, 1.0])
    assert CRITICS.make("heading").score(CTX, rollouts(end_pose=ends))[0] == pytest.approx(0.0)


def test_clearance_capped_and_clipped():
    c = CRITICS.make({"type": "clearance", "cap": 1.0}).score(CTX, rollouts())
    assert c.tolist() == pytest.approx([0.1, 0.7, 1.0, 0.0])


def test_velocity():
    assert CRITICS.make("velocity").score(CTX, rollouts()).tolist() == [1.0, 0.5, 0.25, 0.0]


def test_time():
    assert CRITICS.make("time").score(CTX, rollouts()).tolist() == pytest.approx(
        [1.0, 0.5, 0.1, 0.0]
    )


def test_progress():
    # d0 = 4; d_end = 2, 1, 2*sqrt(2), 4; score = (4 - d_end + 6) / 12
    p = CRITICS.make("progress").score(CTX, rollouts())
    expected = [(10 - 2) / 12, (10 - 1) / 12, (10 - 2 * math.sqrt(2)) / 12, 6 / 12]
    assert p.tolist() == pytest.approx(expected)


def test_smoothness():
    ctx = CriticContext(0.0, 0.0, 0.0, np.zeros(2), 1.0, 1.0, 0.1, 1.0, r=0.2, omega_max=0.5)
    r = rollouts(omega=np.array([0.2, -0.3, 0.7, 0.0]))
    assert CRITICS.make("smoothness").score(ctx, r).tolist() == pytest.approx([1.0, 0.5, 0.5, 0.8])


def test_weights_and_registry_errors():
    assert CRITICS.make({"type": "time", "weight": 0.25}).weight == 0.25
    with pytest.raises(UnknownComponent):
        CRITICS.make("nope")
    with pytest.raises(ParameterError, match=r"critic\.weight"):
        CRITICS.make({"type": "heading", "weight": -1})
