"""Moving obstacle motion models, exact."""

from __future__ import annotations

import numpy as np

from usvplan.sim.obstacles import MovingObstacle, ObstacleSet, ObstacleSnapshot


def test_constant_velocity_waits_then_moves_forever():
    ob = MovingObstacle.constant_velocity((1.0, 2.0), (0.5, -0.25), radius=0.4, start_time=10.0)
    pos = ob.position([0.0, 10.0, 14.0, 1010.0])
    assert pos.tolist() == [[1.0, 2.0], [1.0, 2.0], [3.0, 1.0], [501.0, -248.0]]
    assert ob.velocity(5.0).tolist() == [0.0, 0.0]
    assert ob.velocity(12.0).tolist() == [0.5, -0.25]


def test_waypoints_at_speed_then_stop():
    ob = MovingObstacle.along_waypoints(
        [(0, 0), (4, 0), (4, 3)], speed=2.0, radius=0.5, start_time=1.0
    )
    # segments of 4 m and 3 m at 2 m/s: knots at t = 1, 3, 4.5
    assert ob.times.tolist() == [1.0, 3.0, 4.5]
    assert ob.position([0.0, 2.0, 3.75, 9.0]).tolist() == [[0, 0], [2, 0], [4, 1.5], [4, 3]]
    assert ob.velocity([2.0, 4.0, 9.0]).tolist() == [[2, 0], [0, 2], [0, 0]]


def test_waypoints_loop_closes_and_repeats():
    ob = MovingObstacle.along_waypoints([(0, 0), (2, 0), (2, 2)], speed=1.0, radius=0.1, loop=True)
    # closed loop 2 + 2 + sqrt(8) long
    period = 4.0 + np.sqrt(8.0)
    t = np.array([1.0, 3.0, 5.0])
    np.testing.assert_allclose(ob.position(t + period), ob.position(t), atol=1e-12)
    assert ob.position(3.0).tolist() == [2.0, 1.0]


def test_trajectory_samples_linear_and_loop():
    samples = [[0.0, 0.0, 0.0], [2.0, 2.0, 0.0], [4.0, 2.0, 4.0]]
    ob = MovingObstacle.from_samples(samples, radius=0.3)
    assert ob.position([1.0, 3.0, 10.0]).tolist() == [[1, 0], [2, 2], [2, 4]]
    looped = MovingObstacle.from_samples(samples, radius=0.3, loop=True)
    assert looped.position(5.0).tolist() == [1.0, 0.0]  # period 4 s
    assert looped.velocity(7.0).tolist() == [0.0, 2.0]


def test_parked_obstacle():
    ob = MovingObstacle.along_waypoints([(3, 3)], speed=1.0, radius=0.5)
    assert ob.position([0, 100]).tolist() == [[3, 3], [3, 3]]
    assert ob.velocity(50).tolist() == [0, 0]


def test_set_snapshot_and_prediction():
    s = ObstacleSet(
        [
            MovingObstacle.constant_velocity((0, 0), (1, 0), radius=0.2),
            MovingObstacle.along_waypoints([(5, 5), (5, 9)], speed=0.5, radius=0.7),
        ]
    )
    snap = s.snapshot(2.0)
    assert snap.positions.tolist() == [[2, 0], [5, 6]]
    assert snap.velocities.tolist() == [[1, 0], [0, 0.5]]
    pred = snap.predict(1.0, 0.5)
    assert pred.shape == (3, 2, 2)
    assert pred[-1].tolist() == [[3, 0], [5, 6.5]]
    assert len(ObstacleSnapshot.empty()) == 0
    noisy = s.snapshot(2.0, np.random.default_rng(1), noise=0.1)
    again = s.snapshot(2.0, np.random.default_rng(1), noise=0.1)
    assert np.array_equal(noisy.positions, again.positions)
    assert not np.array_equal(noisy.positions, snap.positions)
