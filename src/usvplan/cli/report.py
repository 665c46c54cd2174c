"""``usvplan report RESULTS --out DIR``: tables and figures of batch or sweep results.

Read RESULTS (a results folder written by `usvplan batch` / `usvplan sweep`, or a batch CSV)
and write into --out, as a set: report.md (success, collision and timeout rates with 95 %
Wilson score intervals and the mean and median time to goal, by difficulty and by every
swept parameter, and by code version when the results hold several), success_by_KEY.png
(success with its interval against each swept parameter) and time_to_goal.png (the
distribution of the time to goal by difficulty and by the first swept parameter). A run
measured several times (--rerun) counts once, with its newest row.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["HELP", "add_arguments", "run"]

HELP = "tables (Wilson intervals) and figures of batch or sweep results"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan report``."""
    p.add_argument("results", type=Path, help="results folder (Parquet) or batch CSV")
    p.add_argument("--out", type=Path, required=True, help="output folder")


def run(args: argparse.Namespace) -> int:
    """Write the report; list the files."""
    from usvplan.experiments.results_report import write_report

    for path in write_report(args.results, args.out):
        print(path)
    return 0
