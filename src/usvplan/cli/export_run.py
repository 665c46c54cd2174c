"""``usvplan export-run RUN_DIR --mcap FILE``: a run folder as MCAP for Foxglove.

Read a run folder of `usvplan simulate` (trace.csv, summary.json, run.npz) and write it
as one MCAP file with Foxglove schemas: the own pose and every trace column at every
trace row, every obstacle as a scene entity, the global and replanned paths, the map as
a grid, the goal and the events (topics: docs/viewer.md). Needs usvplan[view]
(foxglove-sdk). Prints the file and the number of messages per topic.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["HELP", "add_arguments", "run"]

HELP = "export a run folder as MCAP (Foxglove schemas)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan export-run``."""
    p.add_argument("run_dir", type=Path, help="a `usvplan simulate` output folder")
    p.add_argument("--mcap", type=Path, required=True, metavar="FILE", help="MCAP file to write")


def run(args: argparse.Namespace) -> int:
    """Write the MCAP file; print it and the message counts."""
    import foxglove  # noqa: F401 (missing: the hint to install usvplan[view], before any work)

    from usvplan._atomic import check_target
    from usvplan.view.mcap import write_mcap
    from usvplan.view.rundata import load_run

    run_data = load_run(args.run_dir)
    check_target(args.mcap, inputs=[args.run_dir / n for n in ("trace.csv", "summary.json")])
    counts = write_mcap(run_data, args.mcap)
    print(args.mcap)
    print(", ".join(f"{topic} {n}" for topic, n in counts.items()))
    return 0
