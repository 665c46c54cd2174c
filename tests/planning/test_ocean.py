"""Multi-resolution ocean routes (usvplan.planning.ocean) on the OSM coastline.

Ground truth: the full-resolution OSM point mask of roaring-landmask, sampled every
10 m along each leg's geodesic by pyproj's ``Geod.npts`` (``land_samples``, an
independent sampler), and pyproj's geodesic distance between the ends (a lower bound
on any route's length).
"""

import numpy as np
import pytest
from pyproj import Geod

pytest.importorskip("roaring_landmask", reason="optional dependency usvplan[geo] not installed")
pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")

from usvplan.errors import InvalidQuery, InvalidStart, ParameterError
from usvplan.maps.coast import _point_mask, land_samples
from usvplan.maps.landtiles import land_pieces
from usvplan.planning._geodesic import geodesic_length, leg_meets_land
from usvplan.planning.ocean import OceanParams, ocean_route, route_box

SMALL = OceanParams(lat_margin_deg=1.0, lon_margin_deg=1.0)


def direct(a, b):
    return geodesic_length(np.array([a[0], b[0]]), np.array([a[1], b[1]]))


@pytest.mark.parametrize(
    ("name", "a", "b", "most"),
    [
        ("Strait of Gibraltar", (36.0, -6.3), (36.1, -5.0), 1.02),
        ("Suez Canal", (31.35, 32.35), (29.85, 32.55), 1.10),
        ("across the antimeridian", (-15.0, 179.0), (-15.0, -178.0), 1.0001),
    ],
)
def test_routes_are_on_water_and_near_the_geodesic(name, a, b, most):
    mask = _point_mask("Osm")
    assert not mask.contains(a[1], a[0]) and not mask.contains(b[1], b[0])
    route = ocean_route(a, b, SMALL)
    assert route.found, name
    land, total = land_samples(route.lat, route.lon, 10.0)
    assert land == 0 and total > route.length / 10.0 - 1
    assert route.land_legs == ()
    assert (route.lat[0], route.lon[0], route.lat[-1], route.lon[-1]) == pytest.approx(
        (a[0], a[1], b[0], b[1])
    )  # water ends are kept exactly
    assert route.start_offset == 0.0 and route.goal_offset == 0.0
    assert direct(a, b) - 1e-6 <= route.length <= most * direct(a, b)
    assert route.length == pytest.approx(geodesic_length(route.lat, route.lon))
    assert np.all((route.lon >= -180.0) & (route.lon <= 180.0))


def test_suez_route_goes_through_the_canal():
    route = ocean_route((31.35, 32.35), (29.85, 32.55), SMALL)
    # every waypoint within the canal's few kilometres of longitude, north to south
    assert np.all((route.lon > 32.25) & (route.lon < 32.65))
    assert np.all(np.diff(route.lat) < 0.05)


def nearest_water(lat, lon, radius, step=4.0):
    """Distance [m] to the nearest water sample of the point mask on a ``step`` m
    grid within ``radius`` m (an overestimate by at most ``step / sqrt(2)``)."""
    d = np.arange(-radius, radius + step, step)
    dx, dy = np.meshgrid(d, d)
    lats = lat + dy.ravel() / 111_132.0
    lons = lon + dx.ravel() / (111_320.0 * np.cos(np.radians(lat)))
    water = ~_point_mask("Osm").contains_many(lons, lats)
    n = int(water.sum())
    _, _, dist = Geod(ellps="WGS84").inv(np.full(n, lon), np.full(n, lat), lons[water], lats[water])
    return float(dist.min())


def exact_crossings(route):
    pieces = land_pieces("Osm")
    lat, lon = route.lat, route.lon
    return [k for k in range(len(lat) - 1)
            if leg_meets_land(lat[k], lon[k], lat[k + 1], lon[k + 1], pieces)]  # fmt: skip


@pytest.mark.parametrize(
    ("name", "port", "sea", "margin"),
    [
        # Rangitoto Island (Auckland): the Waitemata Harbour is cut from the Manukau by
        # the isthmus, so the way west goes round Northland (the old code moved the
        # port 14.6 km across the isthmus instead)
        ("Auckland", (-36.80, 174.85), (-37.1, 174.4), 3.0),
        ("Hong Kong", (22.25, 114.20), (22.15, 114.30), 1.0),
        ("Rotterdam", (51.95, 4.05), (52.0, 3.9), 1.0),
        ("Gibraltar quay", (36.1405, -5.3530), (36.0, -6.3), 1.0),
    ],
)
def test_an_end_on_land_moves_to_the_nearest_water(name, port, sea, margin):
    assert _point_mask("Osm").contains(port[1], port[0])  # on land
    params = OceanParams(lat_margin_deg=margin, lon_margin_deg=margin, snap_m=5000.0)
    route = ocean_route(port, sea, params)  # Rotterdam's point is 3 km inland: 5 km allowed
    assert route.found, name
    truth = nearest_water(*port, route.start_offset + 100.0)
    # the centre of the nearest 5.5 m cell free of land, on the sea's side
    assert truth - 3.0 <= route.start_offset <= truth + 15.0, name
    assert route.start_offset == pytest.approx(direct(port, (route.lat[0], route.lon[0])))
    assert route.goal_offset == 0.0 and (route.lat[-1], route.lon[-1]) == pytest.approx(sea)
    assert land_samples(route.lat, route.lon, 10.0)[0] == 0
    assert exact_crossings(route) == [] and route.land_legs == ()
    if name == "Auckland":
        assert route.length > 10 * direct(port, sea)  # round North Cape


def test_an_end_farther_from_water_than_its_snap_is_refused():
    with pytest.raises(InvalidStart, match=r"is on land; the nearest open water is 2.99 km away"):
        ocean_route((51.95, 4.05), (52.0, 3.9), OceanParams(lat_margin_deg=1, lon_margin_deg=1))


def test_pieces_join_on_water_along_a_ragged_coast():
    """The Yemeni Red Sea coast where Rotterdam-Singapore kept a leg across land:
    a refinement piece's goal fell into a lagoon and was moved 8 km back along the
    corridor, and the next piece started from it. Every leg is now clear, sampled
    every 10 m and exactly."""
    a, b = (14.9, 42.8), (14.1, 43.1)
    route = ocean_route(a, b, SMALL)
    assert route.found
    assert land_samples(route.lat, route.lon, 10.0)[0] == 0
    assert exact_crossings(route) == [] and route.land_legs == ()
    assert direct(a, b) <= route.length < 1.05 * direct(a, b)


def test_the_same_point_twice_is_refused():
    with pytest.raises(InvalidQuery, match="same point"):
        ocean_route((36.0, -6.3), (36.0, -6.3))


def test_a_point_far_from_any_sea_is_refused():
    with pytest.raises(InvalidStart, match="no open water"):
        ocean_route((23.0, 10.0), (36.0, -6.3), SMALL)  # the middle of the Sahara


def test_a_start_on_land_moves_to_the_nearest_water():
    quay = (36.1405, -5.3530)  # on the Rock of Gibraltar's western shore, on land
    assert _point_mask("Osm").contains(quay[1], quay[0])
    route = ocean_route(quay, (36.0, -6.3), SMALL)
    assert route.found
    assert 0.0 < route.start_offset < 2000.0
    assert land_samples(route.lat, route.lon, 10.0)[0] == 0


CORINTH = ((38.05, 22.85), (37.90, 23.03))  # the Gulf of Corinth to the Saronic Gulf


def test_the_corinth_canal_opens_only_at_the_fourth_level():
    assert not any(_point_mask("Osm").contains(p[1], p[0]) for p in CORINTH)  # both on water
    # 24 m wide: closed in 0.0005-degree (~55 m) cells, open in 0.00005-degree ones
    assert (
        ocean_route(*CORINTH, OceanParams(lat_margin_deg=1.0, lon_margin_deg=1.0, levels=3)).status
        == "no_path"
    )
    route = ocean_route(*CORINTH, SMALL)
    assert route.found
    assert land_samples(route.lat, route.lon, 10.0)[0] == 0
    assert route.length < 1.3 * direct(*CORINTH)  # through the canal, not round the Peloponnese


def test_the_panama_canal_is_land_in_the_osm_coastline():
    # the coastline ends at the locks: Gatun Lake and the Culebra Cut are not sea
    assert _point_mask("Osm").contains(-79.9, 9.2) and _point_mask("Osm").contains(-79.65, 9.05)
    route = ocean_route((8.85, -79.5), (9.45, -79.95), SMALL)
    assert route.status == "no_path"
    assert not route.found and route.length == float("inf")


def test_route_box_takes_the_shorter_way_round():
    assert route_box((0.0, 170.0), (0.0, -170.0), 1.0, 1.0) == (-1.0, 169.0, 1.0, -169.0)
    assert route_box((0.0, -10.0), (0.0, 10.0), 1.0, 1.0) == (-1.0, -11.0, 1.0, 11.0)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"coarse_deg": 5.0},
        {"refine": 1},
        {"levels": 0},
        {"margin": 2.5},
        {"spacing": 0.0},
        {"port_cells": 301},
        {"provider": "Globe"},
        {"max_run": 2000, "refine": 20},  # windows over MAX_WINDOW_CELLS
    ],
)
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(ParameterError):
        OceanParams(**kwargs)


@pytest.mark.parametrize("start", [(95.0, 0.0), (0.0, 200.0), ("x", 0.0), (1.0,), None])
def test_bad_points_are_refused(start):
    with pytest.raises(InvalidStart, match="start"):
        ocean_route(start, (0.0, 1.0))


def test_the_coarse_lattice_is_bounded_before_it_is_built():
    with pytest.raises(ParameterError, match="MAX_COARSE_CELLS"):
        ocean_route((0.0, -100.0), (0.0, 60.0), OceanParams(coarse_deg=0.001))


def test_lattice_land_agrees_with_point_queries_in_every_cell():
    """The lattice's any/all-land masks against the full-resolution point mask.

    The Strait of Gibraltar at Tarifa in 0.05-degree cells, each sampled at 20 x 20
    points: a cell with a land sample must be ``any_land``, an ``all_land`` cell
    must have only land samples, and the strait itself (the lower rows) is water.
    """
    from usvplan.maps.landtiles import lattice_land

    west, south, step, n = -5.75, 35.85, 0.05, 4
    any_land, all_land = lattice_land(west, south, step, step, (n, n))
    assert any_land.shape == all_land.shape == (n, n)
    mask = _point_mask("Osm")
    frac = (np.arange(20) + 0.5) / 20
    for row in range(n):
        for col in range(n):
            lon, lat = np.meshgrid(west + (col + frac) * step, south + (row + frac) * step)
            hits = mask.contains_many(lon.ravel(), lat.ravel())
            assert not hits.any() or any_land[row, col], (row, col)
            assert not all_land[row, col] or hits.all(), (row, col)
    assert not any_land[:3].any()  # 35.85-36.0 N: open water between Spain and Morocco
    assert any_land[3, 2:].all() and not all_land.any()  # Tarifa's point: partly land
