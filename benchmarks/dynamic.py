"""Arenas of moving discs: usvplan's defaults against the SIPP oracle, by difficulty.

Writes ``--count`` arenas (``usvplan worlds dynamic``, seed ``--seed``) into
``--out``, runs them with the batch runner (``usvplan batch``: resumable) and asks
the SIPP oracle (:func:`usvplan.experiments.oracle.oracle`: true futures, a point at the
vessel's top speed that may wait, on the hull-inflated grid) whether each arena
can be solved at all. Prints a markdown table by difficulty: success / collision /
timeout rates of usvplan's defaults, the oracle's solvable share, the share of the
oracle-solvable arenas usvplan solves and its collision rate on them.

With ``--pythonrobotics PATH`` (its ``dynamic_window_approach.py``, not a
dependency) PythonRobotics' DWA drives the same simulator on the first
``--peer-count`` arenas (``benchmarks/_pythonrobotics.py``; it sees the discs at
their present positions and does not predict) and gets its own table, next to
usvplan's on the same arenas.

The arenas are written with ``planner: {type: sipp, futures: known}``. With
``--futures predicted`` every scenario is run with ``futures: predicted`` instead
(the SIPP plan against the DWA predictor's view of the movers), with ``--route dwa``
without SIPP (the default planner and the DWA's own predictor, the settings of issue
12 parts 1-2: ``prediction_growth: 0.1``, the default safety margin). The changed
scenarios are written next to the arenas (``dynamic_0000.<variant>.yaml``) and
their rows to ``results.<variant>.csv``; ``--first N`` runs the first N arenas only.
``--prediction-error`` prints the percentiles of the arenas' DWA predictor's error
by the prediction's age instead (docs/simulation.md, *predicted* futures).
``--predictor NAME`` sets the arenas' ``dwa.predictor`` for both (the variant is
named ``<futures>.<NAME>``).

``--sensing NAME`` gives the controller only what a sensor reports, through the tracker
(docs/sensing.md): ``perfect`` (every mover's present position and velocity, exact),
``detections`` (positions only, sigma 0.1 m, 10 Hz, range 10 m, all round, no
identities, 95 % detection probability, 0.5 false alarms a scan) or ``ais`` (the
sensor's defaults: class A rates, identities). The movers' futures are never read then:
``--futures`` becomes ``predicted`` (unless ``--route dwa``). The variant's name ends in
``.<NAME>``; the table adds the median wall time per control step (sensor, tracker,
prediction, planning, DWA and physics together).

Run::

    python benchmarks/dynamic.py --count 120 --jobs 2 --out /tmp/dynamic120
    python benchmarks/dynamic.py --count 40 --jobs 1 --futures predicted --out /tmp/dynamic40
"""

from __future__ import annotations

import argparse
import collections
import statistics
from pathlib import Path

import yaml

from usvplan._yaml import read_yaml_file
from usvplan.experiments.oracle import oracle
from usvplan.sim.batch import job_from_path, run_jobs
from usvplan.sim.scenario import Scenario
from usvplan.worlds.io import write_worlds

ORDER = ("easy", "medium", "hard")


def table(rows: list[dict], solvable: dict[str, bool]) -> str:
    groups = collections.defaultdict(list)
    for r in rows:
        groups[r["difficulty"]].append(r)
    head = (
        "| difficulty | arenas | success | collision | timeout | other | oracle solvable "
        "| usvplan solves of those | collision on those |"
    )
    lines = [head, "|---|---|---|---|---|---|---|---|---|"]
    for name in (*ORDER, "all"):
        group = rows if name == "all" else groups.get(name, [])
        if not group:
            continue
        n = len(group)

        def rate(rs: list[dict], kind: str) -> float:
            return sum(r["outcome"] == kind for r in rs) / len(rs) if rs else float("nan")

        other = 1.0 - sum(rate(group, k) for k in ("reached", "collision", "timeout"))
        ok = [r for r in group if solvable[r["scenario"]]]
        lines.append(
            f"| {name} | {n} | {rate(group, 'reached'):.3f} | {rate(group, 'collision'):.3f} "
            f"| {rate(group, 'timeout'):.3f} | {other:.3f} | {len(ok) / n:.3f} "
            f"| {rate(ok, 'reached'):.3f} | {rate(ok, 'collision'):.3f} |"
        )
    return "\n".join(lines)


SENSING = {
    "perfect": {"type": "perfect"},
    "detections": {"type": "detections", "sigma": 0.1, "rate": 10.0, "max_range": 10.0},
    "ais": {"type": "ais"},
}
"""What ``--sensing NAME`` gives the controller (docs/sensing.md)."""


def variant(
    paths: list[Path],
    futures: str,
    route: str,
    predictor: str | None = None,
    sensing: str | None = None,
) -> tuple[list[Path], str]:
    """The arenas' scenarios as run by ``--futures`` / ``--route`` / ``--predictor`` /
    ``--sensing`` (written beside them)."""
    if futures == "known" and route == "sipp" and predictor is None and sensing is None:
        return paths, "results.csv"
    name = ("dwa" if route == "dwa" else futures) + (f".{predictor}" if predictor else "")
    name += f".{sensing}" if sensing else ""
    out = []
    for p in paths:
        data = dict(read_yaml_file(p))
        if route == "dwa":
            data.pop("planner", None)
            dwa = {k: v for k, v in data.get("dwa", {}).items() if k != "safety_margin"}
            data["dwa"] = {**dwa, "prediction_growth": 0.1}
        else:
            data["planner"] = {**data["planner"], "futures": futures}
        if predictor:
            data["dwa"] = {**data.get("dwa", {}), "predictor": predictor}
        if sensing:
            data["sensing"] = SENSING[sensing]
        q = p.with_suffix(f".{name}.yaml")
        q.write_text(yaml.safe_dump(data, sort_keys=False))
        out.append(q)
    return out, f"results.{name}.csv"


def step_times(rows: list[dict], control_dt: float) -> str:
    """Median wall time per control step [ms] by difficulty (the whole loop)."""
    groups = collections.defaultdict(list)
    for r in rows:
        steps = float(r["time_s"]) / control_dt
        if steps > 0:
            per = float(r["wall_time_s"]) / steps
            groups[r["difficulty"]].append(per)
            groups["all"].append(per)
    cells = [f"{k} {statistics.median(groups[k]) * 1e3:.1f}" for k in (*ORDER, "all") if groups[k]]
    return "wall per control step, median [ms]: " + ", ".join(cells)


def prediction_error(paths: list[Path], name: str = "constant_turn") -> str:
    """Percentiles of the predictor's error [m] by age on the arenas' true tracks: fed
    every 0.1 s for 60 s (exact positions and velocities), asked every 2 s."""
    import numpy as np

    from usvplan.prediction.predictors import PREDICTORS
    from usvplan.snapshot import ObstacleSnapshot

    ages = np.array([1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0])
    errors = []
    for p in paths:
        obs = Scenario.from_yaml(p).obstacles
        pred = PREDICTORS.make(name, where="predictor")
        radii = np.array([o.radius for o in obs])
        for step in range(600):
            t = 0.1 * step
            pos = np.stack([o.position(np.array([t]))[0] for o in obs])
            vel = np.stack([o.velocity(t) for o in obs])
            snap = ObstacleSnapshot(pos, vel, radii, t=t)
            pred.observe(snap)
            if step % 20 == 10 and step > 20:
                guess = pred.predict(snap, 1.0, int(ages[-1]))[ages.astype(int)]
                true = np.stack([o.position(t + ages) for o in obs], axis=1)
                errors.append(np.hypot(*np.moveaxis(guess - true, -1, 0)))
    err = np.concatenate(errors, axis=1)
    head = "| age [s] | " + " | ".join(f"{a:g}" for a in ages) + " |"
    lines = [head, "|---|" + "---|" * len(ages)]
    for q in (50, 90, 99):
        row = np.percentile(err, q, axis=1)
        lines.append(f"| p{q} [m] | " + " | ".join(f"{v:.2f}" for v in row) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=120)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", type=Path, required=True, help="folder for arenas and results.csv")
    ap.add_argument("--pythonrobotics", type=Path, help="path of dynamic_window_approach.py")
    ap.add_argument("--peer-count", type=int, help="arenas the peer runs (default: all)")
    ap.add_argument("--futures", choices=("known", "predicted"), default="known",
                    help="planner.futures of the SIPP route")  # fmt: skip
    ap.add_argument("--route", choices=("sipp", "dwa"), default="sipp",
                    help="sipp: the timed route; dwa: no SIPP")  # fmt: skip
    ap.add_argument("--first", type=int, help="run the first N arenas only")
    ap.add_argument("--prediction-error", action="store_true",
                    help="only print the DWA predictor's error by age on the arenas")  # fmt: skip
    ap.add_argument("--predictor", help="the arenas' dwa.predictor (default: theirs)")
    ap.add_argument("--sensing", choices=tuple(SENSING),
                    help="what the controller is told (futures: predicted)")  # fmt: skip
    args = ap.parse_args()
    if args.sensing and args.route == "sipp":
        args.futures = "predicted"  # a sensor reports no future
    paths = write_worlds("dynamic", args.count, args.seed, args.out)[: args.first]
    if args.prediction_error:
        name = args.predictor or Scenario.from_yaml(paths[0]).dwa.predictor
        print(f"{name} on {len(paths)} arenas:\n")
        print(prediction_error(paths, name))
        return
    runs, csv_name = variant(paths, args.futures, args.route, args.predictor, args.sensing)
    rows = run_jobs([job_from_path(p) for p in runs], args.jobs, out=args.out / csv_name,
                    progress=True)  # fmt: skip
    solvable, times = {}, []
    for p, q in zip(paths, runs, strict=True):
        plan = oracle(Scenario.from_yaml(p))
        solvable[str(p)] = solvable[str(q)] = plan.found
        times.append(plan.planning_time_s)
    what = "the DWA with its predictor" if args.route == "dwa" else f"SIPP, {args.futures} futures"
    what += f", sensing {args.sensing}" if args.sensing else ""
    print(f"{len(paths)} arenas, seed {args.seed}, {what} vs the SIPP oracle:\n")
    print(table(rows, solvable))
    if args.sensing:
        print("\n" + step_times(rows, Scenario.from_yaml(runs[0]).settings.control_dt))
    print(f"\noracle: median {statistics.median(times) * 1e3:.0f} ms per arena")
    if args.pythonrobotics:  # PythonRobotics' DWA on the same arenas: benchmarks/_pythonrobotics.py
        from _pythonrobotics import run_peer

        some = paths[: args.peer_count or len(paths)]
        peer = run_peer(some, args.pythonrobotics, args.jobs, args.out / "pythonrobotics.csv")
        same = rows[: len(some)]
        for who, got in (("PythonRobotics' DWA", peer), ("usvplan on the same arenas", same)):
            print(f"\n{who}, {len(some)} arenas:\n")
            print(table(got, solvable).replace("usvplan solves", "solved"))


if __name__ == "__main__":
    main()
