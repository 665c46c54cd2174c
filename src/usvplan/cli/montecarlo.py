"""``usvplan montecarlo MAP --out DIR``: random closed-loop runs on any map.

Start/goal pairs far apart in open water, 0..``--max-discs`` moving discs aimed at
each route (:mod:`usvplan.sim.montecarlo`); writes ``runs.csv`` (one row per run)
and ``summary.json`` (outcome counts, least gaps), both atomically.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from usvplan.cli._args import number_pair

__all__ = ["register", "run"]

PRESETS = ("harbour", "small")
# disc speed [m/s] and radius [m] ranges that go with each preset
DISCS = {"harbour": ((2.0, 4.0), (20.0, 60.0)), "small": ((0.2, 0.5), (0.2, 0.4))}


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``montecarlo`` sub-command."""
    p = sub.add_parser(
        "montecarlo",
        help="random closed-loop runs on a map (start/goal in open water, crossing discs)",
        description="Draw --runs start/goal pairs far apart in the largest stretch of water "
        "of MAP, add 0..--max-discs moving discs aimed at each route, simulate each run (global "
        "plan + DWA + USV model) and write runs.csv and summary.json into --out. The vehicle, "
        "DWA and rates come from --preset (harbour: a 6 m USV at 5 m/s for 10-500 m cells; "
        "small: 0.25 m at 0.8 m/s for ROS maps of 3-5 cm cells) or from --base, a scenario "
        "YAML without map, start, goal and obstacles.",
    )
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
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (same runs, default 1)")
    p.set_defaults(func=run)


def _check_range(option: str, value: tuple[float, float], positive: bool) -> None:
    from usvplan.errors import ParameterError

    lo, hi = value
    ok = math.isfinite(lo) and math.isfinite(hi) and lo <= hi and (lo > 0 if positive else lo >= 0)
    if not ok:
        bound = "> 0" if positive else ">= 0"
        raise ParameterError(f"{option}: need finite LO <= HI with LO {bound}, got {lo},{hi}")


def _base(args: argparse.Namespace) -> dict:
    from usvplan._yaml import read_yaml_file
    from usvplan.errors import ScenarioError
    from usvplan.sim.montecarlo import HARBOUR_USV, SMALL_ROBOT

    if args.base is None:
        return {"harbour": HARBOUR_USV, "small": SMALL_ROBOT}[args.preset]
    data = read_yaml_file(args.base)
    if not isinstance(data, dict):
        raise ScenarioError(f"{args.base}: a base scenario must be a mapping of keys")
    return data


def run(args: argparse.Namespace) -> int:
    """Run the batch, write the files, print a one-line summary and the file paths."""
    import collections
    import csv
    import io
    import json

    import numpy as np

    from usvplan._atomic import atomic_write_text, ensure_dir
    from usvplan.errors import ParameterError, ScenarioError
    from usvplan.maps.io import load_map
    from usvplan.sim.montecarlo import RUN_COLUMNS, pair_clearance, run_batch, water_pairs

    if not 1 <= args.runs <= 100_000:
        raise ParameterError(f"--runs: must be in [1, 100000], got {args.runs}")
    if args.max_discs < 0:
        raise ParameterError(f"--max-discs: must be >= 0, got {args.max_discs}")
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
    grid = load_map(args.map)
    try:
        clearance = pair_clearance(grid, base)  # a bad base fails here, before any output
    except ScenarioError as exc:
        raise ScenarioError(f"{args.base or '--preset'}: {exc}") from None
    rng = np.random.default_rng(args.seed)
    pairs = water_pairs(grid, clearance, args.runs, rng)  # no such water: fails here too
    folder = ensure_dir(args.out)  # an unusable folder fails before the runs, not after
    rows = run_batch(
        grid,
        base,
        args.runs,
        rng,
        max_discs=args.max_discs,
        disc_speed=speeds,
        disc_radius=radii,
        progress=not args.no_progress,
        pairs=pairs,
        workers=args.jobs,
    )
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
    written = [folder / "runs.csv", folder / "summary.json"]
    atomic_write_text(written[0], buf.getvalue())
    atomic_write_text(written[1], json.dumps(summary, indent=2) + "\n")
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
