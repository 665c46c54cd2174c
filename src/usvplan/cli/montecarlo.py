"""``usvplan montecarlo MAP --out DIR``: random closed-loop runs on any map.

Draw --runs start/goal pairs far apart in the largest stretch of water of MAP, add
0..--max-discs moving discs aimed at each route (usvplan.sim.montecarlo), simulate each run
(global plan + DWA + USV model) and write runs.csv (one row per run) and summary.json
(outcome counts, least gaps) into --out, both or neither (files of other names in --out
stay). The vehicle, DWA and rates come from --preset (harbour: a 6 m USV at 5 m/s for
10-500 m cells; small: 0.25 m at 0.8 m/s for ROS maps of 3-5 cm cells and other maps of
at most 500 m; auto, the default: harbour where its water is wide enough, else small) or
from --base, a scenario YAML without map, start, goal and obstacles.

Each run is also stored in --out/runs-partial.csv as it ends: Ctrl-C stops with the
finished runs saved there, and the same command again resumes (a run whose scenario,
parameters and code version are there is not run again) and gives the rows of an
uninterrupted run; the file is removed once runs.csv and summary.json are written.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from usvplan.cli._args import number_pair

__all__ = ["HELP", "add_arguments", "run"]

PRESETS = ("auto", "harbour", "small")
PARTIAL = "runs-partial.csv"
"""The runs finished so far, in --out (a batch CSV, usvplan.sim.batch): what a resume reads."""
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
    p.add_argument("--preset", choices=PRESETS, default="auto",
                   help="vehicle and DWA (auto: harbour if it fits, else small)")  # fmt: skip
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


def _base(args: argparse.Namespace, preset: str | None) -> dict:
    from usvplan._atomic import check_source
    from usvplan._yaml import read_yaml_file
    from usvplan.errors import ScenarioError
    from usvplan.sim.montecarlo import PRESETS as BASES

    if preset is not None:
        return BASES[preset]
    check_source(args.base)  # a FIFO would block, /dev/zero never ends
    data = read_yaml_file(args.base)
    if not isinstance(data, dict):
        raise ScenarioError(f"{args.base}: a base scenario must be a mapping of keys")
    return data


def _check_options(args: argparse.Namespace) -> None:
    from usvplan.errors import ParameterError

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


def _pairs(args: argparse.Namespace, grid: Any, base: dict, preset: str | None, rng: Any) -> list:
    """The start/goal pairs; a bad base or too little water fails here, before any output."""
    from usvplan.errors import ScenarioError
    from usvplan.sim.montecarlo import pair_clearance, water_pairs

    where = f"--preset {preset}" if preset else str(args.base)
    try:
        clearance = pair_clearance(grid, base)
    except ScenarioError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    try:
        return water_pairs(grid, clearance, args.runs, rng)
    except ScenarioError as exc:
        hint = "; try --preset small, or a --base with a smaller vehicle" if preset else ""
        raise ScenarioError(
            f"{where}: {exc}; the pairs keep twice robot_radius + inflation_margin{hint}"
        ) from None


def run(args: argparse.Namespace) -> int:
    """Run the batch (resuming), write the files, print a one-line summary and the paths."""
    import numpy as np

    from usvplan._atomic import atomic_write_text, check_source, check_target, output_folder
    from usvplan.maps.io import load_map
    from usvplan.sim.batch import BatchInterrupted
    from usvplan.sim.montecarlo import pick_preset

    _check_options(args)
    # discs: the preset's ranges; with --base, crossing_scenario's (scaled to the hull)
    for option, value, positive in (("--disc-speed", args.disc_speed, False),
                                    ("--disc-radius", args.disc_radius, True)):  # fmt: skip
        if value is not None:
            _check_range(option, value, positive)
    check_source(args.map)
    grid = load_map(args.map)
    preset = None if args.base else args.preset
    if preset == "auto":
        preset = pick_preset(grid)
    base = _base(args, preset)
    speeds, radii = DISCS[preset] if preset else (None, None)
    discs = (args.disc_speed or speeds, args.disc_radius or radii)
    rng = np.random.default_rng(args.seed)
    pairs = _pairs(args, grid, base, preset, rng)
    # runs.csv and summary.json move into --out together or not at all; an unusable
    # folder fails here, before the runs; the runs themselves go to PARTIAL as they end
    inputs = [args.map, *([args.base] if args.base else [])]
    try:
        with output_folder(args.out, inputs=inputs, names=["runs.csv", "summary.json"]) as tmp:
            check_target(args.out / PARTIAL, inputs=inputs)  # after --out's own checks
            rows = _runs(args, grid, base, rng, discs, pairs)
            summary, counts = _write(args, rows, tmp, atomic_write_text, preset)
    except BatchInterrupted as stop:
        print(
            f"usvplan: interrupted: {stop.saved} of {stop.total} runs saved in "
            f"{args.out / PARTIAL}; run the same `usvplan montecarlo` command again to resume",
            file=sys.stderr,
        )
        return 130
    (args.out / PARTIAL).unlink(missing_ok=True)  # runs.csv has them all now
    written = [args.out / "runs.csv", args.out / "summary.json"]
    gap_moving = summary["min_dist_moving_m"]
    print(
        f"{len(rows)} runs{f' ({preset} preset)' if preset else ''}: "
        + ", ".join(f"{k} {v}" for k, v in counts.most_common())
        + f"; least gap to the map {summary['min_dist_static_m']:.3f} m"
        + (f", to a disc {gap_moving:.3f} m" if gap_moving is not None else "")
        + f"; wall {summary['wall_time_s']:.1f} s"
    )
    for path in written:
        print(path)
    return 0


def _say_resume(out: Path) -> Any:
    def say(resume: Any) -> None:
        if resume.done:
            sys.stderr.write(
                f"resuming: {resume.done} of {resume.total} runs already in {out} (same "
                "scenario, parameters and code)\n"
            )

    return say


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
        out=args.out / PARTIAL,
        on_start=_say_resume(args.out / PARTIAL),
    )


def _write(
    args: argparse.Namespace, rows: list[dict], folder: Path, write_text: Any, preset: str | None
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
        "preset": preset,
        "base": None if args.base is None else str(args.base),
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
