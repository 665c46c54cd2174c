"""``usvplan sweep SWEEP.yaml --out RESULTS``: a parameter sweep over scenario sources.

Expand the sweep spec (docs/sweeps.md): scenario sources (folders, files, worlds generated in
memory: clutter, dynamic, encounters with their seeds) x a grid and/or a list of overrides
(dwa.predict_time: [3, 6], planner: [hybrid, sipp]) x repetitions (sensing-noise seeds), each
run with a stable id; an expansion over the spec's max_runs (or usvplan.limits.MAX_SWEEP_RUNS)
is refused before anything is generated. Then run it exactly as `usvplan batch` does (same
options: --engine processes|dask, --scheduler, --jobs, --rerun, --csv), storing one row per
run in --out (a Parquet dataset folder, or a .csv file) and resuming what is there. Exit
status 0 when every run ended with an outcome, 1 if a run raised, 2 on bad input, 130 when
interrupted.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from usvplan.cli.batch import add_engine_arguments, run_batch

__all__ = ["HELP", "add_arguments", "run"]

HELP = "run a sweep spec (scenario sources x overrides x repetitions) like a batch"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan sweep``."""
    p.add_argument("spec", type=Path, help="sweep spec YAML")
    add_engine_arguments(p)
    p.add_argument("--dry-run", action="store_true", help="only count and list the runs")


def run(args: argparse.Namespace) -> int:
    """Expand the spec (refusing it if too large), then run it as a batch."""
    from usvplan._atomic import check_source, check_target
    from usvplan.errors import ScenarioError
    from usvplan.experiments.sweep import expand, load_spec

    check_source(args.spec)
    spec = load_spec(args.spec)
    if args.out.suffix.lower() == ".csv":
        check_target(args.out, inputs=[args.spec])
    if args.csv is not None:
        check_target(args.csv, inputs=[args.spec])
    try:  # too many runs, or a bad override: fails here, before any run
        jobs = expand(spec)
    except ScenarioError as exc:
        raise ScenarioError(f"{args.spec}: {exc}") from None
    if args.dry_run:
        for job in jobs:
            print(job.run_id)
        print(f"{len(jobs)} runs")
        return 0
    sys.stderr.write(f"sweep: {len(jobs)} runs\n")
    return run_batch(args, jobs, "sweep")
