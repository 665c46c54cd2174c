"""Are the tracks' predicted 95 % regions right? Coverage at 1, 2, 4 and 8 s ahead.

For each motion model of the tracker (``cv``, ``ct``, ``imm``) the tracker is fed a
sensor's reports, and every ``--ask`` seconds each confirmed track is predicted
(:func:`usvplan.tracking.prediction.predict_tracks`: the filter's own model run
forward) 1, 2, 4 and 8 s ahead. A prediction counts as covering when the mover's
true position then lies in the predicted 95 % ellipse (Mahalanobis distance squared
at most 5.991); a calibrated prediction covers 95 % of the time. Printed per sensor
and model: the coverage and the median error [m] of the predicted mean.

* generated arenas (``usvplan worlds dynamic``, seed ``--seed``): the sensor sits
  at the arena's centre, facing east, for 60 s; ``detections`` as in the issue
  (sigma 0.1 m, 10 Hz, range 10 m, all round, no identities, detection probability
  0.95, 0.5 false alarms a scan) and ``ais`` (defaults of the sensor: class A
  rates, 0.1 m, 10 % lost). A track is scored against the true mover nearest to it
  (within 1 m; only for scoring).
* AIS traffic (``../shared/data/ais/marinecadastre_2022-01-03``, the four harbours,
  the vessels that move faster than 1 kn): the truth is each vessel's track through
  its real reports (linear in between, 25 min); the ``ais`` sensor reports on it at
  the class A rates with 5 m of position noise; every 0.5 s. And "real reports":
  the tracker fed the real reports themselves (position, SOG and COG as recorded,
  assumed 5 m / 0.1 m/s / 1 deg of noise), each prediction scored at the vessel's
  next real report (61-150 s later: the file keeps a report a minute or so). Both
  with the tracker's defaults (set for the arenas' discs, which turn at up to 4
  rad/s) and with ship noise (``accel_noise`` 0.01 m^2/s^3, ``turn_noise`` 1e-5
  rad^2/s^3).

Run::

    python benchmarks/prediction_calibration.py --count 20 --out /tmp/calib
"""

from __future__ import annotations

import argparse
import itertools
import math
from pathlib import Path

import numpy as np

from usvplan.sensing import SENSORS
from usvplan.sensing.base import Report, Truth
from usvplan.sim.obstacles import ObstacleSet
from usvplan.sim.scenario import Scenario
from usvplan.tracking.prediction import inside, predict_tracks
from usvplan.tracking.tracker import Tracker, TrackerParams

HORIZONS = (1.0, 2.0, 4.0, 8.0)
MODELS = ("cv", "ct", "imm")
AIS_DIR = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "ais"
SHIP = {"accel_noise": 0.01, "turn_noise": 1e-5}
"""Tracker noise for ships (the defaults are for the arenas' agile discs)."""
HARBOURS = ("san_francisco_bay", "new_york_harbor", "houston_galveston", "puget_sound")


class Score:
    """Coverage and errors per horizon."""

    def __init__(self, horizons: tuple[float, ...] = HORIZONS) -> None:
        self.hits = {h: [] for h in horizons}
        self.err = {h: [] for h in horizons}

    def add(self, h: float, truth: np.ndarray, mean: np.ndarray, cov: np.ndarray) -> None:
        self.hits[h].extend(inside(truth, mean, cov).tolist())
        self.err[h].extend(np.hypot(*(truth - mean).T).tolist())

    def row(self, label: str) -> str:
        cov = " | ".join(f"{np.mean(v):.3f}" if v else "-" for v in self.hits.values())
        err = " | ".join(f"{np.median(v):.2f}" if v else "-" for v in self.err.values())
        n = len(next(iter(self.hits.values())))
        return f"| {label} | {n} | {cov} | {err} |"


def run_sensor(obstacles, sensor_spec, params, own, dt, duration, ask, score, labelled) -> None:
    """Feed a tracker the sensor's reports on ``obstacles`` and score its predictions."""
    obs = ObstacleSet(obstacles)
    sensor = SENSORS.make(sensor_spec)
    sensor.reset(np.random.default_rng(0))
    radius = float(obs.radii.max())
    tracker = Tracker(params, radius, sensor.revisit())
    steps = round(duration / dt)
    every = round(ask / dt)
    for k in range(steps):
        t = k * dt
        snap = obs.snapshot(t)
        truth = Truth(t, own, 0.0, snap.positions, snap.velocities, snap.radii)
        tracker.step(t, sensor.scan(truth))
        if k % every or t < 10.0 or not tracker.confirmed.any():
            continue
        n = round(max(HORIZONS) / 1.0)
        means, covs = predict_tracks(tracker, 1.0, n)
        present = means[0]
        if labelled:
            who = tracker.ident[tracker.confirmed]
            ok = who >= 0
        else:  # the true mover nearest to each track, for scoring only
            d = np.hypot(*(present[:, None, :] - snap.positions[None]).transpose(2, 0, 1))
            who = d.argmin(axis=1)
            ok = d[np.arange(len(who)), who] < 1.0
        for h in HORIZONS:
            future = obs.positions(t + h)[who[ok]]
            score.add(h, future, means[round(h), ok], covs[round(h), ok])


def arenas(count: int, seed: int, out: Path) -> list:
    from usvplan.worlds.io import write_worlds

    return [Scenario.from_yaml(p).obstacles for p in write_worlds("dynamic", count, seed, out)]


def harbours() -> list:
    """The moving vessels of each harbour file, as obstacles in a local frame [m]."""
    from usvplan.geo import LocalFrame
    from usvplan.sim.obstacles import MovingObstacle
    from usvplan.traffic.ais import read_marinecadastre, tracks_to_obstacles

    out = []
    for name in HARBOURS:
        tracks = read_marinecadastre(AIS_DIR / "marinecadastre_2022-01-03" / f"{name}.csv")
        frame = LocalFrame(float(np.mean(tracks[0].lat)), float(np.mean(tracks[0].lon)))
        specs = tracks_to_obstacles(tracks, frame, min_speed=0.5144)
        obstacles = [
            MovingObstacle.from_samples(o["trajectory"], radius=o["radius"]) for o in specs
        ]
        out.append((name, tracks, frame, obstacles))
    return out


def real_reports(tracks, frame, params: TrackerParams, score: Score, gaps: list) -> None:
    """The tracker fed the recorded reports; each prediction scored at the next report."""
    from usvplan.traffic.ais import KNOT

    moving = [tr for tr in tracks if tr.max_speed > KNOT and len(tr.time) > 2]
    rows = []
    for i, tr in enumerate(moving):
        x, y = frame.to_local(tr.lat, tr.lon)
        for k in range(len(tr.time)):
            if np.isfinite(tr.speed[k]) and np.isfinite(tr.course[k]):
                v = tr.speed[k] * np.array([math.cos(tr.course[k]), math.sin(tr.course[k])])
                rows.append((float(tr.time[k]), i, x[k], y[k], v[0], v[1]))
    rows.sort()
    t0 = rows[0][0]
    cov = np.diag([25.0, 25.0, 0.01, 0.01])
    tracker = Tracker(params, 10.0, 150.0)
    next_of = {}
    for j, row in enumerate(rows):  # the next report of the same vessel
        next_of.setdefault(row[1], []).append(j)
    following = {}
    for idx in next_of.values():
        for a, b in itertools.pairwise(idx):
            following[a] = b
    for j, (t, i, x, y, vx, vy) in enumerate(rows):
        rep = Report(t - t0, np.array([[x, y, vx, vy]]), cov[None], np.array([i]))
        tracker.step(t - t0, rep)
        if j not in following:
            continue
        nxt = rows[following[j]]
        h = nxt[0] - t
        gaps.append(h)
        means, covs = predict_tracks(tracker, h, 1)
        k = int(np.flatnonzero(tracker.ident[tracker.confirmed] == i)[0])
        score.add("next", np.array([[nxt[2], nxt[3]]]), means[1, k : k + 1], covs[1, k : k + 1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=20, help="generated arenas")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--ask", type=float, default=1.0, help="seconds between predictions")
    ap.add_argument("--out", type=Path, required=True, help="folder for the arenas")
    ap.add_argument("--no-ais", action="store_true", help="skip the AIS traffic")
    args = ap.parse_args()
    head = (
        "| sensor, model | predictions | covered at 1 s | 2 s | 4 s | 8 s "
        "| median error [m] at 1 s | 2 s | 4 s | 8 s |"
    )
    lines = [head, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    worlds = arenas(args.count, args.seed, args.out)
    own = np.array([11.0, 11.0])
    sensors = {
        "detections": ({"type": "detections", "sigma": 0.1, "rate": 10, "max_range": 10}, False),
        "ais": ({"type": "ais"}, True),
    }
    for name, (spec, labelled) in sensors.items():
        for model in MODELS:
            score = Score()
            for obstacles in worlds:
                params = TrackerParams(model=model)
                run_sensor(obstacles, spec, params, own, 0.1, 60.0, args.ask, score, labelled)
            lines.append(score.row(f"arenas ({len(worlds)}), {name}, {model}"))
            print(lines[-1], flush=True)
    if not args.no_ais and AIS_DIR.is_dir():
        ports = harbours()
        tuned = [(m, "", {}) for m in MODELS] + [(m, ", ship noise", SHIP) for m in MODELS]
        for model, label, extra in tuned:
            score = Score()
            params = TrackerParams(model=model, **extra)
            for _, _, _, obstacles in ports:
                spec = {"type": "ais", "sigma": 5.0}
                run_sensor(obstacles, spec, params, np.zeros(2), 0.5, 1500.0, 10.0, score, True)
            lines.append(score.row(f"AIS traffic (4 harbours), ais on the tracks, {model}{label}"))
            print(lines[-1], flush=True)
        lines += ["", "| real reports, model | predictions | covered | median error [m] |"]
        lines.append("|---|---:|---:|---:|")
        for model, label, extra in tuned:
            score, gaps = Score(("next",)), []
            params = TrackerParams(model=model, **extra)
            for _, tracks, frame, _ in ports:
                real_reports(tracks, frame, params, score, gaps)
            lines.append(score.row(f"AIS traffic (4 harbours), {model}{label}, next report"))
            print(lines[-1], f"(horizons: median {np.median(gaps):.0f} s)", flush=True)
    print("\n" + "\n".join(lines))


if __name__ == "__main__":
    main()
