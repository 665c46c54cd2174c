"""The same figures from two source trees, run alternately: did a change alter results or speed?

Run::

    git worktree add --detach /tmp/before <commit>
    python benchmarks/before_after.py --before /tmp/before/src [--rounds 3] [--quick]

Each figure is computed by a child process of this script with ``PYTHONPATH`` set to
one tree (``--after`` defaults to this checkout's ``src``), the two trees alternating
figure by figure and round by round, so a change of machine load hits both alike. What
each configuration is told is what the shipped scenarios and generators give it (the
paper case's movers are known discs at constant velocity; the clutter worlds are static;
the dynamic arenas run ``planner: sipp`` with the movers' tracks known, the labelled upper
bound of docs/worlds.md; the Imazu ships are seen as they are, no noise). Outcome figures
must be identical between runs of one tree (they are deterministic); timings are medians
over the rounds. The table says ``same`` when every outcome figure matches.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ("paper", "clutter", "arenas", "imazu", "montecarlo", "kernels")


def _paper() -> dict:
    import usvplan

    s = usvplan.simulate(ROOT / "scenarios" / "paper_dynamic.yaml").summary()
    keys = ("outcome", "time_s", "driven_length_m", "min_dist_static_m", "min_dist_moving_m")
    return {k: s[k] for k in keys}


def _batch(kind: str, count: int, seed: int) -> dict:
    import collections

    from usvplan.sim.batch import job_from_path, run_jobs
    from usvplan.worlds.io import write_worlds

    with tempfile.TemporaryDirectory() as tmp:
        paths = write_worlds(kind, count, seed, Path(tmp) / "w")
        rows = run_jobs([job_from_path(p) for p in paths], 1, out=Path(tmp) / "r.csv")
    outcomes = collections.Counter(r["outcome"] for r in rows)
    times = [float(r["time_to_goal_s"]) for r in rows if r["outcome"] == "reached"]
    return {**dict(sorted(outcomes.items())), "mean_time_s": round(statistics.fmean(times), 3)}


def _imazu(quick: bool) -> dict:
    from usvplan.experiments.imazu import run_case

    cases = range(1, 8) if quick else range(1, 23)
    rows = [run_case(c, colregs=True) for c in cases]
    return {
        "compliant": sum(r["compliant"] for r in rows),
        "cases": len(rows),
        "least_distance_m": min(r["min_distance_m"] for r in rows),
    }


def _montecarlo(runs: int) -> dict:
    import collections

    import numpy as np

    from usvplan.maps.io import load_map
    from usvplan.sim.montecarlo import SMALL_ROBOT, run_batch

    # a ROS map of the shared data (../shared/data; USVPLAN_BENCH_MAP names another)
    default = ROOT.parent / "shared" / "data" / "rosmaps" / "nav2" / "depot.yaml"
    grid = load_map(os.environ.get("USVPLAN_BENCH_MAP", default))
    rows = run_batch(grid, SMALL_ROBOT, runs, np.random.default_rng(3))
    return dict(sorted(collections.Counter(r["outcome"] for r in rows).items()))


def _kernels() -> dict:
    import numpy as np

    import usvplan
    from usvplan.control.dwa import DWA, DWAParams
    from usvplan.maps.grid import GridMap
    from usvplan.snapshot import ObstacleSnapshot
    from usvplan.vehicle.model import State, VehicleParams

    rng = np.random.default_rng(1)
    occ = rng.random((512, 512)) < 0.2
    occ[0, 0] = occ[511, 511] = False
    grid = GridMap(occ)
    free = np.argwhere(~occ)
    pairs = [
        (tuple(free[i][::-1]), tuple(free[j][::-1])) for i, j in rng.integers(0, len(free), (12, 2))
    ]
    out = {}
    for name in ("astar", "jps", "theta_star"):
        usvplan.plan(grid, pairs[0][0], pairs[0][1], planner=name)  # compile or load
        ts = []
        for s, g in pairs:
            t0 = time.perf_counter()
            usvplan.plan(grid, s, g, planner=name)
            ts.append(time.perf_counter() - t0)
        out[f"{name}_ms"] = statistics.median(ts) * 1e3
    occ = np.zeros((200, 200), bool)
    occ[rng.integers(0, 200, 300), rng.integers(0, 200, 300)] = True
    dwa = DWA(DWAParams(), VehicleParams(robot_radius=0.2, v_max=0.5), GridMap(occ, resolution=0.1),
              control_period=0.1)  # fmt: skip
    dwa.reset(np.array([[1.0, 10.0], [19.0, 10.0]]))
    snap = ObstacleSnapshot(
        rng.uniform(2, 18, (10, 2)), rng.uniform(-1, 1, (10, 2)), np.full(10, 0.5)
    )
    state = State(1.0, 10.0, 0.0, 0.3)
    dwa.compute(state, snap, 0.0)
    ts = []
    for k in range(60):
        t0 = time.perf_counter()
        dwa.compute(state, snap, 0.1 * k)
        ts.append(time.perf_counter() - t0)
    out["dwa_compute_ms"] = statistics.median(ts) * 1e3
    return out


def child(figure: str, quick: bool) -> dict:
    """One figure, computed with the tree on ``sys.path``."""
    if figure == "paper":
        return _paper()
    if figure == "clutter":
        return _batch("clutter", 10 if quick else 40, 900)
    if figure == "arenas":
        return _batch("dynamic", 6 if quick else 20, 900)
    if figure == "imazu":
        return _imazu(quick)
    if figure == "montecarlo":
        return _montecarlo(6 if quick else 20)
    return _kernels()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, required=True, help="the other tree's src folder")
    ap.add_argument("--after", type=Path, default=ROOT / "src", help="default: this checkout")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the timed figures")
    ap.add_argument("--figures", default=",".join(FIGURES), help="comma-separated subset")
    ap.add_argument("--quick", action="store_true", help="fewer worlds, cases and runs")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.quick)))
        return
    trees = {"before": args.before.resolve(), "after": args.after.resolve()}
    results: dict[str, dict[str, list[dict]]] = {}
    for figure in args.figures.split(","):
        rounds = args.rounds if figure == "kernels" else 1
        for _ in range(rounds):
            for side, src in trees.items():
                env = {**os.environ, "PYTHONPATH": str(src)}
                cmd = [sys.executable, __file__, "--before", str(src), "--child", figure]
                cmd += ["--quick"] if args.quick else []
                done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
                if done.returncode:
                    raise SystemExit(f"{figure} ({side}) failed:\n{done.stderr[-2000:]}")
                got = json.loads(done.stdout.strip().splitlines()[-1])
                results.setdefault(figure, {}).setdefault(side, []).append(got)
                print(f"{figure:10s} {side:6s} {got}", file=sys.stderr, flush=True)
    print("| figure | before | after | |")
    print("|---|---|---|---|")
    for figure, sides in results.items():
        if figure == "kernels":
            for key in sides["before"][0]:
                b = statistics.median(r[key] for r in sides["before"])
                a = statistics.median(r[key] for r in sides["after"])
                n = len(sides["before"])
                print(f"| {key} (median of {n}) | {b:.2f} | {a:.2f} | x{a / b:.2f} |")
            continue
        b, a = sides["before"][0], sides["after"][0]
        print(f"| {figure} | {b} | {a} | {'same' if a == b else 'CHANGED'} |")


if __name__ == "__main__":
    main()
