"""``usvplan batch SCENARIO... --jobs N --out results.csv``: many closed-loop runs.

Simulate every SCENARIO (a YAML file, or a folder: its *.yaml scenario files) in --jobs
processes (usvplan.sim.batch) with a progress bar, append one row per run to --out as it
ends (scenario, hash, outcome, time to goal, path length, least clearance to the map and to
moving obstacles, replans, events, difficulty from the scenario's meta:), and print the
success/collision/timeout/no_path rates by difficulty. Scenarios that already have a row in
--out (same path and content hash) are not run again, so an interrupted batch resumes. Exit
status 0 when every run ended with an outcome, 1 if a run raised, 2 on bad input.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["HELP", "add_arguments", "run"]


HELP = "run many scenarios in parallel into one CSV (resumable)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan batch``."""
    p.add_argument("scenarios", type=Path, nargs="+", metavar="SCENARIO", help="YAML or folder")
    p.add_argument("--out", type=Path, required=True, help="results CSV (appended to)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _scenario_files(paths: list[Path]) -> list[tuple[Path, dict | None]]:
    """Files as given; a folder gives its ``*.yaml`` files that have a ``start:`` key
    (with their content, read once)."""
    from usvplan._yaml import read_yaml_file

    files: list[tuple[Path, dict | None]] = []
    for path in paths:
        if path.is_dir():
            for f in sorted(path.glob("*.yaml")):
                data = read_yaml_file(f)
                if isinstance(data, dict) and "start" in data:  # not a ROS map's YAML
                    files.append((f, data))
        else:
            files.append((path, None))
    return files


def _check_map_total(files: list[tuple[Path, dict | None]]) -> None:
    from usvplan._yaml import read_yaml_file
    from usvplan.maps._size import check_map_total

    read = ((f, data if data is not None else read_yaml_file(f)) for f, data in files)
    check_map_total((str(f), d.get("map"), f.parent) for f, d in read if isinstance(d, dict))


def run(args: argparse.Namespace) -> int:
    """Validate every scenario first, run the batch, print the summary table."""
    from usvplan._atomic import check_target
    from usvplan.errors import ParameterError, ScenarioError
    from usvplan.sim.batch import MAX_JOBS, format_summary, job_from_path, run_jobs, summarize

    if not 1 <= args.jobs <= MAX_JOBS:
        raise ParameterError(f"--jobs: must be in [1, {MAX_JOBS}], got {args.jobs}")
    check_target(args.out)
    files = _scenario_files(args.scenarios)
    if not files:
        raise ScenarioError("SCENARIO: no scenario files found")
    _check_map_total(files)  # from the maps' headers, before the first map is loaded
    jobs = [job_from_path(f, data) for f, data in files]  # a bad one fails here, before any run
    rows = run_jobs(jobs, args.jobs, out=args.out, progress=not args.no_progress)
    print(format_summary(summarize(rows)))
    print(args.out)
    return 1 if any(r["outcome"] == "error" for r in rows) else 0
