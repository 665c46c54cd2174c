"""``usvplan montecarlo MAP --out DIR``: random closed-loop runs on any map.

Draw --runs start/goal pairs far apart in the largest stretch of water of MAP, add
0..--max-discs moving discs aimed at each route (usvplan.sim.montecarlo), simulate each run
(global plan + DWA + USV model) and write runs.csv (one row per run) and summary.json
(outcome counts, least gaps) into --out, both or neither (files of other names in --out
stay). The vehicle, DWA and rates come from --preset (harbour: a 6 m USV at 5 m/s for
10-500 m cells; small: 0.25 m at 0.8 m/s for ROS maps of 3-5 cm cells) or from --base, a
scenario YAML without map, start, goal and obstacles.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from usvplan.cli._args import number_pair

__all__ = ["HELP", "add_arguments", "run"]

PRESETS = ("harbour", "small")
MAX_RUNS = 100_000
"""Most runs in one batch (one CSV row each; at ~1 s a run, more than a day of work)."""
MAX_DISCS = 1000
"""Most moving discs per run: each is checked along every DWA rollout at every step."""
# disc speed [m/s] and radius [m] ranges that go with each preset
DISCS = {"harbour": ((2.0, 4.0), (20.0, 60.0)), "small": ((0.2, 0.5), (0.2, 0.4))}


HELP = "random closed-loop runs on a map (start/goal in open water, crossing discs)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan montecarlo``."""
    p.add_argument("map", type=Path, help="map file (any format usvplan reads)")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--runs", type=int, default=10, help="number of runs (default 10)")
    p.add_argument("--preset", choices=PRESETS, default="harbour", help="vehicle and DWA preset")
    p.add_argument("--base", type=Path, default=None, help="scenario YAML instead of a preset")
    p.add_argument("--max-discs", type=int, default=3, help="moving discs per run, at most")
    p.add_argument("--disc-speed", type=number_pair, default=None, metavar="LO,HI",
                   help="disc speeds [m/s] (preset's; with --base 0.2-0.6 v_max)")  # fmt: skip
    p.add_argument("--disc-radius", type=number_pair, default=None, metavar="LO,HI",
                   help="disc radii [m] (preset's; with --base 1-2 hull radii)")  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="seed of the draws (default 0)")
    p.add_argument("--quiet", "--no-progress", dest="quiet", action="store_true",
                   help="no progress bar (off anyway when stderr is not a terminal)")  # fmt: skip
    p.add_argument("--jobs", type=int, default=1, help="worker processes (same runs, default 1)")


def _check_range(option: str, value: tuple[float, float], positive: bool) -> None:
    from usvplan.errors import ParameterError

    lo, hi = value
    ok = math.isfinite(lo) and math.isfinite(hi) and lo <= hi and (lo > 0 if positive else lo >= 0)
    if not ok:
        bound = "> 0" if positive else ">= 0"
        raise ParameterError(f"{option}: need finite LO <= HI with LO {bound}, got {lo},{hi}")


def _base(args: argparse.Namespace) -> dict:
    from usvplan._atomic import check_source
    from usvplan._yaml import read_yaml_file
    from usvplan.errors import ScenarioError
    from usvplan.sim.montecarlo import HARBOUR_USV, SMALL_ROBOT

    if args.base is None:
        return {"harbour": HARBOUR_USV, "small": SMALL_ROBOT}[args.preset]
    check_source(args.base)  # a FIFO would block, /dev/zero never ends
    data = read_yaml_file(args.base)
    if not isinstance(data, dict):
        raise ScenarioError(f"{args.base}: a base scenario must be a mapping of keys")
    return data


def run(args: argparse.Namespace) -> int:
    """Run the batch, write the files, print a one-line summary and the file paths."""
    import numpy as np

    from usvplan._atomic import atomic_write_text, check_source, output_folder
    from usvplan.errors import ParameterError, ScenarioError
    from usvplan.maps.io import load_map
    from usvplan.sim.montecarlo import pair_clearance, water_pairs

    if not 1 <= args.runs <= MAX_RUNS:
        raise ParameterError(f"--runs: must be in [1, {MAX_RUNS}], got {args.runs}")
    if not 0 <= args.max_discs <= MAX_DISCS:
        raise ParameterError(
            f"--max-discs: must be in [0, {MAX_DISCS}], got {args.max_discs} (every disc is "
            "checked along every DWA rollout at every step: work grows with the count)"
        )
    if args.seed < 0:
        raise ParameterError(f"--seed: must be >= 0, got {args.seed}")
    if not 1 <= args.jobs <= 64:
        raise ParameterError(f"--jobs: must be in [1, 64], got {args.jobs}")
    # discs: the preset's ranges; with --base, crossing_scenario's (scaled to the hull)
    speeds, radii = DISCS[args.preset] if args.base is None else (None, None)
    speeds = args.disc_speed or speeds
    radii = args.disc_radius or radii
    if speeds is not None:
        _check_range("--disc-speed", speeds, positive=False)
    if radii is not None:
        _check_range("--disc-radius", radii, positive=True)
    base = _base(args)
    check_source(args.map)
    grid = load_map(args.map)
    try:
        clearance = pair_clearance(grid, base)  # a bad base fails here, before any output
    except ScenarioError as exc:
        raise ScenarioError(f"{args.base or '--preset'}: {exc}") from None
    rng = np.random.default_rng(args.seed)
    pairs = water_pairs(grid, clearance, args.runs, rng)  # no such water: fails here too
    # runs.csv and summary.json move into --out together or not at all; an unusable
    # folder fails here, before the runs
    inputs = [args.map, *([args.base] if args.base else [])]
    try:
        with output_folder(args.out, inputs=inputs, names=["runs.csv", "summary.json"]) as tmp:
            rows = _runs(args, grid, base, rng, (speeds, radii), pairs)
            summary, counts = _write(args, rows, tmp, atomic_write_text)
    except KeyboardInterrupt:
        # runs.csv and summary.json are one set: none is written for a part of the runs
        print(
            "usvplan: interrupted: nothing written (montecarlo writes its files as a set); "
            "`usvplan sweep` runs resumable batches",
            file=sys.stderr,
        )
        return 130
    written = [args.out / "runs.csv", args.out / "summary.json"]
    gap_moving = summary["min_dist_moving_m"]
    print(
        f"{len(rows)} runs: "
        + ", ".join(f"{k} {v}" for k, v in counts.most_common())
        + f"; least gap to the map {summary['min_dist_static_m']:.3f} m"
        + (f", to a disc {gap_moving:.3f} m" if gap_moving is not None else "")
        + f"; wall {summary['wall_time_s']:.1f} s"
    )
    for path in written:
        print(path)
    return 0


def _runs(
    args: argparse.Namespace, grid: Any, base: dict, rng: Any, discs: tuple, pairs: list
) -> list[dict]:
    """The Monte Carlo runs (usvplan.sim.montecarlo.run_batch) with a progress bar."""
    from usvplan.sim.montecarlo import run_batch

    return run_batch(
        grid,
        base,
        args.runs,
        rng,
        max_discs=args.max_discs,
        disc_speed=discs[0],
        disc_radius=discs[1],
        progress=not args.quiet,
        pairs=pairs,
        workers=args.jobs,
    )


def _write(
    args: argparse.Namespace, rows: list[dict], folder: Path, write_text: Any
) -> tuple[dict, Any]:
    """Write runs.csv and summary.json into ``folder``; return the summary and outcome counts."""
    import collections
    import csv
    import io
    import json

    from usvplan.sim.montecarlo import RUN_COLUMNS

    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=RUN_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    counts = collections.Counter(row["outcome"] for row in rows)
    moving = [r["min_dist_moving_m"] for r in rows if r["min_dist_moving_m"] is not None]
    summary = {
        "map": str(args.map),
        "runs": len(rows),
        "seed": args.seed,
        "outcomes": dict(counts.most_common()),
        "min_dist_static_m": min(r["min_dist_static_m"] for r in rows),
        "min_dist_moving_m": min(moving) if moving else None,
        "wall_time_s": sum(r["wall_time_s"] for r in rows),
    }
    write_text(folder / "runs.csv", buf.getvalue())
    write_text(folder / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary, counts
