"""Outcomes of the closed-loop Monte Carlo of ``tests/sim/test_simulator.py`` over any seeds.

The test runs seeds 0-219; this script runs the same scenario generator
(``_random_scenario``: 14 x 10 maps with random blocks, 1-5 moving discs aimed at the
start-goal line) over the seeds you give through the batch runner
(:mod:`usvplan.sim.batch`, ``--jobs`` processes; the same runs whatever the count), and
prints the outcomes, the runs that did not reach the goal, the smallest hull-map gap
and the wall time.

Run::

    python benchmarks/monte_carlo.py --seeds 220:660 --jobs 2
"""

from __future__ import annotations

import argparse
import collections
import importlib.util
import time
from pathlib import Path

from usvplan.sim.batch import job_from_mapping, run_jobs

TESTS = Path(__file__).resolve().parent.parent / "tests" / "sim" / "test_simulator.py"


def scenario_generator():
    spec = importlib.util.spec_from_file_location("test_simulator", TESTS)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module._random_scenario


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0:220", help="FIRST:END (END excluded)")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes")
    args = ap.parse_args()
    first, end = (int(v) for v in args.seeds.split(":"))
    make = scenario_generator()
    outcomes, misses, gap = collections.Counter(), {}, float("inf")
    t0 = time.perf_counter()
    seeds = range(first, end)
    jobs = [job_from_mapping(f"seed {seed}", make(seed)) for seed in seeds]
    for seed, row in zip(seeds, run_jobs(jobs, args.jobs, progress=True), strict=True):
        outcomes[row["outcome"]] += 1
        gap = min(gap, row["min_clearance_map_m"])
        if row["outcome"] != "reached":
            misses[seed] = f"{row['outcome']}: {row['detail']}"
    wall = time.perf_counter() - t0
    print(f"seeds {first}-{end - 1}: " + ", ".join(f"{k} {v}" for k, v in outcomes.most_common()))
    for seed, what in misses.items():
        print(f"  seed {seed}: {what}")
    print(f"smallest hull-map gap {gap:.4f} m; {wall:.1f} s wall")


if __name__ == "__main__":
    main()
