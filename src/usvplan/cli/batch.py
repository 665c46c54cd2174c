"""``usvplan batch SCENARIO... --out RESULTS [--engine dask]``: many closed-loop runs.

Simulate every SCENARIO (a YAML file, or a folder: its *.yaml scenario files) and store one
row per run in --out as it ends: a folder is a Parquet dataset (one part file per chunk of
runs, readable with pandas, polars or duckdb), a .csv name a CSV file (a line per run). A row
holds the scenario, its content hash, the parameters, the code version (package version, git
commit, sources), the seed, the outcome, time to goal, path length, least clearances,
replans, events, difficulty, timings and host (docs/worlds.md, docs/sweeps.md). Then print the
success/collision/timeout/no_path rates by difficulty.

A run whose scenario (resolved path and content), parameters and code version already have a
row in --out is not run again, so an interrupted batch resumes (--rerun runs everything
again). Ctrl-C stops after saving the finished runs. --engine processes (default) runs --jobs
local processes; --engine dask runs on a new LocalCluster of --jobs workers, or on the
cluster of --scheduler tcp://HOST:PORT (or a scheduler file). Exit status 0 when every run
ended with an outcome, 1 if a run raised, 2 on bad input, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

__all__ = ["HELP", "add_arguments", "add_engine_arguments", "run", "run_batch"]


HELP = "run many scenarios in parallel into a results dataset (resumable; processes or Dask)"


def add_engine_arguments(p: argparse.ArgumentParser) -> None:
    """The options ``usvplan batch`` and ``usvplan sweep`` share."""
    p.add_argument("--out", type=Path, required=True,
                   help="results: a folder (Parquet dataset) or a .csv file")  # fmt: skip
    p.add_argument("--csv", type=Path, default=None, help="also write this batch's rows as CSV")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--engine", choices=("processes", "dask"), default="processes",
                   help="local process pool (default) or Dask")  # fmt: skip
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a Dask scheduler: tcp://HOST:PORT or a scheduler file")  # fmt: skip
    p.add_argument("--memory-limit", default="auto",
                   help="dask LocalCluster: memory per worker, e.g. 2GiB")  # fmt: skip
    p.add_argument("--rerun", action="store_true", help="run again what --out already has")
    p.add_argument("--quiet", "--no-progress", dest="quiet", action="store_true",
                   help="no progress bar (off anyway when not a terminal)")  # fmt: skip


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan batch``."""
    p.add_argument("scenarios", type=Path, nargs="+", metavar="SCENARIO", help="YAML or folder")
    add_engine_arguments(p)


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
    from usvplan.maps.size import check_map_total

    read = ((f, data if data is not None else read_yaml_file(f)) for f, data in files)
    check_map_total((str(f), d.get("map"), f.parent) for f, d in read if isinstance(d, dict))


def _say_resume(resume: Any) -> None:
    if resume.done:
        sys.stderr.write(
            f"resuming: {resume.done} of {resume.total} runs already in the results "
            "(same scenario, parameters and code); --rerun runs them again\n"
        )
    if resume.stale:
        sys.stderr.write(f"{resume.stale} runs have rows of another code version only: run again\n")


def run_batch(args: argparse.Namespace, jobs: list, command: str) -> int:
    """Run ``jobs`` with the shared options; print the table, or one line on Ctrl-C."""
    from usvplan.errors import ParameterError
    from usvplan.sim.batch import MAX_JOBS, BatchInterrupted, format_summary, run, summarize

    if not 1 <= args.jobs <= MAX_JOBS:
        raise ParameterError(f"--jobs: must be in [1, {MAX_JOBS}], got {args.jobs}")
    engine = "dask" if args.scheduler else args.engine  # a scheduler is a Dask cluster
    try:
        rows = run(
            jobs, args.jobs, args.out, engine=engine, scheduler=args.scheduler,
            rerun=args.rerun, progress=not args.quiet, csv=args.csv,
            memory_limit=args.memory_limit, on_start=_say_resume,
        )  # fmt: skip
    except BatchInterrupted as stop:
        sys.stderr.write(
            f"usvplan: interrupted: {stop.saved} of {stop.total} runs saved in {args.out}; "
            f"run the same `usvplan {command}` command again to resume\n"
        )
        return 130
    print(format_summary(summarize(rows)))
    print(args.out)
    if args.csv is not None:
        print(args.csv)
    return 1 if any(r["outcome"] == "error" for r in rows) else 0


def run(args: argparse.Namespace) -> int:
    """Validate every scenario first, run the batch, print the summary table."""
    from usvplan._atomic import check_target
    from usvplan.errors import ScenarioError
    from usvplan.sim.batch import job_from_path

    if args.out.suffix.lower() == ".csv":
        check_target(args.out)
    if args.csv is not None:
        check_target(args.csv)
    files = _scenario_files(args.scenarios)
    if not files:
        raise ScenarioError("SCENARIO: no scenario files found")
    _check_map_total(files)  # from the maps' headers, before the first map is loaded
    jobs = [job_from_path(f, data) for f, data in files]  # a bad one fails here, before any run
    return run_batch(args, jobs, "batch")
