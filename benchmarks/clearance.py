"""Clearance from the shore: the shortest grid route against the standoff route, certified.

Run::

    python benchmarks/clearance.py [--resolution 50] [--clearance 185.2]

Ten coastal routes (boxes of the OSM coastline through the cache, at ``--resolution``;
ends typed as a skipper would, moved onto water connected to the other end by
``usvplan.maps.snap`` within 1 km). Both planners are told the same map and ends:
``astar`` (the default of ``usvplan plan``; its path pulled taut by the exporter's
rule is what ``plan --export`` wrote before) and ``standoff``
(``usvplan.planning.standoff`` with ``--clearance``, a cable by default). Both are
certified the same way: shapely's exact distance from the route's polyline to the
OSM land polygons projected into the map frame (``certify``), and the stretches
nearer than asked. Also the 20 port pairs: ``benchmarks/ocean.py`` prints the ocean
routes' certified clearance bound.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from usvplan.maps.coast import coast_grid, land_polygons, project_lonlat
from usvplan.maps.snap import snap_ends
from usvplan.planning.standoff import StandoffParams, certify, standoff_route

ROUTES = {  # name: (south, west, north, east), start (lat, lon), goal (lat, lon)
    "Solent: Spithead - Cowes": ((50.70, -1.40, 50.88, -1.12), (50.775, -1.135), (50.770, -1.30)),
    "Oslofjord: Oslo - Drobak": ((59.60, 10.45, 59.92, 10.80), (59.900, 10.735), (59.665, 10.625)),
    "Piraeus - Salamis": ((37.88, 23.45, 38.02, 23.70), (37.935, 23.615), (37.960, 23.520)),
    # Sydney Harbour itself is land in the OSM polygons of roaring-landmask (checked on
    # its own point mask): Waitemata Harbour instead
    "Auckland: Waitemata - Rangitoto Channel": (
        (-36.88, 174.70, -36.75, 174.95),
        (-36.835, 174.780),
        (-36.810, 174.880),
    ),
    "Dardanelles": ((40.00, 26.10, 40.30, 26.50), (40.040, 26.200), (40.160, 26.395)),
    "Bosphorus": ((40.98, 28.95, 41.25, 29.15), (41.000, 29.000), (41.220, 29.120)),
    "Golden Gate": ((37.76, -122.56, 37.86, -122.36), (37.800, -122.550), (37.810, -122.400)),
    "Gibraltar: Algeciras - strait": (
        (35.85, -5.70, 36.20, -5.25),
        (36.100, -5.420),
        (35.920, -5.600),
    ),
    "Marseille: Vieux-Port - Frioul": (
        (43.20, 5.25, 43.35, 5.40),
        (43.293, 5.355),
        (43.280, 5.290),
    ),
    "Kiel Fjord": ((54.30, 10.10, 54.50, 10.30), (54.330, 10.150), (54.450, 10.250)),
}


def land_in_frame(box, frame):
    import shapely

    south, west, north, east = box
    pad = 0.05
    geoms = land_polygons("Osm", (west - pad, south - pad, east + pad, north + pad))
    return shapely.union_all(project_lonlat(geoms, frame))


def cell_of(grid, frame, latlon):
    x, y = frame.to_local(np.array([latlon[0]]), np.array([latlon[1]]))
    c = grid.world_to_cell(np.array([[x[0], y[0]]]))[0]
    return int(c[0]), int(c[1])


def taut_astar(grid, start, goal):
    """The A* path of ``usvplan plan`` pulled taut as ``plan --export`` writes it."""
    import usvplan
    from usvplan.export.route import route_waypoints

    result = usvplan.plan(grid, start, goal, planner="astar")
    path = np.asarray(result.path, float)
    need = max(0.0, float(np.min(grid.clearance(path))) - min(0.05 * grid.resolution, 0.1))
    return path[route_waypoints(path, grid, need, grid.resolution)]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolution", type=float, default=50.0)
    ap.add_argument("--clearance", type=float, default=185.2, help="asked of standoff [m]")
    ap.add_argument("--hull-length", type=float, default=5.0)
    ap.add_argument("--only", default="", help="routes whose name contains this")
    args = ap.parse_args()
    print(
        "| route | ends moved [m] | astar length [m] | astar clearance [m] | standoff length [m] "
        "| standoff clearance [m] | stretches < asked (worst, where) | standoff [s] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, (box, a, b) in ROUTES.items():
        if args.only not in name:
            continue
        grid, frame = coast_grid(box, args.resolution)
        s0, g0 = snap_ends(grid, cell_of(grid, frame, a), cell_of(grid, frame, b),
                           (1000.0, 1000.0))  # fmt: skip
        if s0 is None or g0 is None:
            print(f"| {name} | end not within 1 km of connected water | - | - | - | - | - | - |")
            continue
        land = land_in_frame(box, frame)
        fast = certify(grid, taut_astar(grid, s0.cell, g0.cell), args.clearance, land)
        t = time.perf_counter()
        params = StandoffParams(clearance=args.clearance, hull_radius=0.5 * args.hull_length)
        slow = standoff_route(grid, s0.cell, g0.cell, params, land)
        elapsed = time.perf_counter() - t
        worst = min(slow.shortfalls, key=lambda f: f.clearance) if slow.shortfalls else None
        where = "none"
        if worst is not None:
            lat, lon = frame.to_geodetic(np.array([worst.at[0]]), np.array([worst.at[1]]))
            where = (f"{len(slow.shortfalls)} ({worst.clearance:.0f} m at {lat[0]:.4f}, "
                     f"{lon[0]:.4f}, {worst.start:.0f}-{worst.end:.0f} m along)")  # fmt: skip
        print(
            f"| {name} | {s0.distance:.0f}, {g0.distance:.0f} | {fast.length:.0f} "
            f"| {fast.clearance:.1f} | {slow.length:.0f} | {slow.clearance:.1f} | {where} "
            f"| {elapsed:.1f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
