"""The path critics (DWB's PathDist, PathAlign, GoalDist along the path): exact values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from usvplan.control.dwa.critics import CRITICS, CriticContext
from usvplan.control.dwa.critics.path import project_on_path
from usvplan.control.dwa.generator import Trajectories

# an L-shaped path: east 4 m, then north 4 m
PATH = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])


def ctx(x=1.0, y=0.0, target=(4.0, 2.0), reach=2.0, path=PATH):
    return CriticContext(
        x=x, y=y, psi=0.0, target=np.array(target), v_max=1.0, horizon=2.0,
        robot_radius=0.2, reach=reach, path=path,
    )  # fmt: skip


def traj(ends):
    ends = np.asarray(ends, dtype=float)
    n = len(ends)
    return Trajectories(
        v=np.ones(n), omega=np.zeros(n), end_pose=ends, gap=np.ones(n), time_to_caution=np.ones(n)
    )


ENDS = [
    [3.0, 0.0, 0.0],  # on the first leg, heading along it
    [3.0, 0.3, math.pi / 2],  # 0.3 m off the first leg, heading across it
    [4.2, 1.0, math.pi / 2],  # 0.2 m off the second leg, heading along it
    [2.0, -1.0, math.pi],  # 1 m off, heading back
]


def test_projection_distances_arc_lengths_and_tangents():
    d, s, tangent, s0 = project_on_path(ctx(), np.array(ENDS)[:, :2])
    assert d.tolist() == pytest.approx([0.0, 0.3, 0.2, 1.0])
    assert s.tolist() == pytest.approx([3.0, 3.0, 5.0, 2.0])
    assert tangent.tolist() == pytest.approx([0.0, 0.0, math.pi / 2, 0.0])
    assert float(s0) == pytest.approx(1.0)


def test_path_dist():
    got = CRITICS.make({"type": "path_dist", "cap": 0.5}).score(ctx(), traj(ENDS))
    assert got.tolist() == pytest.approx([1.0, 0.4, 0.6, 0.0])
    # default cap: twice the hull radius (0.4 m)
    got = CRITICS.make("path_dist").score(ctx(), traj(ENDS))
    assert got.tolist() == pytest.approx([1.0, 0.25, 0.5, 0.0])


def test_path_align():
    got = CRITICS.make("path_align").score(ctx(), traj(ENDS))
    assert got.tolist() == pytest.approx([1.0, 0.5, 1.0, 0.0])


def test_path_progress():
    # gains 2, 2, 4, 1 m from s0 = 1 with reach 2: (gain + 2) / 4, clipped to [0, 1]
    got = CRITICS.make("path_progress").score(ctx(), traj(ENDS))
    assert got.tolist() == pytest.approx([1.0, 1.0, 1.0, 0.75])
    back = CRITICS.make("path_progress").score(ctx(x=3.0), traj([[1.0, 0.0, 0.0]]))
    assert back.tolist() == pytest.approx([0.0])  # 2 m back along the path


def test_a_path_that_comes_back_near_itself_projects_on_the_part_in_reach():
    # a U: out east along y = 0, back west along y = 0.4; the USV at the start of it
    u = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 0.4], [0.0, 0.4]])
    c = ctx(x=1.0, y=0.0, target=(3.0, 0.0), reach=1.0, path=u)
    d, s, _, s0 = project_on_path(c, np.array([[2.0, 0.35]]))
    # the return leg (0.05 m away) is out of the window: the outbound leg it is
    assert d.tolist() == pytest.approx([0.35]) and s.tolist() == pytest.approx([2.0])
    assert float(s0) == pytest.approx(1.0)


def test_without_a_path_the_target_stands_in():
    c = ctx(path=None, target=(3.0, 0.0))
    d, s, tangent, _ = project_on_path(c, np.array([[3.0, 4.0]]))
    assert d.tolist() == [4.0] and s.tolist() == [0.0] and tangent.tolist() == [0.0]
    assert CRITICS.make("path_progress").score(c, traj([[3.0, 4.0, 0.0]])).tolist() == [0.5]
