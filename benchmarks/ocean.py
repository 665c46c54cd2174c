"""Ocean routes: usvplan's multi-resolution ocean route against searoute, 20 port pairs.

Run::

    python benchmarks/ocean.py [--coarse-deg 0.05] [--levels 4] [--pairs 20]

Ours: :func:`usvplan.planning.ocean.ocean_route` (a coarse lattice of ``--coarse-deg``
degrees where only all-land cells are blocked, refined ten times per level in
corridors around the unclean stretches down to ``--levels`` levels, the finest
blocking any land, then pulled taut along WGS-84 geodesics checked every 10 m on the
full-resolution OSM mask). The peer is ``searoute`` (a Dijkstra on a maritime
network). Both routes are measured on the WGS-84 ellipsoid (pyproj.Geod) and sampled
every 10 m on the full-resolution OSM land mask (roaring-landmask); the table gives the
land samples of each, and in brackets its legs that meet a land polygon exactly
(shapely, on 1 km chords of the geodesic). Ports on land (a quay) are moved to the
nearest open water by ours (the offset column; in brackets the distance to the nearest
water sample of the point mask, on a 4 m grid); searoute snaps to its own network.
Times: the one-off loads (polygons, tiles, point mask) once per process, not counted;
ours = the whole call (coarse / refine / prune, with the cached polygon pieces it
decodes on the way), theirs = the searoute call. One process, pairs in turn. The
clearance column is the certified lower bound on the route's distance to the land
polygons (``usvplan.planning._geodesic.clearance_bound``).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from pyproj import Geod

import usvplan
from usvplan.geo import wrap_lon
from usvplan.maps.coast import _point_mask, land_samples
from usvplan.maps.landtiles import land_pieces
from usvplan.planning._geodesic import clearance_bound, leg_meets_land
from usvplan.planning.ocean import OceanParams, ocean_route

PORTS = {
    "Rotterdam": (51.95, 4.05),
    "Singapore": (1.26, 103.84),
    "Balboa (Panama)": (8.88, -79.52),
    "Shanghai": (31.20, 122.10),
    "Los Angeles": (33.70, -118.25),
    "Tokyo": (35.40, 139.80),
    "New York": (40.50, -73.95),
    "Santos": (-24.05, -46.30),
    "Cape Town": (-33.88, 18.40),
    "Sydney": (-33.85, 151.30),
    "Jebel Ali": (25.05, 55.00),
    "Mumbai": (18.90, 72.75),
    "Gothenburg": (57.65, 11.75),
    "Cuxhaven": (53.90, 8.60),
    "Piraeus": (37.92, 23.60),
    "Marseille": (43.28, 5.30),
    "Galveston": (29.30, -94.70),
    "Veracruz": (19.22, -96.10),
    "Vancouver": (49.30, -123.25),
    "Busan": (35.05, 129.05),
    "Durban": (-29.90, 31.10),
    "Lagos": (6.38, 3.40),
    "Lisbon": (38.65, -9.30),
    "Buenos Aires": (-34.80, -57.90),
    "Honolulu": (21.28, -157.90),
    "San Francisco": (37.78, -122.55),
    "Auckland": (-36.80, 174.85),
    "Colombo": (6.95, 79.82),
    "Hong Kong": (22.25, 114.20),
    "Manila": (14.55, 120.90),
    "Suva": (-18.16, 178.43),
    "Valparaiso": (-33.02, -71.65),
    "Callao": (-12.05, -77.20),
}
PAIRS = [
    ("Rotterdam", "Singapore"),
    ("Balboa (Panama)", "Shanghai"),
    ("Los Angeles", "Tokyo"),
    ("New York", "Rotterdam"),
    ("Santos", "Cape Town"),
    ("Singapore", "Sydney"),
    ("Jebel Ali", "Mumbai"),
    ("Cuxhaven", "Gothenburg"),
    ("Piraeus", "Marseille"),
    ("Galveston", "Veracruz"),
    ("Vancouver", "Busan"),
    ("Durban", "Mumbai"),
    ("Lagos", "Lisbon"),
    ("Buenos Aires", "Santos"),
    ("Honolulu", "San Francisco"),
    ("Auckland", "Sydney"),
    ("Colombo", "Singapore"),
    ("Hong Kong", "Manila"),
    ("Suva", "Honolulu"),
    ("Valparaiso", "Callao"),
]
GEOD = Geod(ellps="WGS84")


def crossings(lat, lon):
    """Legs of the route that meet a land polygon exactly (shapely)."""
    pieces = land_pieces("Osm")
    return sum(
        leg_meets_land(lat[k], lon[k], lat[k + 1], lon[k + 1], pieces) for k in range(len(lat) - 1)
    )


def nearest_water(lat, lon, radius, step=4.0):
    """Distance [m] to the nearest water sample of the OSM point mask on a ``step`` m
    grid within ``radius`` m: the ground truth for a port's offset (0 on water)."""
    if _point_mask("Osm").contains(lon, lat) == 0:
        return 0.0
    d = np.arange(-radius, radius + step, step)
    dx, dy = np.meshgrid(d, d)
    lats = lat + dy.ravel() / 111_132.0
    lons = lon + dx.ravel() / (111_320.0 * np.cos(np.radians(lat)))
    water = ~_point_mask("Osm").contains_many(lons, lats)
    n = int(water.sum())
    if not n:
        return float("nan")
    _, _, dist = GEOD.inv(np.full(n, lon), np.full(n, lat), lons[water], lats[water])
    return float(dist.min())


def geodesic_length(lat, lon):
    return float(GEOD.line_length(np.asarray(lon), np.asarray(lat)))


def theirs(a, b):
    import searoute

    t = time.process_time()
    feature = searoute.searoute([a[1], a[0]], [b[1], b[0]])
    elapsed = time.process_time() - t  # CPU time: the shared machine's load disturbs it less
    lon, lat = np.asarray(feature["geometry"]["coordinates"]).T
    return (lat, wrap_lon(lon)), elapsed


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--coarse-deg", type=float, default=0.05, help="coarse cell [deg]")
    ap.add_argument("--levels", type=int, default=4)
    ap.add_argument("--pairs", type=int, default=len(PAIRS))
    ap.add_argument("--snap", type=float, default=5000.0, help="how far an end may move [m]")
    args = ap.parse_args()
    # the port list gives two decimals (about 1 km) and some points lie inland (Rotterdam
    # 3.0 km): the ends may move 5 km (the CLI's default --snap is 1 nautical mile)
    params = OceanParams(coarse_deg=args.coarse_deg, levels=args.levels, snap_m=args.snap)
    t = time.perf_counter()
    land_pieces("Osm")  # the cache of usvplan.maps.landcache (built once per machine)
    _point_mask("Osm").contains(0.0, 0.0)
    print(f"OSM polygon cache opened: {time.perf_counter() - t:.1f} s (pieces are decoded "
          "as the routes need them: inside ours' times)")  # fmt: skip
    usvplan.plan(usvplan.GridMap(np.zeros((4, 4), bool)), (0, 0), (3, 3), planner="astar")
    print(
        "| pair | ours [km] | searoute [km] | ratio | ours land pts (legs) "
        "| searoute land pts (legs) | ours wall [s] (coarse / refine / prune) | ours CPU [s] "
        "| searoute CPU [s] | port offsets [m] (nearest water) | clearance >= [m] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    ratios, times, cpus, clean = [], [], [], 0
    for name_a, name_b in PAIRS[: args.pairs]:
        a, b = PORTS[name_a], PORTS[name_b]
        t, c = time.perf_counter(), time.process_time()
        route = ocean_route(a, b, params)
        t_ours, c_ours = time.perf_counter() - t, time.process_time() - c
        (slat, slon), t_sr = theirs(a, b)
        sr_len = geodesic_length(slat, slon) / 1000
        sr_land = f"{land_samples(slat, slon, 10.0)[0]} ({crossings(slat, slon)})"
        stages = " / ".join(f"{route.times.get(k, 0.0):.1f}" for k in ("coarse", "refine", "prune"))
        if not route.found:
            print(f"| {name_a} - {name_b} | no path | {sr_len:.0f} | - | - | {sr_land} "
                  f"| {t_ours:.1f} ({stages}) | {c_ours:.1f} | {t_sr:.2f} | - | - |")  # fmt: skip
            continue
        our_len = route.length / 1000
        truth = ", ".join(
            f"{nearest_water(*p, off + 100.0):.0f}"
            for p, off in ((a, route.start_offset), (b, route.goal_offset))
        )
        our_land, _ = land_samples(route.lat, route.lon, 10.0)
        our_legs = crossings(route.lat, route.lon)
        clean += our_land == 0 and our_legs == 0
        ratios.append(our_len / sr_len)
        times.append(t_ours)
        cpus.append((c_ours, t_sr))
        print(
            f"| {name_a} - {name_b} | {our_len:.0f} | {sr_len:.0f} | {our_len / sr_len:.3f} "
            f"| {our_land} ({our_legs}) | {sr_land} | {t_ours:.1f} ({stages}) | {c_ours:.1f} "
            f"| {t_sr:.2f} "
            f"| {route.start_offset:.0f}, {route.goal_offset:.0f} ({truth}) "
            f"| {clearance_bound(route.lat, route.lon, land_pieces('Osm')):.0f} |"
        )
    if ratios:
        print(
            f"\nlength ratio ours/searoute: median {statistics.median(ratios):.3f}, "
            f"max {max(ratios):.3f}; within 2 % or shorter: "
            f"{sum(r <= 1.02 for r in ratios)} of {len(ratios)}; no land sample: {clean}; "
            f"median time ours {statistics.median(times):.1f} s wall, CPU ours/searoute median "
            f"{statistics.median(o / max(t, 1e-3) for o, t in cpus):.1f}"
        )


if __name__ == "__main__":
    main()
