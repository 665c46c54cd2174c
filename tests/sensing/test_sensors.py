"""The sensor models: what each reports, where it sees, how often, with which noise."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.errors import ParameterError, UnknownComponent
from usvplan.maps.grid import GridMap
from usvplan.sensing import SENSORS
from usvplan.sensing.base import Truth
from usvplan.sensing.models import AIS, Detections, ais_interval
from usvplan.sensing.visibility import blocked_by_discs, blocked_by_map, in_view


def truth(t, positions, velocities=None, own=(0.0, 0.0), heading=0.0, radius=0.5, grid=None):
    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    vel = np.zeros_like(pos) if velocities is None else np.asarray(velocities, float)
    return Truth(t, np.asarray(own, float), heading, pos, vel.reshape(-1, 2),
                 np.full(len(pos), radius), grid)  # fmt: skip


def detector(**kw):
    s = Detections(Detections.Params(**kw))
    s.reset(np.random.default_rng(kw.pop("seed", 0) if "seed" in kw else 0))
    return s


def test_registry_builds_by_name_and_names_the_bad_key():
    assert SENSORS.names() == ["ais", "detections", "perfect"]
    assert SENSORS.make({"type": "ais", "p_loss": 0.5}).params.p_loss == 0.5
    with pytest.raises(ParameterError, match=r"sensing\.sigma: must be >= 0"):
        SENSORS.make({"type": "detections", "sigma": -1.0}, where="sensing")
    with pytest.raises(UnknownComponent, match="unknown sensor 'radar'"):
        SENSORS.make("radar")


def test_perfect_reports_the_truth_with_identities():
    r = SENSORS.make("perfect").scan(truth(2.0, [[1, 2], [3, 4]], [[0.5, 0], [0, -1]]))
    assert r.t == 2.0 and r.dim == 4 and r.ids.tolist() == [0, 1]
    assert r.values.tolist() == [[1, 2, 0.5, 0], [3, 4, 0, -1]]


@settings(max_examples=40)
@given(
    st.lists(st.tuples(st.floats(-15, 15), st.floats(-15, 15)), min_size=1, max_size=12),
    st.floats(0, 2 * math.pi),
    st.floats(0.3, 2 * math.pi),
)
def test_without_noise_detections_are_exactly_the_visible_centres(points, heading, fov):
    s = detector(sigma=0.0, clutter=0.0, p_detect=1.0, max_range=10.0, field_of_view=fov)
    tr = truth(0.0, points, heading=heading, radius=0.3)
    got = s.scan(tr)
    assert got.ids is None and got.dim == 2
    own = np.zeros(2)
    visible = in_view(own, heading, tr.positions, 10.0, fov)
    visible &= ~blocked_by_discs(own, tr.positions, tr.radii)
    want = sorted(map(tuple, tr.positions[visible].tolist()))
    assert sorted(map(tuple, got.values.tolist())) == want
    for x, y in got.values:  # and every one of them is in range and in the view
        assert math.hypot(x, y) <= 10.0
        off = abs((math.atan2(y, x) - heading + math.pi) % (2 * math.pi) - math.pi)
        assert off <= 0.5 * fov + 1e-12


def test_a_nearer_disc_and_the_map_hide_a_mover():
    own = np.zeros(2)
    pts = np.array([[2.0, 0.0], [4.0, 0.2], [4.0, 2.0]])
    assert blocked_by_discs(own, pts, np.full(3, 0.5)).tolist() == [False, True, False]
    occ = np.zeros((10, 10), dtype=bool)
    occ[:, 5] = True  # a wall at x in [5, 6)
    grid = GridMap(occ)
    seen = blocked_by_map(grid, np.array([1.5, 1.5]), np.array([[4.5, 8.5], [8.5, 1.5]]))
    assert seen.tolist() == [False, True]
    s = detector(sigma=0.0, clutter=0.0, p_detect=1.0)
    r = s.scan(truth(0.0, [[4.5, 8.5], [8.5, 1.5]], own=(1.5, 1.5), grid=grid))
    assert r.values.tolist() == [[4.5, 8.5]]


def test_noise_detection_probability_and_clutter_have_their_statistics():
    s = detector(sigma=0.1, clutter=0.0, p_detect=0.8)
    xs, n = [], 4000
    for k in range(n):
        r = s.scan(truth(0.1 * k, [[3.0, 1.0]]))
        xs.extend(r.values.tolist())
    xs = np.array(xs)
    assert len(xs) / n == pytest.approx(0.8, abs=0.02)  # about 6 standard errors
    assert xs.mean(axis=0) == pytest.approx([3.0, 1.0], abs=0.01)
    assert xs.std(axis=0) == pytest.approx([0.1, 0.1], rel=0.05)
    c = detector(clutter=2.0, max_range=5.0, field_of_view=math.pi / 2)
    counts, pts = [], []
    for k in range(3000):
        r = c.scan(truth(0.1 * k, np.zeros((0, 2))))
        counts.append(len(r))
        pts.extend(r.values.tolist())
    assert np.mean(counts) == pytest.approx(2.0, abs=0.1)
    assert np.var(counts) == pytest.approx(2.0, abs=0.2)  # Poisson: variance = mean
    pts = np.array(pts)
    assert np.hypot(*pts.T).max() <= 5.0 and np.abs(np.arctan2(pts[:, 1], pts[:, 0])).max() <= (
        math.pi / 4 + 1e-12
    )


def test_scan_rate_order_and_seed():
    s = detector(rate=5.0, clutter=0.0, p_detect=1.0, sigma=0.0)
    taken = [k for k in range(20) if s.scan(truth(0.1 * k, [[1, 0]])) is not None]
    assert taken == list(range(0, 20, 2))  # every other control step of 0.1 s
    pts = [[3 * math.cos(0.8 * i), 3 * math.sin(0.8 * i)] for i in range(7)]  # none hidden

    def run(seed):
        d = Detections()
        d.reset(np.random.default_rng(seed))
        return [d.scan(truth(0.1 * k, pts)).values.tolist() for k in range(5)]

    assert run(3) == run(3) and run(3) != run(4)
    order = np.arctan2(*np.array(run(3)[0])[:, ::-1].T) % (2 * math.pi)
    assert len(order) >= 5 and not np.all(np.diff(order) > 0)  # the order is no identity


def test_ais_intervals_follow_the_class_a_table():
    kn = 1852.0 / 3600.0
    speed = np.array([0.5, 13.9, 14.1, 22.9, 23.1]) * kn
    assert ais_interval(speed, np.zeros(5, bool)).tolist() == [10.0, 10.0, 6.0, 6.0, 2.0]
    assert ais_interval(speed, np.ones(5, bool)).tolist() == pytest.approx(
        [10 / 3, 10 / 3, 2.0, 2.0, 2.0]
    )


def test_ais_reports_every_mover_on_its_own_clock_with_identity():
    s = AIS(AIS.Params(p_loss=0.0, sigma=0.0, sog_sigma=0.0, cog_sigma=0.0))
    s.reset(np.random.default_rng(1))
    fast = 9.0  # 17.5 kn: every 6 s
    times = {0: [], 1: []}
    for k in range(600):
        t = 0.1 * k
        r = s.scan(truth(t, [[0, 0], [5, 5]], [[1.0, 0.0], [0.0, fast]]))
        if r is not None:
            for i, v in zip(r.ids.tolist(), r.values.tolist(), strict=True):
                times[i].append(t)
                assert v[2:] == pytest.approx([[1.0, 0.0], [0.0, fast]][i])
    assert np.diff(times[0]) == pytest.approx(10.0)
    assert np.diff(times[1]) == pytest.approx(6.0)


def test_ais_turning_mover_reports_faster_and_reports_get_lost():
    s = AIS(AIS.Params(p_loss=0.0))
    s.reset(np.random.default_rng(2))
    got = []
    for k in range(600):  # 1 m/s on a circle of 2 m radius: 0.5 rad/s, changing course
        t, w = 0.1 * k, 0.5
        pos = [[2 * math.cos(w * t), 2 * math.sin(w * t)]]
        vel = [[-math.sin(w * t), math.cos(w * t)]]
        if s.scan(truth(t, pos, vel)) is not None:
            got.append(t)
    assert np.diff(got[1:]) == pytest.approx(10 / 3, abs=0.1)  # rounded to control steps
    lossy = AIS(AIS.Params(p_loss=0.3))
    lossy.reset(np.random.default_rng(0))
    sent = 0
    for k in range(2000):
        r = lossy.scan(truth(0.1 * k, [[0, 0]] * 40, [[1, 0]] * 40))
        sent += 0 if r is None else len(r)
    due = 40 * 2000 * 0.1 / 10.0  # 40 movers, one report due every 10 s each
    assert sent / due == pytest.approx(0.7, abs=0.03)


def test_sight_lines_in_small_blocks_give_the_same_answer(monkeypatch):
    from usvplan.sensing import visibility

    rng = np.random.default_rng(7)
    pts = rng.uniform(0.5, 9.5, (60, 2))
    occ = rng.random((10, 10)) < 0.03
    occ[0, 0] = False
    grid = GridMap(occ)
    own, radii = np.array([0.2, 0.2]), np.full(60, 0.3)
    whole = blocked_by_discs(own, pts, radii), blocked_by_map(grid, own, pts)
    monkeypatch.setattr(visibility, "_SAMPLES", 7)  # blocks of a few lines (memory bound)
    small = blocked_by_discs(own, pts, radii), blocked_by_map(grid, own, pts)
    assert whole[0].tolist() == small[0].tolist() and whole[1].tolist() == small[1].tolist()
    assert whole[0].any() and whole[1].any() and not whole[1].all()
    far = blocked_by_map(grid, own, np.array([[500.0, 0.2]]))  # beyond the map's diagonal
    assert far.tolist() == [True]
