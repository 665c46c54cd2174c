"""State that resets: a new path restarts the path-bound parts, a new run forgets the world,
and the critics of one control step share what they compute only through its context."""

from __future__ import annotations

import numpy as np

from usvplan.control.dwa.controller import DWA, DWAParams
from usvplan.control.dwa.critics import CRITICS, CriticContext
from usvplan.control.dwa.critics.path import project_on_path
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import VehicleParams


def _dwa(**params) -> DWA:
    grid = GridMap(np.zeros((10, 20), bool))
    dwa = DWA(DWAParams(**params), VehicleParams(), grid, control_period=0.2)
    dwa.reset(np.array([[1.0, 5.0], [19.0, 5.0]]))
    return dwa


def _snap(t: float, x: float) -> ObstacleSnapshot:
    return ObstacleSnapshot(np.array([[x, 2.0]]), np.array([[1.0, 0.0]]), np.ones(1), t=t)


def test_a_new_path_restarts_the_escape_counters():
    dwa = _dwa()
    steps = [dwa.escapes.trapped(True) for _ in range(10)]
    n = steps.index(True)  # steps every end must stay trapped before an escape
    assert n >= 1
    for _ in range(n):
        dwa.escapes.trapped(True)
    dwa.reset(np.array([[1.0, 5.0], [19.0, 8.0]]))
    assert [dwa.escapes.trapped(True) for _ in range(n + 1)] == [False] * n + [True]


def test_a_replan_keeps_the_movers_history_and_a_new_run_forgets_it():
    dwa = _dwa(predictor="track_memory")
    for k in range(5):
        dwa.predictor.observe(_snap(0.2 * k, 0.2 * k))
    assert len(dwa.predictor.record()[0]) == 5
    dwa.reset(np.array([[1.0, 5.0], [19.0, 8.0]]))  # a replan: the movers are the same
    assert len(dwa.predictor.record()[0]) == 5
    dwa.forget_world()
    assert len(dwa.predictor.record()[0]) == 0


def test_forget_world_resets_a_stateful_critic():
    dwa = _dwa()
    critic = CRITICS.make("colregs")
    dwa.critics = [*dwa.critics, critic]
    before = critic.tracker
    dwa.forget_world()
    assert critic.tracker is not before and critic._crossing == {} and critic._hold.size == 0


def test_the_path_projection_is_shared_within_one_context_only():
    points = np.array([[2.0, 1.0, 0.0], [4.0, 3.0, 0.0]])

    def ctx(path_y: float) -> CriticContext:
        path = np.array([[0.0, path_y], [10.0, path_y]])
        return CriticContext(x=0.0, y=0.0, psi=0.0, target=np.array([5.0, path_y]), v_max=1.0,
                             horizon=3.0, robot_radius=0.1, reach=3.0, path=path)  # fmt: skip

    a = ctx(0.0)
    first = project_on_path(a, points)
    assert project_on_path(a, points) is first  # the second critic of a step reuses it
    # the same points array under another step's context (another path): computed anew
    d_b = project_on_path(ctx(2.0), points)[0]
    np.testing.assert_allclose(first[0], [1.0, 3.0])
    np.testing.assert_allclose(d_b, [1.0, 1.0])
