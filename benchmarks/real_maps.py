"""Closed-loop runs on the real maps of ../shared/data: outcomes, gaps and wall time.

For each map, random start/goal pairs far apart in open water and 0-3 moving discs
crossing the route (:mod:`usvplan.sim.montecarlo`), simulated with a preset sized
to the map: ``SMALL_ROBOT`` (0.25 m, 0.8 m/s) on the ROS maps of 3-5 cm cells,
``HARBOUR_USV`` (3 m, 5 m/s) on the coastline grids of 25-500 m cells.

Run::

    python benchmarks/real_maps.py [--runs 10] [--jobs 2] [--maps depot wellington_harbour_25m]
"""

from __future__ import annotations

import argparse
import collections
import statistics
from pathlib import Path

import numpy as np

from usvplan.maps.io import load_map
from usvplan.sim.montecarlo import HARBOUR_USV, SMALL_ROBOT, run_batch

DATA = Path(__file__).resolve().parent.parent.parent / "shared" / "data"
SMALL = (SMALL_ROBOT, (0.2, 0.5), (0.2, 0.4))  # preset, disc speeds [m/s], disc radii [m]
HARBOUR = (HARBOUR_USV, (2.0, 4.0), (20.0, 60.0))
MAPS = {
    "depot": ("rosmaps/nav2/depot.yaml", SMALL),
    "warehouse": ("rosmaps/nav2/warehouse.yaml", SMALL),
    "willow-full-0.05": ("rosmaps/willow_garage/willow-full-0.05.yaml", SMALL),
    "wellington_harbour_25m": ("coast/nz_linz_topo50/wellington_harbour_25m.yaml", HARBOUR),
    "cook_strait_100m": ("coast/nz_linz_topo50/cook_strait_100m.yaml", HARBOUR),
    "oresund_500m": ("coast/globe_land_mask/oresund_500m.yaml", HARBOUR),
}


def run_map(name: str, runs: int, seed: int, jobs: int = 1) -> None:
    rel, (base, speeds, radii) = MAPS[name]
    grid = load_map(DATA / rel)
    rows = run_batch(
        grid,
        base,
        runs,
        np.random.default_rng(seed),
        disc_speed=speeds,
        disc_radius=radii,
        workers=jobs,
    )
    outcomes = collections.Counter(r["outcome"] for r in rows)
    static_gap = min(r["min_dist_static_m"] for r in rows)
    moving = [r["min_dist_moving_m"] for r in rows if r["min_dist_moving_m"] is not None]
    moving_gap = min(moving, default=np.inf)
    wall = statistics.median(r["wall_time_s"] for r in rows)
    margins = f"static_margin {base['dwa']['static_margin']}, safety {base['dwa']['safety_margin']}"
    print(
        f"{name:24s} {grid.shape[1]}x{grid.shape[0]} @ {grid.resolution:g} m: "
        + ", ".join(f"{k} {v}" for k, v in outcomes.most_common())
        + f"; least gap to map {static_gap:.2f} m, to a disc {moving_gap:.2f} m ({margins});"
        f" wall median {wall:.2f} s"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10, help="start/goal pairs per map")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (same runs)")
    ap.add_argument("--maps", nargs="*", default=list(MAPS), choices=list(MAPS))
    args = ap.parse_args()
    if not DATA.is_dir():
        raise SystemExit(f"{DATA} not found: this benchmark needs the shared data folder")
    for name in args.maps:
        run_map(name, args.runs, args.seed, args.jobs)


if __name__ == "__main__":
    main()
