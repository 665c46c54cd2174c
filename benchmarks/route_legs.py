"""Exported routes under every reading of their legs: 20 ocean port pairs, 10 coastal routes.

Run::

    nice python benchmarks/route_legs.py [--pairs 20] [--coastal 10] [--tolerance 10]

For each route planned by :func:`usvplan.planning.ocean.ocean_route` (the pairs of
``benchmarks/ocean.py`` and ten coastal passages), the waypoints are judged against
the OSM land polygons under the four readings of their legs (geodesic, rhumb, local
tangent-plane straight line, straight in lat/lon) **as the route comes out of the
planner** (what a GPX of it held before) and **as exported** (legs split until the
readings agree within ``--tolerance`` m and half the leg's clearance, the clearance
certified for all four: :func:`usvplan.export.safe.safe_route`).

Independent checks of the exported route, per reading, on every leg that comes
within 2 km of land (the prune's lower bound; the other legs are farther): the
reading sampled every 10 m on roaring-landmask's full-resolution point mask (a
raster structure, not the polygons); and its clearance measured again from those
samples in 1 km pieces,
every polygon within reach found by the STRtree's ``dwithin`` and measured in a
transverse Mercator frame at the piece (not the certifier's chords, bounds and
azimuthal frames). One process, routes in turn (coastal first, then the pairs
shortest first); the one-off loads not counted.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from ocean import PAIRS, PORTS  # the 20 port pairs of benchmarks/ocean.py
from usvplan.export.certify import certify, reading_polyline
from usvplan.export.legs import READINGS
from usvplan.export.route import ExportParams, Route
from usvplan.export.safe import safe_route
from usvplan.maps.coast import _point_mask
from usvplan.maps.landtiles import land_pieces
from usvplan.planning._geodesic import chord_clearance_bounds
from usvplan.planning.ocean import OceanParams, ocean_route

COASTAL = [  # (name, start, goal): passages along coasts and through narrows
    ("Solent: Cowes - Needles", (50.80, -1.30), (50.66, -1.62)),
    ("Oslofjord: Oslo - Drobak", (59.88, 10.72), (59.64, 10.62)),
    ("Saronic: Piraeus - Aegina", (37.93, 23.62), (37.75, 23.42)),
    ("Bosphorus: Kadikoy - Black Sea", (40.99, 28.99), (41.24, 29.13)),
    ("Dardanelles: Gelibolu - Aegean", (40.40, 26.68), (40.00, 26.15)),
    ("Golden Gate: SF Bay - Pacific", (37.81, -122.40), (37.78, -122.62)),
    ("Sydney Heads: Harbour - Tasman", (-33.85, 151.24), (-33.84, 151.34)),
    ("Singapore Strait: west - east", (1.20, 103.65), (1.28, 104.10)),
    ("Strait of Messina", (38.30, 15.66), (38.08, 15.58)),
    ("Oresund: Helsingor - Copenhagen", (56.04, 12.63), (55.70, 12.64)),
]

ISSUE = ("Cape Town - Durban (issue 26's example)", (-33.9, 18.4), (-29.87, 31.05))

PIECE_POINTS = 100
"""Samples per piece of the independent clearance (every 10 m: 1 km pieces)."""


def independent_clearance(lat: np.ndarray, lon: np.ndarray, pieces, bound: float) -> float:
    """Least distance [m] from the samples (10 m apart) to the polygons, measured in a
    transverse Mercator frame per 1 km piece for every polygon within ``bound`` m
    (inf when none is: the clearance is then at least ``bound``)."""
    import shapely
    from pyproj import Proj

    starts = np.arange(0, len(lat) - 1, PIECE_POINTS)
    lines = [np.column_stack([lon[s : s + PIECE_POINTS + 1], lat[s : s + PIECE_POINTS + 1]])
             for s in starts]  # fmt: skip
    top = np.array([np.abs(c[:, 1]).max() for c in lines])
    reach = np.degrees(bound / (6_335_000.0 * np.cos(np.radians(np.minimum(top + 1, 89)))))
    best = math.inf
    for shift in (0.0, -360.0, 360.0):
        geoms = np.array([shapely.LineString(c + np.array([shift, 0.0])) for c in lines])
        piece_idx, poly_idx = pieces.polygon_tree.query(geoms, predicate="dwithin",
                                                        distance=reach)  # fmt: skip
        for i in np.unique(piece_idx):
            c = lines[i] + np.array([shift, 0.0])
            frame = Proj(f"+proj=tmerc +ellps=WGS84 +lat_0={c[:, 1].mean()} "
                         f"+lon_0={c[:, 0].mean()}")  # fmt: skip
            box = shapely.buffer(geoms[i], reach[i]).bounds
            near = shapely.clip_by_rect(pieces.polygons[poly_idx[piece_idx == i]], *box)
            near = shapely.segmentize(near[~shapely.is_empty(near)], 1e-4)
            xy = shapely.transform(near, lambda q, f=frame: np.column_stack(f(*q.T)))
            line = shapely.LineString(np.column_stack(frame(c[:, 0], c[:, 1])))
            best = min(best, float(line.distance(shapely.union_all(xy))))
    return best


NEAR = 2000.0
"""Legs whose lower bound (the prune's degree bound) is below this [m] are sampled
every 10 m for the independent checks; the others are farther than it from land."""


def _near_legs(lat, lon, reading, pieces) -> list[int]:
    la, lo, leg = reading_polyline(reading, lat, lon, 1000.0)
    bounds = chord_clearance_bounds(la, lo, pieces, exact_below=NEAR)  # the same legs
    return sorted({int(k) for k in leg[bounds < NEAR]})


def judge(lat, lon, pieces, mask, cert=None) -> dict[str, dict[str, float]]:
    """Per reading: certified clearance / metres on land, and the independent checks
    (on the legs within :data:`NEAR` of land)."""
    cert = cert or certify(lat, lon, pieces)
    out = {}
    for reading in READINGS:
        check = cert.checks[reading]
        samples, indep = 0, math.inf
        for k in _near_legs(lat, lon, reading, pieces):
            la, lo, _ = reading_polyline(reading, lat[k : k + 2], lon[k : k + 2], 10.0)
            samples += int(np.count_nonzero(mask.contains_many((lo + 180.0) % 360.0 - 180.0, la)))
            if not check.on_land:
                indep = min(indep, independent_clearance(la, lo, pieces, check.clearance + 50.0))
        out[reading] = {"clearance": check.clearance, "land_m": check.land_m,
                        "land_at": check.land_at, "samples_on_land": samples,
                        "independent": indep if not check.on_land else math.nan,
                        "near": check.near}  # fmt: skip
    return out


def as_route(r) -> Route:
    n = len(r.lat)
    return Route(np.full((n, 2), np.nan), np.asarray(r.lat, float), np.asarray(r.lon, float),
                 np.full(n, 2.0), float(r.length), 0.0, 10.0, "ocean")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=len(PAIRS))
    ap.add_argument("--coastal", type=int, default=len(COASTAL))
    ap.add_argument("--issue", type=int, default=1, help="1: also issue 26's example route")
    ap.add_argument("--tolerance", type=float, default=10.0)
    ap.add_argument("--skip-pairs", type=int, default=0,
                    help="leave out the N shortest pairs (already measured)")  # fmt: skip
    ap.add_argument("--snap", type=float, default=5000.0,
                    help="how far an end may move [m] (as benchmarks/ocean.py: some of its "
                    "port positions lie up to 3 km inland)")  # fmt: skip
    args = ap.parse_args()
    t0 = time.perf_counter()
    pieces, mask = land_pieces("Osm"), _point_mask("Osm")
    mask.contains(0.0, 0.0)
    print(f"one-off loads {time.perf_counter() - t0:.1f} s")
    from pyproj import Geod

    pairs = sorted(
        PAIRS[: args.pairs],
        key=lambda p: Geod(ellps="WGS84").inv(
            PORTS[p[0]][1], PORTS[p[0]][0], PORTS[p[1]][1], PORTS[p[1]][0]
        )[2],
    )[args.skip_pairs :]  # short first
    routes = COASTAL[: args.coastal] + [ISSUE] * args.issue
    routes += [(f"{a} - {b}", PORTS[a], PORTS[b]) for a, b in pairs]
    params = ExportParams(leg_tolerance=args.tolerance)
    ocean_params = OceanParams(snap_m=args.snap)
    rows, export_times = [], []
    for name, a, b in routes:
        r = ocean_route(a, b, ocean_params)
        if not r.found:
            print(f"| {name} | no path |")
            continue
        before = judge(r.lat, r.lon, pieces, mask)
        t1 = time.perf_counter()
        safe, cert = safe_route(as_route(r), pieces, params)
        export_times.append(time.perf_counter() - t1)
        after = judge(safe.lat, safe.lon, pieces, mask, cert)
        rows.append((name, r, safe, before, after, export_times[-1]))
        print(row_text(*rows[-1]), flush=True)
    summary(rows, export_times)


def _g(v: float) -> str:
    return "inf" if math.isinf(v) else f"{v:.2f}"


def row_text(name, r, safe, before, after, seconds) -> str:
    land_before = " / ".join(f"{before[k]['land_m']:.0f}" for k in READINGS)
    clear_after = " / ".join(_g(after[k]["clearance"]) for k in READINGS)
    land_after = max(after[k]["land_m"] for k in READINGS)
    samples = sum(after[k]["samples_on_land"] for k in READINGS)
    indep = min(after[k]["independent"] for k in READINGS)
    worst_gap = max(after[k]["clearance"] - after[k]["independent"] for k in READINGS)
    return (f"| {name} | {r.length / 1000:.1f} | {len(r.lat)} -> {len(safe.lat)} | "
            f"{safe.spread:.2f} | {land_before} | {land_after:.0f} | {samples} | {clear_after} | "
            f"{_g(indep)} | {worst_gap:+.3f} | {seconds:.1f} |")  # fmt: skip


def summary(rows, export_times) -> None:
    print(
        "\n| route | km | waypoints (planner -> exported) | worst spread [m] | on land before "
        "[m] (geodesic / rhumb / local / latlon) | on land after [m] | point-mask land "
        "samples after | certified clearance after [m] (geodesic / rhumb / local / latlon) | "
        "independent clearance [m] | certified - independent [m] | split + certify [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        print(row_text(*row))
    on_land_before = sum(any(b[k]["land_m"] > 0 for k in READINGS) for *_, b, _a, _t in rows)
    clean_after = sum(all(a[k]["land_m"] == 0 and a[k]["samples_on_land"] == 0 for k in READINGS)
                      for *_, a, _t in rows)  # fmt: skip
    true = sum(all(a[k]["clearance"] <= a[k]["independent"] + 0.05 for k in READINGS)
               for *_, a, _t in rows)  # fmt: skip
    print(f"\nroutes: {len(rows)}; on land under some reading before: {on_land_before}; "
          f"0 m on land and 0 land samples under every reading after: {clean_after}; "
          f"certified clearance within 5 cm of the independent one or below it, every reading: "
          f"{true}; split + certify median {statistics.median(export_times):.1f} s, "
          f"max {max(export_times):.1f} s")  # fmt: skip


if __name__ == "__main__":
    main()
