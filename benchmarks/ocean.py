"""Ocean routes: usvplan on a coarse global coast grid against searoute, for 20 port pairs.

Run::

    python benchmarks/ocean.py [--resolution 5000] [--land-fraction 0.9] [--planner theta_star]

For each pair: a box around both ports (12 degrees of latitude and up to 20 of longitude
of margin; the shorter way round in
longitude, so Pacific crossings cross the antimeridian), the OpenStreetMap coast of
roaring-landmask rasterised on an equidistant cylindrical grid (``--resolution`` m at the
equator; a cell blocked when more than ``--land-fraction`` of it is land, so canals and
straits narrower than a cell can stay open), ports snapped to the nearest water cell,
planned with ``--planner``; the route is converted back to latitude/longitude and its
length measured on the WGS-84 ellipsoid (pyproj.Geod). The peer is ``searoute`` (a
Dijkstra on a maritime network). Both routes are sampled every 10 m on the
full-resolution OSM land mask; the table gives the land samples of each. Times: ours =
rasterise + plan (coast polygons loaded once per process, not counted), theirs = the
searoute call. One process, pairs in turn.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from pyproj import Geod
from scipy import ndimage

import usvplan
from usvplan.geo import wrap_lon
from usvplan.maps.coast import _polygon_index, coast_grid, land_samples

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


def pair_box(a, b, margin=12.0, lon_margin=20.0):
    """(south, west, north, east) around both ports, the shorter way round in longitude."""
    (lat_a, lon_a), (lat_b, lon_b) = a, b
    east_span = (lon_b - lon_a) % 360.0
    west, span = (lon_a, east_span) if east_span <= 180 else (lon_b, 360.0 - east_span)
    south = max(-80.0, min(lat_a, lat_b) - margin)
    north = min(80.0, max(lat_a, lat_b) + margin)
    extra = min(lon_margin, 0.5 * (180.0 - span))
    span += 2 * extra
    west = float(wrap_lon(west - extra))
    return south, west, north, float(wrap_lon(west + span))


def snap(grid, cell):
    """The nearest water cell of ``cell``."""
    _, (iy, ix) = ndimage.distance_transform_edt(grid.occupancy, return_indices=True)
    x, y = cell
    return int(ix[y, x]), int(iy[y, x])


def geodesic_length(lat, lon):
    return float(GEOD.line_length(np.asarray(lon), np.asarray(lat)))


def ours(a, b, args):
    t = time.perf_counter()
    box = pair_box(a, b)
    grid, frame = coast_grid(
        box, args.resolution, land_fraction=args.land_fraction, projection="eqc"
    )
    cells = []
    for lat, lon in (a, b):
        x, y = frame.to_local(np.array([lat]), np.array([lon]))
        c = grid.world_to_cell(np.array([[x[0], y[0]]]))[0]
        c = (min(max(int(c[0]), 0), grid.width - 1), min(max(int(c[1]), 0), grid.height - 1))
        cells.append(snap(grid, c))
    t_grid = time.perf_counter() - t
    result = usvplan.plan(grid, cells[0], cells[1], planner=args.planner)
    elapsed = time.perf_counter() - t
    if not result.found:
        return None, elapsed, t_grid, grid
    # the boat follows the grid's straight legs: densify them to a cell before converting
    dense = [result.path[0]]
    for p, q in zip(result.path[:-1], result.path[1:], strict=True):
        n = max(1, math.ceil(float(np.hypot(*(q - p))) / grid.resolution))
        dense.extend(p + (q - p) * (np.arange(1, n + 1)[:, None] / n))
    dense = np.asarray(dense)
    lat, lon = frame.to_geodetic(dense[:, 0], dense[:, 1])
    return (lat, lon), elapsed, t_grid, grid


def theirs(a, b):
    import searoute

    t = time.perf_counter()
    feature = searoute.searoute([a[1], a[0]], [b[1], b[0]])
    elapsed = time.perf_counter() - t
    lon, lat = np.asarray(feature["geometry"]["coordinates"]).T
    return (lat, wrap_lon(lon)), elapsed


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolution", type=float, default=5000.0, help="cell side [m]")
    ap.add_argument("--land-fraction", type=float, default=1.0)
    ap.add_argument("--planner", default="theta_star")
    ap.add_argument("--pairs", type=int, default=len(PAIRS))
    args = ap.parse_args()
    t = time.perf_counter()
    _polygon_index("Osm")
    print(f"OSM coast polygons loaded once: {time.perf_counter() - t:.1f} s")
    usvplan.plan(usvplan.GridMap(np.zeros((4, 4), bool)), (0, 0), (3, 3), planner=args.planner)
    print(
        "| pair | cells | ours [km] | searoute [km] | ratio | ours land pts | searoute land pts "
        "| ours [s] (grid) | searoute [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    ratios, times = [], []
    for name_a, name_b in PAIRS[: args.pairs]:
        a, b = PORTS[name_a], PORTS[name_b]
        route, t_ours, t_grid, grid = ours(a, b, args)
        (slat, slon), t_sr = theirs(a, b)
        sr_len = geodesic_length(slat, slon) / 1000
        sr_land = land_samples(slat, slon, 10.0)[0]
        if route is None:
            print(f"| {name_a} - {name_b} | {grid.width}x{grid.height} | no path | "
                  f"{sr_len:.0f} | - | - | {sr_land} | {t_ours:.1f} | {t_sr:.2f} |")  # fmt: skip
            continue
        our_len = geodesic_length(*route) / 1000
        our_land, _ = land_samples(*route, 10.0)
        ratios.append(our_len / sr_len)
        times.append(t_ours)
        print(
            f"| {name_a} - {name_b} | {grid.width}x{grid.height} | {our_len:.0f} | {sr_len:.0f} "
            f"| {our_len / sr_len:.3f} | {our_land} | {sr_land} | {t_ours:.1f} ({t_grid:.1f}) "
            f"| {t_sr:.2f} |"
        )
    if ratios:
        print(
            f"\nlength ratio ours/searoute: median {statistics.median(ratios):.3f}, "
            f"max {max(ratios):.3f}; within 2 % or shorter: "
            f"{sum(r <= 1.02 for r in ratios)} of {len(ratios)}; "
            f"median time ours {statistics.median(times):.1f} s"
        )


if __name__ == "__main__":
    main()
