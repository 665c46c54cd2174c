"""A 100 km x 100 km chart at 50 m cells (2000 x 2000): rasterised, planned, exported.

Run::

    python benchmarks/charts.py [--repeats 3] [--source osm]

Box: 100 km square centred on San Francisco Bay (37.80 N, 122.40 W): ocean, the Golden
Gate, the bay and its shores. Steps timed (medians over the repeats, one process):
loading the coastline polygons (once per process, cached after), rasterising the box
(``coast_grid``, any-part rule), planning across it (hybrid and A*; a warm-up query
first so numba compilation is not timed), and exporting the route as a mission. The
route is checked every 10 m along its legs on the full-resolution point mask.
"""

from __future__ import annotations

import argparse
import math
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import usvplan
from usvplan.export import export_route
from usvplan.maps.coast import _polygon_index, coast_grid, land_samples

CENTRE = (37.80, -122.40)
START, GOAL = (37.70, -122.80), (38.05, -122.28)  # Pacific off the coast -> San Pablo Bay


def box_100km():
    half_lat = 50_000 / 111_000
    half_lon = half_lat / math.cos(math.radians(CENTRE[0]))
    return (CENTRE[0] - half_lat, CENTRE[1] - half_lon, CENTRE[0] + half_lat, CENTRE[1] + half_lon)


def cell(grid, frame, latlon):
    x, y = frame.to_local(np.array([latlon[0]]), np.array([latlon[1]]))
    return tuple(int(v) for v in grid.world_to_cell(np.array([[x[0], y[0]]]))[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--source", default="osm")
    args = ap.parse_args()
    provider = {"osm": "Osm", "gshhg": "Gshhg"}[args.source]
    t = time.perf_counter()
    _polygon_index(provider)
    print(f"load {args.source} polygons (once per process): {time.perf_counter() - t:.2f} s")
    times = {"rasterise": [], "hybrid": [], "astar": [], "export": []}
    for _ in range(args.repeats):
        t = time.perf_counter()
        grid, frame = coast_grid(box_100km(), 50.0, source=args.source)
        times["rasterise"].append(time.perf_counter() - t)
        s, g = cell(grid, frame, START), cell(grid, frame, GOAL)
        for name in ("hybrid", "astar"):
            usvplan.plan(grid, s, s, planner=name)  # warm-up: compiled kernels
            t = time.perf_counter()
            result = usvplan.plan(grid, s, g, planner=name)
            times[name].append(time.perf_counter() - t)
            assert result.found, result.status
            if name == "hybrid":
                hybrid = result
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            route = export_route(hybrid.path, grid, frame, Path(tmp) / "r.waypoints")
            times["export"].append(time.perf_counter() - t)
    print(f"grid {grid.width} x {grid.height} cells of 50 m, {grid.free_fraction:.1%} water")
    for name, values in times.items():
        runs = ", ".join(f"{v:.2f}" for v in values)
        print(f"{name:10s} median {statistics.median(values):7.2f} s  (runs: {runs})")
    total = sum(statistics.median(times[k]) for k in ("rasterise", "hybrid"))
    print(f"rasterise + plan (hybrid): {total:.2f} s")
    land, n = land_samples(route.lat, route.lon, 10.0, provider)
    print(
        f"route: {len(route.xy)} waypoints, {route.length / 1000:.1f} km, legs >= "
        f"{route.clearance:.1f} m from land; {land} of {n} points every 10 m on land"
    )


if __name__ == "__main__":
    main()
