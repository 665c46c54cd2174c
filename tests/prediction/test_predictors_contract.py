"""Conformance suite over every registered predictor (``PREDICTORS``).

A predictor registered later runs here without editing this file: rows of
``(n_steps + 1, m, 2)`` from the present positions, a disc at rest stays put, the
same snapshots give the same prediction, no discs give no rows, and ``reset``
forgets the history.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_predictors_memory import circle_snapshot, feed

from usvplan.prediction.predictors import PREDICTORS
from usvplan.snapshot import ObstacleSnapshot


@pytest.mark.parametrize("name", PREDICTORS.names())
def test_every_registered_predictor_keeps_the_protocol(name):
    # rows of (n_steps + 1, m, 2) from the present positions; a disc at rest stays put;
    # the same snapshots give the same prediction (deterministic); reset forgets
    def snaps():
        out = []
        for k in range(120):
            t = 0.1 * k
            a = circle_snapshot((3.0, 4.0), 2.0, 0.8, 0.3, t)
            pos = np.vstack([a.positions, [[-1.0, 2.0]], [[0.5 * t, 1.0]]])
            vel = np.vstack([a.velocities, [[0.0, 0.0]], [[0.5, 0.0]]])
            out.append(ObstacleSnapshot(pos, vel, np.full(3, 0.5), t=t))
        return out

    first, second = PREDICTORS.make(name), PREDICTORS.make(name)
    last = feed([first, second], snaps())
    track = first.predict(last, 0.25, 16)
    assert track.shape == (17, 3, 2)
    np.testing.assert_array_equal(track[0], last.positions)
    np.testing.assert_array_equal(track[:, 1], np.tile([-1.0, 2.0], (17, 1)))
    np.testing.assert_array_equal(track, second.predict(last, 0.25, 16))
    empty = PREDICTORS.make(name)
    none = ObstacleSnapshot.empty()
    empty.observe(none)
    assert empty.predict(none, 0.25, 4).shape == (5, 0, 2)
    first.reset()
    fresh = PREDICTORS.make(name)
    for pred in (first, fresh):
        pred.observe(last)
    np.testing.assert_array_equal(first.predict(last, 0.25, 16), fresh.predict(last, 0.25, 16))
