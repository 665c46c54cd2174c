"""The clearance of an ocean route, leg by leg, with where it falls short.

Each geodesic leg is taken as chords of at most 1 km (within 2 cm of the geodesic,
as :func:`usvplan.planning._geodesic.clearance_bound` does); the nearest land piece
of each chord is found exactly (shapely, in degrees) and its distance ``d`` counted
in metres as ``MIN_RADIUS * radians(d) * cos(|lat| + d)``: a lower bound on the
chord's distance to land. The stretches of consecutive chords below the requested
clearance are reported at their least bound.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["OceanShortfall", "chord_clearances", "shortfalls"]


@dataclasses.dataclass(frozen=True)
class OceanShortfall:
    """A stretch nearer land than asked: its least ``clearance`` [m] (a lower bound)
    at ``(lat, lon)`` [deg], from ``start`` to ``end`` [m] along the route."""

    clearance: float
    lat: float
    lon: float
    start: float
    end: float


def chord_clearances(lat: np.ndarray, lon: np.ndarray, pieces: object) -> tuple[np.ndarray, ...]:
    """``(bound [m], mid-lat, mid-lon [deg], arc length at the chord's start [m])`` of
    every chord of the route through ``(lat, lon)`` [deg] (see the module)."""
    import shapely

    from usvplan.planning._geodesic import MIN_RADIUS, _geodesic_points

    bounds, mids_lat, mids_lon, starts = [], [], [], []
    done = 0.0
    for k in range(len(lat) - 1):
        la, lo, dist = _geodesic_points(lat[k], lon[k], lat[k + 1], lon[k + 1], 1000.0)
        ends = np.column_stack([lo, la])
        chords = shapely.linestrings(np.stack([ends[:-1], ends[1:]], axis=1))
        top = np.maximum(np.abs(la[:-1]), np.abs(la[1:]))
        best = np.full(len(chords), np.inf)
        for shift in (0.0, -360.0, 360.0):  # the parts past 180 degrees, shifted back
            if shift and not ((lo + shift >= -180.0) & (lo + shift <= 180.0)).any():
                continue
            moved = shapely.transform(chords, lambda c, s=shift: c + np.array([s, 0.0]))
            (i, _), d = pieces.polygon_tree.query_nearest(moved, return_distance=True)
            metres = MIN_RADIUS * np.radians(d) * np.cos(np.radians(np.minimum(top[i] + d, 90.0)))
            np.minimum.at(best, i, metres)
        n = len(chords)
        bounds.append(best)
        mids_lat.append(0.5 * (la[:-1] + la[1:]))
        mids_lon.append((0.5 * (lo[:-1] + lo[1:]) + 180.0) % 360.0 - 180.0)
        starts.append(done + np.arange(n) * (dist / n))
        done += dist
    return tuple(np.concatenate(v) if v else np.zeros(0) for v in
                 (bounds, mids_lat, mids_lon, starts))  # fmt: skip


def shortfalls(lat: np.ndarray, lon: np.ndarray, requested: float,
               pieces: object) -> tuple[float, list[OceanShortfall]]:  # fmt: skip
    """``(the route's clearance bound [m], the stretches below requested [m])``."""
    bound, mlat, mlon, start = chord_clearances(lat, lon, pieces)
    if not len(bound):
        return float("inf"), []
    low = bound < requested
    edges = np.flatnonzero(np.diff(np.concatenate([[0], low.astype(int), [0]])))
    out = []
    chord = np.diff(np.append(start, start[-1] + (start[-1] - start[-2] if len(start) > 1
                                                  else 0.0)))  # fmt: skip
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        k = a + int(np.argmin(bound[a:b]))
        out.append(OceanShortfall(float(bound[k]), float(mlat[k]), float(mlon[k]),
                                  float(start[a]), float(start[b - 1] + chord[b - 1])))  # fmt: skip
    return float(bound.min()), out
