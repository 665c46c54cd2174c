"""Do the path critics help? The default critic set against it plus the path critics.

The default critic set against the default set plus ``path_dist``, ``path_align``
and ``path_progress`` (weights
from ``--weights``), on the first ``--count`` clutter worlds of ``--worlds``
(written by ``benchmarks/clutter.py``; the worlds of a difficulty are taken
first when ``--difficulty`` is given) and on the real maps of
``benchmarks/real_maps.py`` (``--runs`` start/goal pairs each, same seed for both
sets, so the same scenarios). Prints outcome counts, the mean time to goal over
the runs both sets reach, and the median wall time per run.

Run::

    python benchmarks/path_critics.py --worlds /tmp/clutter300 --count 60 --runs 10
"""

from __future__ import annotations

import argparse
import collections
import statistics
from pathlib import Path

import numpy as np

from usvplan._yaml import read_yaml_file
from usvplan.control.dwa.controller import DWAParams, paper_critics
from usvplan.sim.batch import job_from_mapping, run_jobs


def critic_sets(weights: tuple[float, float, float]) -> dict[str, list | None]:
    extra = [
        {"type": "path_dist", "weight": weights[0]},
        {"type": "path_align", "weight": weights[1]},
        {"type": "path_progress", "weight": weights[2]},
    ]
    return {"default": None, "default + path": extra}


def with_critics(data: dict, extra: list | None) -> dict:
    if extra is None:
        return data
    dwa = dict(data.get("dwa") or {})
    base = dwa.pop("critics", None) or paper_critics(
        DWAParams(**{k: v for k, v in dwa.items() if k in DWAParams.__dataclass_fields__})
    )
    return {**data, "dwa": {**dwa, "critics": [*base, *extra]}}


def report(name: str, runs: dict[str, list[dict]]) -> None:
    both = None
    for rows in runs.values():
        ok = {r["scenario"] for r in rows if r["outcome"] == "reached"}
        both = ok if both is None else both & ok
    for label, rows in runs.items():
        counts = collections.Counter(r["outcome"] for r in rows)
        t = [r["time_to_goal_s"] for r in rows if r["scenario"] in both]
        wall = statistics.median(r["wall_time_s"] for r in rows)
        print(
            f"| {name} | {label} | {len(rows)} | "
            + ", ".join(f"{k} {v}" for k, v in counts.most_common())
            + f" | {statistics.mean(t):.2f} s ({len(t)} both reach) | {wall:.2f} s |"
        )


def clutter(folder: Path, count: int, difficulty: str | None, sets: dict, jobs: int) -> None:
    paths = sorted(folder.glob("clutter_*.yaml"))
    datas = []
    for p in paths:
        data = dict(read_yaml_file(p))
        if difficulty and data["meta"]["difficulty"] != difficulty:
            continue
        data["map"] = {**data["map"], "file": str(p.parent / data["map"]["file"])}
        datas.append((p, data))
    datas = datas[:count]
    runs = {}
    for label, extra in sets.items():
        jobs_ = [job_from_mapping(str(p), with_critics(d, extra)) for p, d in datas]
        runs[label] = run_jobs(jobs_, jobs, progress=True)
    report(f"clutter {difficulty or 'all'}", runs)


def real_maps(runs_per_map: int, seed: int, sets: dict, jobs: int, names: list[str]) -> None:
    from real_maps import DATA, MAPS
    from usvplan.maps.io import load_map
    from usvplan.sim.montecarlo import crossing_scenario, pair_clearance, water_pairs

    if not DATA.is_dir():
        print(f"{DATA} not found: real maps skipped")
        return
    for name in names:
        rel, (base, speeds, radii) = MAPS[name]
        grid = load_map(DATA / rel)
        rng = np.random.default_rng(seed)
        pairs = water_pairs(grid, pair_clearance(grid, base), runs_per_map, rng)
        scenarios = [
            crossing_scenario(base, grid, a, b, rng, disc_speed=speeds, disc_radius=radii)
            for a, b in pairs
        ]
        runs = {}
        for label, extra in sets.items():
            jobs_ = [
                job_from_mapping(f"{name} {k}", with_critics(sc, extra))
                for k, sc in enumerate(scenarios)
            ]
            runs[label] = run_jobs(jobs_, jobs)
        report(name, runs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", type=Path, help="folder of clutter worlds (benchmarks/clutter.py)")
    ap.add_argument("--count", type=int, default=60)
    ap.add_argument("--difficulty", choices=("easy", "medium", "hard"))
    ap.add_argument("--runs", type=int, default=10, help="start/goal pairs per real map (0: none)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--weights", type=float, nargs=3, default=(0.3, 0.2, 0.5),
                    metavar=("PATH_DIST", "PATH_ALIGN", "PATH_PROGRESS"))  # fmt: skip
    ap.add_argument("--maps", nargs="*", help="real maps (default: all of real_maps.py)")
    ap.add_argument("--skip-default", action="store_true", help="run the path set only")
    args = ap.parse_args()
    sets = critic_sets(tuple(args.weights))
    if args.skip_default:
        del sets["default"]
    print("| runs | critics | n | outcomes | mean time to goal | wall median |")
    print("|---|---|---|---|---|---|")
    if args.worlds:
        clutter(args.worlds, args.count, args.difficulty, sets, args.jobs)
    if args.runs:
        from real_maps import MAPS

        real_maps(args.runs, args.seed, sets, args.jobs, args.maps or list(MAPS))


if __name__ == "__main__":
    main()
