"""The environments and the simulator give, bit for bit, what they gave before the speed-ups.

``tests/data/gym/episodes.npz`` was recorded by ``tests/gym/_reference.py`` on main at
3ac0a43 (before the compiled lidar, the progress-only ``observe`` and the vectorised
densification); the same seeded actions must give the same observations, rewards,
terminations, truncations, times, traces and events exactly: every change was made to do
the same arithmetic in another order of loops, not other arithmetic.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _reference import CASES, episodes, traces

DATA = Path(__file__).parents[1] / "data" / "gym" / "episodes.npz"


@pytest.fixture(scope="module")
def before():
    with np.load(DATA) as data:
        return {key: data[key] for key in data.files}


@pytest.mark.parametrize("name", sorted(CASES))
def test_seeded_episodes_are_unchanged(before, name):
    got = episodes(*CASES[name])
    assert got["terminated"].any() or got["truncated"].any()  # a reset is part of it
    for field, value in got.items():
        expected = before[f"{name}.{field}"]
        assert value.dtype == expected.dtype, field
        np.testing.assert_array_equal(value, expected, err_msg=f"{name}.{field}")


def test_simulator_traces_and_events_are_unchanged(before):
    got = traces(seed=7, time_limit=15.0)
    assert set(got) == {"commands.trace", "commands.events", "dwa.trace", "dwa.events"}
    for key, value in got.items():
        np.testing.assert_array_equal(value, before[key], err_msg=key)
