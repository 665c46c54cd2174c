"""Closed loop through generated post clutter with usvplan's defaults, by difficulty.

Writes ``--count`` worlds (``usvplan worlds clutter``, seed ``--seed``) into
``--out``, runs them with the batch runner (``usvplan batch``: resumable, so a
second call only reads ``results.csv``) and prints a markdown table by difficulty:
success / collision / timeout / no_path / gave_up rates and the mean of time to
goal over the time at full speed along the shortest hull-feasible path (8-connected
A* on the map inflated by the hull radius only).

With ``--pythonrobotics PATH`` (the file ``dynamic_window_approach.py`` of
https://github.com/AtsushiSakai/PythonRobotics, not a dependency, never copied),
PythonRobotics' DWA drives the same simulator on the first ``--peer-count`` of
the same worlds (``benchmarks/_pythonrobotics.py``: it gets the same look-ahead
point on the same global path as usvplan's DWA, the map's boundary cells and the
moving discs' rims as points, its Config set to the vessel's limits and radius)
and gets its own rows (results in ``pythonrobotics.csv``, resumable too). It is
slow (~0.3 s per control step in pure Python), hence the separate count.

With ``--set passages`` the worlds are those of ``usvplan worlds clutter --set
passages`` (posts off the lattice; every route passes a gap of 0.40-0.42 m). With
``--compare``, every world is run twice, one run after the other in the same process:
``before`` (``dwa: {passage_mode: false}``: the DWA as it was before passage mode)
and ``after`` (today's defaults, no overrides); each gets its rows (``results.csv`` holds both).

Run::

    python benchmarks/clutter.py --count 300 --jobs 2 --out /tmp/clutter300
    python benchmarks/clutter.py --set passages --compare --count 300 --jobs 1 \
        --out /tmp/passages300
    python benchmarks/clutter.py --count 300 --jobs 1 --out /tmp/clutter300 \
        --pythonrobotics PATH/dynamic_window_approach.py --peer-count 30
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import statistics
from pathlib import Path

from usvplan.planning import PLANNERS
from usvplan.sim.batch import job_from_path, run_jobs
from usvplan.sim.scenario import Scenario
from usvplan.worlds.io import write_worlds

OUTCOMES = ("reached", "collision", "timeout", "no_path", "gave_up")
ORDER = ("easy", "medium", "hard")

BEFORE = {"passage_mode": False}
"""The DWA as it was before passage mode (``dwa:`` keys): the look-ahead point's heading
and progress critics, V_a on the least hull gap, constant-speed samples only."""
CONFIGS = {"before": BEFORE, "after": {}}


def compare_jobs(paths: list[Path]) -> list:
    """Each world under every :data:`CONFIGS` entry, interleaved (world by world)."""
    from usvplan._yaml import read_yaml_file

    jobs = []
    for p in paths:
        base = job_from_path(p)
        data = read_yaml_file(p)
        for name, dwa in CONFIGS.items():
            scenario = {**data, "dwa": {**(data.get("dwa") or {}), **dwa}}
            jobs.append(
                dataclasses.replace(
                    base,
                    scenario=scenario,
                    params={"config": name, "dwa": dwa},
                    run_id=f"{base.run_id}#{name}",
                    base_dir=str(p.parent),
                )
            )
    return jobs


def full_speed_time(sc: Scenario) -> float:
    """[s] along the shortest path the hull fits through, at ``v_max``."""
    grid = sc.grid.inflate(sc.vehicle.robot_radius)
    s = tuple(int(v) for v in grid.world_to_cell(sc.start[:2]))
    g = tuple(int(v) for v in grid.world_to_cell(sc.goal))
    res = PLANNERS.make("astar").plan(grid, s, g)
    return res.length / sc.vehicle.v_max if res.found else float("nan")


def table(runs: dict[str, list[dict]], ideal: dict[str, float]) -> str:
    """One row per method and difficulty; ``runs``: method -> batch rows."""
    head = "| method | difficulty | worlds | " + " | ".join(OUTCOMES)
    head += " | time / full-speed time |"
    lines = [head, "|" + "---|" * (len(OUTCOMES) + 4)]
    for method, rows in runs.items():
        lines += _rows(method, rows, ideal)
    return "\n".join(lines)


def _rows(method: str, rows: list[dict], ideal: dict[str, float]) -> list[str]:
    groups = collections.defaultdict(list)
    for r in rows:
        groups[r["difficulty"]].append(r)
    lines = []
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
        lines.append(
            f"| {method} | {name} | {n} | " + " | ".join(f"{v:.3f}" for v in rates) + f" | {mean} |"
        )
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", type=Path, required=True, help="folder for worlds and results.csv")
    ap.add_argument("--set", default="standard", help="clutter set: standard or passages")
    ap.add_argument("--compare", action="store_true", help="before/after, interleaved")
    ap.add_argument("--pythonrobotics", type=Path, help="path of dynamic_window_approach.py")
    ap.add_argument("--peer-count", type=int, help="worlds the peer runs (default: all)")
    args = ap.parse_args()
    paths = write_worlds("clutter", args.count, args.seed, args.out, variant=args.set)
    if args.compare:
        rows = run_jobs(compare_jobs(paths), args.jobs, out=args.out / "results.csv", progress=True)
        runs = {f"usvplan {name}": [] for name in CONFIGS}
        for r in rows:
            runs["usvplan " + r["run_id"].rsplit("#", 1)[1]].append(r)
    else:
        jobs = [job_from_path(p) for p in paths]
        rows = run_jobs(jobs, args.jobs, out=args.out / "results.csv", progress=True)
        runs = {"usvplan": rows}
    if args.pythonrobotics:
        from _pythonrobotics import run_peer

        peer_paths = paths[: args.peer_count or len(paths)]
        runs["PythonRobotics"] = run_peer(
            peer_paths, args.pythonrobotics, args.jobs, args.out / "pythonrobotics.csv"
        )
        if len(peer_paths) < len(paths):  # usvplan on the same worlds, for a like-for-like row
            same = {str(p) for p in peer_paths}
            runs["usvplan, same worlds"] = [r for r in runs["usvplan"] if r["scenario"] in same]
    ideal = {str(p): full_speed_time(Scenario.from_yaml(p)) for p in paths}
    print(f"{args.count} clutter worlds ({args.set}), seed {args.seed}:\n")
    print(table(runs, ideal))
    for method, rows in runs.items():
        details = collections.Counter(
            r["detail"].split(" (")[0] for r in rows if r["outcome"] != "reached"
        )
        for what, n in details.most_common(5):
            print(f"  {method}: {n} x {what}")


if __name__ == "__main__":
    main()
