"""The tracker: association, birth, M-of-N confirmation, deletion, snapshots; and the
predicted distributions (calibrated on the filter's own model)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.sensing.base import Report, Truth
from usvplan.sensing.models import Detections
from usvplan.tracking.prediction import inside, predict_tracks
from usvplan.tracking.tracker import Tracker, TrackerParams

SIGMA = 0.05


def detections(t, points, rng=None, order=None):
    z = np.asarray(points, dtype=float).reshape(-1, 2)
    if rng is not None:
        z = z + rng.normal(0.0, SIGMA, z.shape)
        z = z[rng.permutation(len(z))]
    return Report(t, z, np.broadcast_to(SIGMA**2 * np.eye(2), (len(z), 2, 2)).copy())


def test_gnn_keeps_two_crossing_movers_apart():
    rng = np.random.default_rng(3)
    tr = Tracker(TrackerParams(), radius=0.5, revisit=0.1)
    for k in range(80):  # an X: one mover north-east, one south-east, crossing at 4 s
        t = 0.1 * k
        a, b = [t, -4.0 + t], [t, 4.0 - t]
        tr.step(t, detections(t, [a, b], rng))
        if k >= 3:
            assert tr.confirmed.sum() == 2, k
        if k == 5:
            mean, _ = tr.estimates()
            on_a = tr.track_id[int(np.argmin(np.hypot(*(mean[:, :2] - a).T)))]
    mean, _ = tr.estimates()
    ends = mean[:, :2]
    assert len(tr) == 2
    a_end, b_end = np.array([7.9, 3.9]), np.array([7.9, -3.9])
    near_a = np.hypot(*(ends - a_end).T) < 0.3
    near_b = np.hypot(*(ends - b_end).T) < 0.3
    assert near_a.sum() == 1 and near_b.sum() == 1
    velocities = mean[:, 2:4]
    assert sorted(velocities[:, 1].tolist()) == pytest.approx([-1.0, 1.0], abs=0.25)
    # no swap at the crossing: the track on the southern mover at 0.5 s ends in the north
    north = tr.track_id[int(np.argmin(np.hypot(*(ends - a_end).T)))]
    assert north == on_a


def test_clutter_alone_confirms_nothing_and_tentative_tracks_die():
    sensor = Detections(Detections.Params(clutter=1.0, max_range=10.0))
    sensor.reset(np.random.default_rng(0))
    tr = Tracker(TrackerParams(), radius=0.5, revisit=sensor.revisit())
    for k in range(300):
        t = 0.1 * k
        truth = Truth(t, np.zeros(2), 0.0, np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
        tr.step(t, sensor.scan(truth))
        assert tr.confirmed.sum() == 0 and len(tr.snapshot()) == 0
        assert len(tr) <= 12  # each false alarm's track lives at most confirm_window scans


def test_m_of_n_confirmation_and_deletion_after_coasting():
    p = TrackerParams(confirm_hits=3, confirm_window=5)
    tr = Tracker(p, radius=0.5, revisit=0.1)  # max_coast: 5 revisits = 0.5 s
    seen = [0, 2, 4]  # detected in scans 0, 2 and 4 only: confirmed at scan 4
    for k in range(5):
        tr.step(0.1 * k, detections(0.1 * k, [[0.0, 0.0]] if k in seen else []))
        assert bool(tr.confirmed.any()) == (k == 4), k
    for k in range(5, 11):  # then nothing: coasting until 0.5 s after the last hit
        tr.step(0.1 * k, detections(0.1 * k, []))
        assert len(tr) == (1 if 0.1 * k - 0.4 <= 0.5 + 1e-9 else 0), k
    late = Tracker(p, radius=0.5, revisit=0.1)
    for k in range(5):  # scans 0 and 3: 2 of 5, gone once 3 cannot be reached (scan 4)
        late.step(0.1 * k, detections(0.1 * k, [[0.0, 0.0]] if k in (0, 3) else []))
        assert len(late) == (1 if k < 4 else 0), k


def test_labelled_reports_go_to_the_track_of_their_identity():
    tr = Tracker(TrackerParams(), radius=0.5, revisit=10.0)
    cov = np.broadcast_to(0.01 * np.eye(4), (2, 4, 4)).copy()
    tr.step(
        0.0, Report(0.0, np.array([[0, 0, 1, 0], [0.3, 0, -1, 0]], float), cov, np.array([7, 9]))
    )
    assert tr.confirmed.tolist() == [True, True]  # an identity is no false alarm
    tr.step(1.0, Report(1.0, np.array([[1.0, 0.0, 1.0, 0.0]]), cov[:1], np.array([7])))
    mean, _ = tr.estimates()
    assert tr.ident.tolist() == [7, 9]
    assert mean[0, :2] == pytest.approx([1.0, 0.0], abs=0.01)
    assert mean[1, :2] == pytest.approx([-0.7, 0.0], abs=0.01)  # predicted, not updated


def test_snapshot_radius_is_the_declared_one_grown_by_sigma():
    tr = Tracker(TrackerParams(confirm_hits=1, sigma_margin=2.0), radius=0.5, revisit=1.0)
    tr.step(0.0, Report(0.0, np.zeros((1, 2)), np.array([np.diag([0.09, 0.04])])))
    snap = tr.snapshot()
    assert snap.radii.tolist() == pytest.approx([0.5 + 2.0 * 0.3])
    assert Tracker(TrackerParams(mover_radius=1.5), 0.5, 1.0).radius == 1.5


@pytest.mark.parametrize("model", ["cv", "imm"])
def test_predicted_95_percent_regions_hold_the_filter_s_own_motion(model):
    # futures drawn from the filter's own motion model (a linear-Gaussian chain for cv;
    # for imm, a mover that goes straight with the same noise) fall in the predicted
    # 95 % ellipse about 95 % of the time (cv exactly; the IMM's mixture is wider)
    q = TrackerParams(model=model, confirm_hits=1, accel_noise=0.3)
    tr = Tracker(q, radius=0.5, revisit=1.0)
    cov0 = np.diag([0.01, 0.01, 0.04, 0.04])
    tr.step(0.0, Report(0.0, np.array([[0.0, 0.0, 1.0, 0.0]]), cov0[None]))
    means, covs = predict_tracks(tr, 0.5, 8)
    rng = np.random.default_rng(11)
    n, dt = 4000, 0.05
    x = rng.multivariate_normal(tr.x[0, 0, :4], tr.p[0, 0, :4, :4], size=n)
    hits = {}
    for k in range(1, 81):
        # exact discretisation of white acceleration over dt: position and velocity jointly
        qd = q.accel_noise * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
        noise = rng.multivariate_normal(np.zeros(2), qd, size=(n, 2))  # (n, axis, [p, v])
        x[:, :2] += x[:, 2:] * dt + noise[..., 0]
        x[:, 2:] += noise[..., 1]
        if k % 10 == 0:
            step = k // 10
            got = inside(x[:, :2], means[step, 0][None], covs[step, 0][None])
            hits[step * 0.5] = got.mean()
    for h, share in hits.items():
        if model == "cv":
            assert share == pytest.approx(0.95, abs=0.012), (h, share)  # ~3.5 std errors
        else:
            assert 0.94 <= share <= 1.0, (h, share)
    assert math.isclose(means[8, 0, 0], 4.0, abs_tol=1e-9)


@settings(max_examples=12, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from(["cv", "ct", "imm"]),
    st.integers(0, 12),
    st.floats(0.0, 3.0),
)
def test_any_report_stream_keeps_covariances_symmetric_and_positive(seed, model, movers, clutter):
    rng = np.random.default_rng(seed)
    sensor = Detections(Detections.Params(clutter=clutter, p_detect=0.7, max_range=8.0))
    sensor.reset(rng)
    tr = Tracker(TrackerParams(model=model, max_tracks=20), radius=0.5, revisit=0.1)
    start = rng.uniform(-6, 6, (movers, 2))
    vel = rng.uniform(-2, 2, (movers, 2))
    for k in range(40):
        t = 0.1 * k
        pos = start + vel * t
        tr.step(t, sensor.scan(Truth(t, np.zeros(2), 0.0, pos, vel, np.full(movers, 0.5))))
        assert len(tr) <= 20
        mean, cov = tr.estimates(confirmed_only=False)
        np.testing.assert_allclose(cov, np.swapaxes(cov, -1, -2), atol=1e-9)
        assert (np.linalg.eigvalsh(cov) > -1e-9).all()
        assert np.isfinite(mean).all()
        np.testing.assert_allclose(tr.mu.sum(axis=1), 1.0)
    snap = tr.snapshot()
    assert len(snap) == tr.confirmed.sum() and (snap.radii == 0.5).all()
