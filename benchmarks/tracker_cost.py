"""Cost of one tracking step with 25 targets: usvplan's vectorised IMM against filterpy
and Stone Soup, interleaved in one process (medians over the steps, and ratios).

25 discs loop on circles (radius 2-8 m, 0.5-2 m/s, an arena of 22 m) and are seen by
a position sensor every 0.1 s (sigma 0.1 m, every target detected, no clutter). Per
step and per variant: the predict and update of all 25 targets (association given,
"filter") and, separately, the association of 25 detections to 25 tracks ("GNN").

* usvplan ``imm`` / ``cv``: :func:`usvplan.tracking.filters.imm_predict` and
  ``imm_update`` on all tracks at once (the IMM of constant velocity and coordinated
  turn with the turn rate in the state, an EKF); "full" is :meth:`Tracker.step` (GNN,
  update, births, confirmation);
* filterpy 1.4: one ``KalmanFilter`` (constant velocity) per target, and one
  ``IMMEstimator`` per target of three linear filters (constant velocity, turns at
  +-0.3 rad/s: filterpy's IMM needs filters of one linear form, so the turn rate
  cannot be estimated);
* usvplan's whole perception step as the simulator runs it: the ``detections``
  sensor at the arena's centre (range 15.6 m: all of it; occlusion by the discs,
  95 % detection probability, 0.5 false alarms a scan), the IMM tracker, the
  snapshot (what the simulator runs each control step); and, apart, the tracks'
  predicted means and covariances 3 s ahead (``predict_tracks``: calibration, not yet
  used by the controller);
* Stone Soup: ``KalmanPredictor``/``KalmanUpdater`` with ``ConstantVelocity`` and
  ``ExtendedKalmanPredictor``/``ExtendedKalmanUpdater`` with the nonlinear
  ``ConstantTurn`` per target; its association ``GNNWith2DAssignment`` with a
  ``DistanceHypothesiser`` (Mahalanobis).

Run::

    python benchmarks/tracker_cost.py --steps 200
"""

from __future__ import annotations

import argparse
import datetime
import math
import statistics
import time

import numpy as np

from usvplan.sensing.base import Report, Truth
from usvplan.sensing.models import Detections
from usvplan.tracking import filters
from usvplan.tracking.prediction import predict_tracks
from usvplan.tracking.tracker import Tracker, TrackerParams

N, DT, SIGMA = 25, 0.1, 0.1


def truth(rng: np.random.Generator, steps: int) -> np.ndarray:
    """Positions (steps, N, 2) of N discs on circles."""
    r = rng.uniform(2.0, 8.0, N)
    w = rng.uniform(0.5, 2.0, N) / r * rng.choice([-1.0, 1.0], N)
    c = rng.uniform(9.0, 13.0, (N, 2))
    ph = rng.uniform(0.0, 2.0 * math.pi, N)
    t = DT * np.arange(steps)[:, None]
    return c + r[:, None] * np.stack([np.cos(w * t + ph), np.sin(w * t + ph)], axis=-1)


def q_cv(q: float) -> np.ndarray:
    block = np.array([[DT**3 / 3, DT**2 / 2], [DT**2 / 2, DT]]) * q
    out = np.zeros((4, 4))
    out[np.ix_([0, 2], [0, 2])] = block  # filterpy's state: [x, vx, y, vy]
    out[np.ix_([1, 3], [1, 3])] = block
    return out


def filterpy_kfs(z0: np.ndarray, turn: float | None = None) -> list:
    from filterpy.kalman import KalmanFilter

    out = []
    for z in z0:
        kf = KalmanFilter(dim_x=4, dim_z=2)
        kf.x = np.array([z[0], 0.0, z[1], 0.0])
        kf.P = np.diag([SIGMA**2, 4.0, SIGMA**2, 4.0])
        if turn is None:
            kf.F = np.array([[1, DT, 0, 0], [0, 1, 0, 0], [0, 0, 1, DT], [0, 0, 0, 1]], float)
        else:  # a linear filter turning at a fixed rate
            s, c = math.sin(turn * DT), math.cos(turn * DT)
            a, b = s / turn, (1 - c) / turn
            kf.F = np.array([[1, a, 0, -b], [0, c, 0, -s], [0, b, 1, a], [0, s, 0, c]])
        kf.H = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
        kf.R = SIGMA**2 * np.eye(2)
        kf.Q = q_cv(0.5)
        out.append(kf)
    return out


def filterpy_imms(z0: np.ndarray) -> list:
    from filterpy.kalman import IMMEstimator

    banks = [filterpy_kfs(z0), filterpy_kfs(z0, 0.3), filterpy_kfs(z0, -0.3)]
    trans = np.full((3, 3), 0.01) + 0.97 * np.eye(3)
    return [IMMEstimator([b[i] for b in banks], np.ones(3) / 3, trans) for i in range(N)]


class StoneSoup:
    """Stone Soup's filters per target and its GNN."""

    def __init__(self, z0: np.ndarray, turn: bool) -> None:
        from stonesoup.models.measurement.linear import LinearGaussian
        from stonesoup.models.transition.linear import (
            CombinedLinearGaussianTransitionModel,
            ConstantVelocity,
        )
        from stonesoup.models.transition.nonlinear import ConstantTurn
        from stonesoup.predictor.kalman import ExtendedKalmanPredictor, KalmanPredictor
        from stonesoup.types.state import GaussianState
        from stonesoup.updater.kalman import ExtendedKalmanUpdater, KalmanUpdater

        self.t0 = datetime.datetime(2026, 1, 1)
        dim = 5 if turn else 4
        self.mm = LinearGaussian(ndim_state=dim, mapping=(0, 2), noise_covar=SIGMA**2 * np.eye(2))
        if turn:
            tm = ConstantTurn(linear_noise_coeffs=np.array([0.5, 0.5]), turn_noise_coeff=0.05)
            self.predictor, self.updater = (
                ExtendedKalmanPredictor(tm),
                ExtendedKalmanUpdater(self.mm),
            )
        else:
            tm = CombinedLinearGaussianTransitionModel(
                [ConstantVelocity(0.5), ConstantVelocity(0.5)]
            )
            self.predictor, self.updater = KalmanPredictor(tm), KalmanUpdater(self.mm)
        p0 = np.diag([SIGMA**2, 4.0, SIGMA**2, 4.0, 0.25][:dim])
        self.states = [
            GaussianState(np.array([z[0], 0.0, z[1], 0.0, 0.0][:dim]), p0, timestamp=self.t0)
            for z in z0
        ]

    def step(self, k: int, z: np.ndarray) -> None:
        from stonesoup.types.detection import Detection
        from stonesoup.types.hypothesis import SingleHypothesis

        when = self.t0 + datetime.timedelta(seconds=k * DT)
        for i, s in enumerate(self.states):
            pred = self.predictor.predict(s, timestamp=when)
            det = Detection(z[i], timestamp=when, measurement_model=self.mm)
            self.states[i] = self.updater.update(SingleHypothesis(pred, det))

    def gnn(self, k: int, z: np.ndarray) -> object:
        from stonesoup.dataassociator.neighbour import GNNWith2DAssignment
        from stonesoup.hypothesiser.distance import DistanceHypothesiser
        from stonesoup.measures import Mahalanobis
        from stonesoup.types.detection import Detection
        from stonesoup.types.track import Track

        when = self.t0 + datetime.timedelta(seconds=k * DT)
        hyp = DistanceHypothesiser(self.predictor, self.updater, Mahalanobis(), missed_distance=5)
        tracks = {Track([s]) for s in self.states}
        dets = {Detection(zz, timestamp=when, measurement_model=self.mm) for zz in z}
        return GNNWith2DAssignment(hyp).associate(tracks, dets, when)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    pos = truth(rng, args.steps + 1)
    meas = pos + rng.normal(0.0, SIGMA, pos.shape)
    r = np.broadcast_to(SIGMA**2 * np.eye(2), (N, 2, 2)).copy()
    ours = {}
    for model in ("imm", "cv"):
        tr = Tracker(TrackerParams(model=model, confirm_hits=1), 0.5, DT)
        tr.step(0.0, Report(0.0, meas[0], r))
        ours[model] = tr
    full = Tracker(TrackerParams(), 0.5, DT)
    sensor = Detections(Detections.Params(sigma=SIGMA, max_range=15.6))  # clutter, occlusion
    sensor.reset(np.random.default_rng(args.seed))
    sensed = Tracker(TrackerParams(), 0.5, DT)
    vel = np.gradient(pos, DT, axis=0)

    def sense_and_track(k: int) -> None:
        truth = Truth(k * DT, np.array([11.0, 11.0]), 0.0, pos[k], vel[k], np.full(N, 0.5))
        sensed.step(k * DT, sensor.scan(truth))
        sensed.snapshot()

    fp_kf, fp_imm = filterpy_kfs(meas[0]), filterpy_imms(meas[0])
    ss_cv, ss_ct = StoneSoup(meas[0], False), StoneSoup(meas[0], True)

    def ours_filter(model: str, k: int) -> None:
        tr = ours[model]
        q = tr.params
        noise = (q.accel_noise, q.turn_noise, q.switch_rate)
        x, p, mu = filters.imm_predict(tr.x, tr.p, tr.mu, DT, tr.models, noise)
        tr.x, tr.p, tr.mu = filters.imm_update(x, p, mu, meas[k], r)

    def fp_step(bank: list, k: int) -> None:
        for f, z in zip(bank, meas[k], strict=True):
            f.predict()
            f.update(z)

    variants = {
        "usvplan imm, filter": lambda k: ours_filter("imm", k),
        "usvplan cv, filter": lambda k: ours_filter("cv", k),
        "usvplan imm, full step (GNN, update, births)": lambda k: full.step(
            k * DT, Report(k * DT, meas[k][rng.permutation(N)], r)
        ),
        "usvplan GNN alone": lambda k: ours["imm"]._associate(Report(k * DT, meas[k], r)),
        "usvplan detections sensor + imm tracker + snapshot (the closed loop's step)": (
            sense_and_track
        ),
        "usvplan predict_tracks, 3 s in 12 steps (mean + covariance)": lambda k: predict_tracks(
            sensed, 0.25, 12
        ),
        "filterpy KalmanFilter cv x25, filter": lambda k: fp_step(fp_kf, k),
        "filterpy IMMEstimator (cv, +-0.3 rad/s) x25, filter": lambda k: fp_step(fp_imm, k),
        "Stone Soup Kalman cv x25, filter": lambda k: ss_cv.step(k, meas[k]),
        "Stone Soup EKF ConstantTurn x25, filter": lambda k: ss_ct.step(k, meas[k]),
        "Stone Soup GNNWith2DAssignment alone": lambda k: ss_cv.gnn(k, meas[k]),
    }
    times: dict[str, list[float]] = {name: [] for name in variants}
    names = list(variants)
    for k in range(1, args.steps + 1):
        for name in names[k % len(names) :] + names[: k % len(names)]:  # rotate the order
            t0 = time.perf_counter()
            variants[name](k)
            times[name].append(time.perf_counter() - t0)
    base = statistics.median(times["usvplan imm, filter"])
    print(f"{N} targets, {args.steps} steps of {DT} s, medians per step:\n")
    print("| variant | median [ms] | p90 [ms] | / usvplan imm filter |")
    print("|---|---:|---:|---:|")
    for name in names:
        med = statistics.median(times[name])
        p90 = float(np.percentile(times[name], 90))
        print(f"| {name} | {med * 1e3:.3f} | {p90 * 1e3:.3f} | {med / base:.1f} |")
    err = np.hypot(*(full.estimates()[0][:, :2] - pos[-1][:, None]).transpose(2, 0, 1)).min(1)
    print(f"\nfull tracker: {len(full)} tracks, {full.confirmed.sum()} confirmed, "
          f"median position error {np.median(err):.3f} m")  # fmt: skip


if __name__ == "__main__":
    main()
