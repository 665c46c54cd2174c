"""Arenas of moving discs: usvplan's defaults against the SIPP oracle, by difficulty.

Writes ``--count`` arenas (``usvplan worlds dynamic``, seed ``--seed``) into
``--out``, runs them with the batch runner (``usvplan batch``: resumable) and asks
the SIPP oracle (:func:`usvplan.planning.sipp.oracle`: true futures, a point at the
vessel's top speed that may wait, on the hull-inflated grid) whether each arena
can be solved at all. Prints a markdown table by difficulty: success / collision /
timeout rates of usvplan's defaults, the oracle's solvable share, the share of the
oracle-solvable arenas usvplan solves and its collision rate on them.

With ``--pythonrobotics PATH`` (its ``dynamic_window_approach.py``, not a
dependency) PythonRobotics' DWA drives the same simulator on the first
``--peer-count`` arenas (``benchmarks/_pythonrobotics.py``; it sees the discs at
their present positions and does not predict) and gets its own table, next to
usvplan's on the same arenas.

Run::

    python benchmarks/dynamic.py --count 120 --jobs 2 --out /tmp/dynamic120
"""

from __future__ import annotations

import argparse
import collections
import statistics
from pathlib import Path

from usvplan.planning.sipp import oracle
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=120)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", type=Path, required=True, help="folder for arenas and results.csv")
    ap.add_argument("--pythonrobotics", type=Path, help="path of dynamic_window_approach.py")
    ap.add_argument("--peer-count", type=int, help="arenas the peer runs (default: all)")
    args = ap.parse_args()
    paths = write_worlds("dynamic", args.count, args.seed, args.out)
    rows = run_jobs([job_from_path(p) for p in paths], args.jobs, out=args.out / "results.csv",
                    progress=True)  # fmt: skip
    solvable, times = {}, []
    for p in paths:
        plan = oracle(Scenario.from_yaml(p))
        solvable[str(p)] = plan.found
        times.append(plan.planning_time_s)
    print(f"{args.count} arenas, seed {args.seed}, usvplan defaults vs the SIPP oracle:\n")
    print(table(rows, solvable))
    print(f"\noracle: median {statistics.median(times) * 1e3:.0f} ms per arena")
    if args.pythonrobotics:  # PythonRobotics' DWA on the same arenas: benchmarks/_pythonrobotics.py
        from _pythonrobotics import run_peer

        some = paths[: args.peer_count or len(paths)]
        peer = run_peer(some, args.pythonrobotics, args.jobs, args.out / "pythonrobotics.csv")
        same = [r for r in rows if r["scenario"] in {str(p) for p in some}]
        for who, got in (("PythonRobotics' DWA", peer), ("usvplan on the same arenas", same)):
            print(f"\n{who}, {len(some)} arenas:\n")
            print(table(got, solvable).replace("usvplan solves", "solved"))


if __name__ == "__main__":
    main()
