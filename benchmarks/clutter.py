"""Closed loop through generated post clutter with usvplan's defaults, by difficulty.

Writes ``--count`` worlds (``usvplan worlds clutter``, seed ``--seed``) into
``--out``, runs them with the batch runner (``usvplan batch``: resumable, so a
second call only reads ``results.csv``) and prints a markdown table by difficulty:
success / collision / timeout / no_path / gave_up rates and the mean of time to
goal over the time at full speed along the shortest hull-feasible path (8-connected
A* on the map inflated by the hull radius only).

PythonRobotics' DWA is not in the table: driving it through the simulator needs
the controller registry (``control/``), which is being built separately.

Run::

    python benchmarks/clutter.py --count 300 --jobs 2 --out /tmp/clutter300
"""

from __future__ import annotations

import argparse
import collections
import statistics
from pathlib import Path

from usvplan.planning import PLANNERS
from usvplan.sim.batch import job_from_path, run_jobs
from usvplan.sim.scenario import Scenario
from usvplan.worlds.io import write_worlds

OUTCOMES = ("reached", "collision", "timeout", "no_path", "gave_up")
ORDER = ("easy", "medium", "hard")


def full_speed_time(sc: Scenario) -> float:
    """[s] along the shortest path the hull fits through, at ``v_max``."""
    grid = sc.grid.inflate(sc.vehicle.robot_radius)
    s = tuple(int(v) for v in grid.world_to_cell(sc.start[:2]))
    g = tuple(int(v) for v in grid.world_to_cell(sc.goal))
    res = PLANNERS.make("astar").plan(grid, s, g)
    return res.length / sc.vehicle.v_max if res.found else float("nan")


def table(rows: list[dict], ideal: dict[str, float]) -> str:
    groups = collections.defaultdict(list)
    for r in rows:
        groups[r["difficulty"]].append(r)
    head = "| difficulty | worlds | " + " | ".join(OUTCOMES) + " | time / full-speed time |"
    lines = [head, "|" + "---|" * (len(OUTCOMES) + 3)]
    for name in (*ORDER, "all"):
        group = rows if name == "all" else groups.get(name, [])
        if not group:
            continue
        n = len(group)
        rates = [sum(r["outcome"] == k for r in group) / n for k in OUTCOMES]
        ratio = [
            r["time_to_goal_s"] / ideal[r["scenario"]] for r in group if r["outcome"] == "reached"
        ]
        mean = f"{statistics.mean(ratio):.2f}" if ratio else "-"
        lines.append(f"| {name} | {n} | " + " | ".join(f"{v:.3f}" for v in rates) + f" | {mean} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", type=Path, required=True, help="folder for worlds and results.csv")
    args = ap.parse_args()
    paths = write_worlds("clutter", args.count, args.seed, args.out)
    jobs = [job_from_path(p) for p in paths]
    rows = run_jobs(jobs, args.jobs, out=args.out / "results.csv", progress=True)
    ideal = {str(p): full_speed_time(Scenario.from_yaml(p)) for p in paths}
    print(f"{args.count} clutter worlds, seed {args.seed}, usvplan defaults:\n")
    print(table(rows, ideal))
    details = collections.Counter(
        r["detail"].split(" (")[0] for r in rows if r["outcome"] != "reached"
    )
    for what, n in details.most_common(5):
        print(f"  {n} x {what}")


if __name__ == "__main__":
    main()
