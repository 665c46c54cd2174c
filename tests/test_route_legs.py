"""Leg readings, their spread, split legs and the certified clearance.

Ground truth: closed forms (a parallel is a rhumb line, a rhumb line keeps one
course), the local level frame computed by hand from ECEF coordinates, and shapely
on densified legs and polygons projected to a transverse Mercator frame at the scene
(independent of the certifier's chords, bounds and azimuthal frames).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")
pyproj = pytest.importorskip("pyproj", reason="optional dependency usvplan[geo] not installed")

from usvplan.errors import ParameterError  # noqa: E402
from usvplan.export.certify import certify, polygon_land, reading_polyline  # noqa: E402
from usvplan.export.legs import READINGS, reading_points, split_legs, spread  # noqa: E402

GEOD = pyproj.Geod(ellps="WGS84")

legs = st.tuples(
    st.floats(-70, 70), st.floats(-180, 180), st.floats(-0.6, 0.6), st.floats(-0.6, 0.6)
).map(lambda v: (v[0], v[1], float(np.clip(v[0] + v[2], -80, 80)), v[1] + v[3]))


def test_a_parallel_is_a_rhumb_line_and_the_geodesic_bows_poleward():
    lat, lon = reading_points("rhumb", 60.0, 0.0, 60.0, 10.0, 1000.0)
    assert np.allclose(lat, 60.0, atol=1e-9) and lon[-1] == 10.0
    lat, _ = reading_points("geodesic", 60.0, 0.0, 60.0, 10.0, 1000.0)
    # Clairaut on the sphere: tan(vertex) = tan(60) / cos(5 degrees), to 0.01 degree
    vertex = math.atan(math.tan(math.radians(60)) / math.cos(math.radians(5)))
    assert lat.max() == pytest.approx(math.degrees(vertex), abs=0.01)


@settings(max_examples=30, deadline=None)
@given(legs)
def test_rhumb_points_keep_one_course(leg):
    lat, lon = reading_points("rhumb", *leg, 200.0)
    if len(lat) < 3 or GEOD.inv(leg[1], leg[0], leg[3], leg[2])[2] < 1000:
        return
    az = np.asarray(GEOD.inv(lon[:-1], lat[:-1], lon[1:], lat[1:])[0])
    turn = (az - az[0] + 180.0) % 360.0 - 180.0
    assert np.abs(turn).max() < 1e-3  # degrees: a chord of 200 m turns 1e-5 at most


@settings(max_examples=30, deadline=None)
@given(legs)
def test_local_reading_is_straight_in_the_local_level_frame_at_the_start(leg):
    lat, lon = reading_points("local", *leg, 1000.0)
    ecef = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
    x, y, z = ecef.transform(lon, lat, np.zeros_like(lat))
    p = np.column_stack([x, y, z]) - np.array([x[0], y[0], z[0]])
    phi, lam = math.radians(leg[0]), math.radians(leg[1])
    east = np.array([-math.sin(lam), math.cos(lam), 0.0])
    north = np.array([-math.sin(phi) * math.cos(lam), -math.sin(phi) * math.sin(lam),
                      math.cos(phi)])  # fmt: skip
    en = np.column_stack([p @ east, p @ north])
    d = en[-1] - en[0]
    if np.hypot(*d) < 1.0:
        return
    off = np.abs(d[0] * (en[:, 1] - en[0, 1]) - d[1] * (en[:, 0] - en[0, 0])) / np.hypot(*d)
    assert off.max() < 1e-3 + 1e-9 * np.hypot(*d)  # metres off the straight line


@settings(max_examples=20, deadline=None)
@given(legs)
def test_spread_lies_between_two_independent_measures(leg):
    length = GEOD.inv(leg[1], leg[0], leg[3], leg[2])[2]
    if length < 1.0:
        return
    got = spread(*leg)
    pts = {r: reading_points(r, *leg, length / 64 + 1e-9) for r in READINGS}
    # at most the largest distance between points of the same fraction t of two readings
    upper = 0.0
    for a in READINGS:
        for b in READINGS:
            if len(pts[a][0]) == len(pts[b][0]):
                d = GEOD.inv(pts[a][1], pts[a][0], pts[b][1], pts[b][0])[2]
                upper = max(upper, float(np.max(d)))
    assert got <= upper * 1.01 + 0.05
    # at least how far the rhumb line's middle point is from the geodesic (measured in
    # an azimuthal equidistant frame centred on that point: distances from it exact)
    mid_lat, mid_lon = pts["rhumb"][0][32], pts["rhumb"][1][32]
    g_lat, g_lon = reading_points("geodesic", *leg, length / 2048 + 1e-9)
    frame = pyproj.Proj(f"+proj=aeqd +ellps=WGS84 +lat_0={mid_lat} +lon_0={mid_lon}")
    geodesic = shapely.LineString(np.column_stack(frame(g_lon, g_lat)))
    lower = geodesic.distance(shapely.Point(0.0, 0.0))
    # (spread samples 32 points a reading: it finds the widest gap to 1 %, as it says)
    assert got >= 0.99 * lower - 0.01


@settings(max_examples=10, deadline=None)
@given(st.floats(-60, 60), st.floats(-180, 180), st.floats(20e3, 600e3), st.floats(0, 360),
       st.sampled_from([2.0, 10.0, 50.0]))  # fmt: skip
def test_split_legs_agree_within_the_tolerance_and_stay_on_the_geodesic(lat0, lon0, dist, az, tol):
    lon1, lat1, _ = GEOD.fwd(lon0, lat0, az, dist)
    lat, lon, source, worst = split_legs(np.array([lat0, lat1]), np.array([lon0, lon1]), tol)
    assert worst <= tol and lat[0] == lat0 and lat[-1] == lat1 and lon[-1] == lon1
    assert list(source) == [0] + [1] * (len(lat) - 1)
    for k in range(len(lat) - 1):
        assert spread(lat[k], lon[k], lat[k + 1], lon[k + 1]) <= tol
    # every new point is on the original geodesic: the pieces add up to its length
    pieces = sum(GEOD.inv(lon[k], lat[k], lon[k + 1], lat[k + 1])[2] for k in range(len(lat) - 1))
    assert pieces == pytest.approx(dist, abs=1e-4 * len(lat))


def test_a_tolerance_too_fine_for_the_route_is_refused_before_the_work(monkeypatch):
    import usvplan.export.legs as legs_module

    monkeypatch.setattr(legs_module, "MAX_ROUTE_POINTS", 1000)
    # 10 000 km at 1 cm: about 13 000 waypoints (the spread grows as the square of length)
    expected = r"about 1[0-9]{4} waypoints, more than MAX_ROUTE_POINTS = 1000"
    with pytest.raises(ParameterError, match=expected):
        split_legs(np.array([0.0, 60.0]), np.array([0.0, 100.0]), 0.011)


def _independent(lat, lon, polygons, reading):
    """Distance [m] and land length [m] of one reading, by shapely in a tmerc frame:
    the reading every 10 m, the polygons' edges every 10 m."""
    la, lo, _ = reading_polyline(reading, lat, lon, 10.0)
    frame = pyproj.Proj(f"+proj=tmerc +ellps=WGS84 +lat_0={lat.mean()} +lon_0={lon.mean()}")
    line = shapely.LineString(np.column_stack(frame(lo, la)))
    land = shapely.union_all([
        shapely.transform(shapely.segmentize(p, 1e-4), lambda c: np.column_stack(frame(*c.T)))
        for p in polygons
    ])  # fmt: skip
    return float(line.distance(land)), float(line.intersection(land).length)


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 10_000), st.floats(-60, 60))
def test_certified_clearance_matches_shapely_on_densified_legs(seed, lat0):
    rng = np.random.default_rng(seed)
    scale = 0.02  # degrees: islands of a few km around a route of ~10 km
    polygons = []
    for _ in range(4):
        c = rng.uniform(-4 * scale, 4 * scale, 2)
        r = rng.uniform(0.2, 1.0) * scale
        ang = np.sort(rng.uniform(0, 2 * np.pi, 7))
        ring = np.column_stack([c[0] + r * np.cos(ang), lat0 + c[1] + r * np.sin(ang)])
        polygons.append(shapely.Polygon(ring))
    lat = lat0 + rng.uniform(-5 * scale, 5 * scale, 4)
    lon = rng.uniform(-5 * scale, 5 * scale, 4)
    cert = certify(lat, lon, polygon_land(polygons))
    for reading, check in cert.checks.items():
        distance, on_land = _independent(lat, lon, polygons, reading)
        if check.on_land:
            assert distance < 0.05 and check.land_m == pytest.approx(on_land, rel=0.01, abs=0.5)
        else:
            # 10 m sampling and the 1e-4 degree edges of the independent measure: 2 cm
            assert check.clearance == pytest.approx(distance, abs=0.02 + 1e-5 * distance)
            assert on_land == 0.0


def test_a_leg_past_the_tangent_planes_horizon_has_every_reading_and_is_certified():
    # the planner's raw Balboa - Shanghai route holds such a leg (24.3 N, 111.7 W to
    # 31.1 N, 141.1 E: 10 140 km); the orthographic frame has no point for its far end
    lat1, lon1, lat2, lon2 = 24.31175, -111.72008, 31.105, 141.08543
    ortho = pyproj.Proj(f"+proj=ortho +ellps=WGS84 +lat_0={lat1} +lon_0={lon1}")
    assert not np.isfinite(ortho(lon2, lat2)[0])
    for reading in READINGS:
        lat, lon = reading_points(reading, lat1, lon1, lat2, lon2, 50_000.0)
        assert np.all(np.isfinite(lat)) and np.all(np.isfinite(lon)), reading
        assert (lat[-1], (lon[-1] + 180) % 360 - 180) == pytest.approx((lat2, lon2))
    # read locally, it is the straight line of the start's azimuthal equidistant frame
    lat, lon = reading_points("local", lat1, lon1, lat2, lon2, 50_000.0)
    aeqd = pyproj.Proj(f"+proj=aeqd +ellps=WGS84 +lat_0={lat1} +lon_0={lon1}")
    x, y = aeqd(lon, lat)
    d = np.array([x[-1] - x[0], y[-1] - y[0]])
    off = np.abs(d[0] * (y - y[0]) - d[1] * (x - x[0])) / np.hypot(*d)
    assert off.max() < 1e-3
    # certified under all four readings, against an island beside the leg's start, in
    # chords of 50 km: with one island for all the land, the bounds of the chords tens of
    # degrees from it say little, and every one of them is measured exactly
    island = polygon_land([shapely.box(-111.0, 23.0, -110.5, 23.5)])
    cert = certify(np.array([lat1, lat2]), np.array([lon1, lon2]), island, spacing=50_000.0)
    assert not cert.on_land and 50_000.0 < cert.clearance < 200_000.0
