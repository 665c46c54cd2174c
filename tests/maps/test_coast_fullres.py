"""Full-resolution coast grids: narrow passages stay open at 50 m, land stays closed.

The mid-channel points and the axis of each passage (a 2 x ``half`` m line through the
point, bearing from north) were chosen on the OpenStreetMap coastline (the ``osm``
source of roaring-landmask: every point of the line is water there), an independent
survey from the GSHHG shoreline the grids are built from. A passage is open when the
point's cell is water and both ends of the line are in the same water component of
the 50 m grid.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

pytest.importorskip("roaring_landmask", reason="optional dependency usvplan[geo] not installed")
shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")

from usvplan.errors import ParameterError  # noqa: E402
from usvplan.maps.coast import coast_grid, rasterise_land  # noqa: E402

# name: (lat, lon, bearing [deg from north] or None, half length [m], sources keeping it open)
PASSAGES = {
    "Golden Gate": (37.8199, -122.4783, 30, 3200.0, ("osm", "gshhg")),
    "Bosphorus at Rumeli Hisari": (41.0839, 29.0561, None, 0.0, ("gshhg",)),
    "Bosphorus south of Rumeli Hisari": (41.0785, 29.0525, 40, 900.0, ("osm",)),
    "Dardanelles narrows at Canakkale": (40.153, 26.397, 0, 3200.0, ("osm",)),
    "Strait of Messina": (38.22, 15.62, 0, 3200.0, ("osm", "gshhg")),
    "Strait of Gibraltar": (35.95, -5.6, 0, 3200.0, ("osm", "gshhg")),
    "Oresund at Helsingor": (56.04, 12.655, 0, 3200.0, ("osm", "gshhg")),
    "Singapore Strait": (1.2, 103.85, 25, 3200.0, ("osm", "gshhg")),
    "Bab-el-Mandeb": (12.55, 43.3, 0, 3200.0, ("osm", "gshhg")),
    "Kanmon Strait": (33.963, 130.963, 50, 3200.0, ("osm",)),
    "Tacoma Narrows": (47.269, -122.552, 20, 3000.0, ("osm", "gshhg")),
    "Sydney Heads": (-33.8404, 151.285, 160, 800.0, ("osm",)),
    "Port Phillip Heads": (-38.295, 144.625, 55, 3200.0, ("osm", "gshhg")),
    "Uraga Channel": (35.2, 139.75, 0, 3200.0, ("osm", "gshhg")),
    "Strait of Bonifacio": (41.3, 9.2, 0, 3200.0, ("osm", "gshhg")),
    "Chacao Channel": (-41.79, -73.53, 105, 3200.0, ("osm",)),
    "Tsugaru Strait": (41.45, 140.5, 0, 3200.0, ("osm", "gshhg")),
    "Kerch Strait": (45.3, 36.55, 45, 3200.0, ("osm", "gshhg")),
    "Suez Canal at Ismailia": (30.6, 32.315, 20, 3200.0, ("osm",)),
}

LAND = {
    "Alcatraz Island": (37.8267, -122.4230),
    "Angel Island": (37.8609, -122.4327),
    "Rock of Gibraltar": (36.1344, -5.3475),
    "Central Park, Manhattan": (40.7829, -73.9654),
    "Liberty Island": (40.6892, -74.0445),
    "Sentosa": (1.2494, 103.8303),
    "Kronborg, Helsingor": (56.0390, 12.6213),
    "Messina": (38.1938, 15.5540),
    "Sultanahmet, Istanbul": (41.0054, 28.9768),
    "Victoria Peak, Hong Kong": (22.2759, 114.1455),
    "Valletta": (35.8989, 14.5146),
    "Isle of Wight": (50.69, -1.30),
}


def _cell(grid, frame, lat, lon):
    x, y = frame.to_local(np.array([lat]), np.array([lon]))
    return tuple(int(v) for v in grid.world_to_cell(np.array([[x[0], y[0]]]))[0])


def _box(lat, lon, half_deg=0.04):
    dlon = half_deg / math.cos(math.radians(lat))
    return (lat - half_deg, lon - dlon, lat + half_deg, lon + dlon)


OPEN_CASES = [(name, source) for name, entry in PASSAGES.items() for source in entry[4]]


def test_the_lists_are_long_enough():
    assert len({name for name, source in OPEN_CASES if source == "osm"}) >= 15
    assert len(LAND) >= 10


@pytest.mark.parametrize(("name", "source"), OPEN_CASES)
def test_narrow_passages_are_open_at_50_m(name, source):
    lat, lon, bearing, half, _ = PASSAGES[name]
    grid, frame = coast_grid(_box(lat, lon), 50.0, source=source)
    centre = _cell(grid, frame, lat, lon)
    assert grid.is_free(centre)
    if bearing is None:
        return
    x0, y0 = frame.to_local(np.array([lat]), np.array([lon]))
    b = math.radians(bearing)
    dx, dy = half * math.sin(b), half * math.cos(b)
    ends = grid.world_to_cell(np.array([[x0[0] + dx, y0[0] + dy], [x0[0] - dx, y0[0] - dy]]))
    labels, _ = ndimage.label(~grid.occupancy)
    (ax, ay), (bx, by) = ends
    assert labels[ay, ax] != 0
    assert labels[ay, ax] == labels[by, bx] == labels[centre[1], centre[0]]


@pytest.mark.parametrize("source", ["osm", "gshhg"])
@pytest.mark.parametrize("name", LAND)
def test_land_points_are_closed(name, source):
    lat, lon = LAND[name]
    grid, frame = coast_grid(_box(lat, lon, 0.01), 50.0, source=source)
    assert not grid.is_free(_cell(grid, frame, lat, lon))


def test_globe_closes_what_gshhg_keeps_open():
    # The finding: GLOBE (~1 km) marks the middle of the Golden Gate as land.
    lat, lon, *_ = PASSAGES["Golden Gate"]
    box = _box(lat, lon, 0.01)
    globe = pytest.importorskip("global_land_mask", reason="usvplan[coast] not installed")
    del globe
    coarse, frame = coast_grid(box, 50.0, source="globe", samples=1)
    fine, fine_frame = coast_grid(box, 50.0)
    assert not coarse.is_free(_cell(coarse, frame, lat, lon))
    assert fine.is_free(_cell(fine, fine_frame, lat, lon))


def test_antimeridian_box_is_one_grid():
    # Taveuni, Fiji, straddles 180 degrees: land on both sides of the line, sea around.
    grid, frame = coast_grid((-17.05, 179.8, -16.65, -179.8), 500.0)
    width = 2 * 0.2 * 111_320 * math.cos(math.radians(16.85)) / 500  # 0.4 deg of longitude
    assert grid.width == pytest.approx(width, abs=2)
    east = _cell(grid, frame, -16.85, -179.98)  # Taveuni's eastern half (west longitude)
    west = _cell(grid, frame, -16.85, 179.98)  # Taveuni's western half (east longitude)
    assert not grid.is_free(east) and not grid.is_free(west)
    gap = 2 * 0.02 * 111_320 * math.cos(math.radians(16.85)) / 500  # 0.04 deg of longitude
    assert east[0] - west[0] == pytest.approx(gap, abs=1)
    assert grid.is_free(_cell(grid, frame, -16.85, 179.85))  # the sea west of the island
    assert 0.3 < grid.free_fraction < 1.0


@pytest.mark.parametrize(
    ("bounds", "needle"),
    [
        ((30.0, -170.0, 31.0, 20.0), "spans 190 degrees"),
        ((30.0, 10.0, 31.0, 9.0), "spans 359 degrees"),
        ((30.0, 10.0, 31.0, 10.0), "west != east"),
        ((30.0, 10.0, 31.0, 181.0), "west != east"),
    ],
)
def test_boxes_wider_than_180_degrees_are_refused(bounds, needle):
    with pytest.raises(ParameterError, match=needle):
        coast_grid(bounds, 100_000.0)


@pytest.mark.parametrize(
    ("option", "value"),
    [("source", "gebco"), ("land_fraction", 1.5), ("samples", 0), ("projection", "lcc")],
)
def test_bad_options_are_refused(option, value):
    with pytest.raises(ParameterError, match=option):
        coast_grid((37.8, -122.5, 37.81, -122.49), 50.0, **{option: value})


triangles = st.lists(
    st.tuples(st.floats(-1, 9, allow_nan=False), st.floats(-1, 7, allow_nan=False)),
    min_size=3,
    max_size=3,
).filter(lambda p: shapely.Polygon(p).area > 0.05)


@settings(max_examples=60, deadline=None)
@given(triangles)
def test_any_part_rule_blocks_every_cell_with_land_inside(points):
    """A cell overlapping the polygon by more than 1 % of its area is always blocked."""
    polygon = shapely.Polygon(points)
    blocked = rasterise_land([polygon], (6, 8), (0.0, 0.0), 1.0)
    for y in range(6):
        for x in range(8):
            overlap = shapely.box(x, y, x + 1, y + 1).intersection(polygon).area
            if overlap > 1e-2:  # GDAL's touch test may miss a sliver along a cell edge
                assert blocked[y, x], (x, y, overlap)
            if blocked[y, x]:  # and nothing far from the polygon is blocked
                assert shapely.box(x, y, x + 1, y + 1).distance(polygon) < 1e-9


@settings(max_examples=40, deadline=None)
@given(triangles, st.sampled_from([0.25, 0.5, 0.75]))
def test_fraction_rule_matches_the_exact_area(points, fraction):
    """With 16 x 16 samples the measured land fraction is within 1/8 of the exact one."""
    polygon = shapely.Polygon(points)
    blocked = rasterise_land([polygon], (6, 8), (0.0, 0.0), 1.0, fraction, samples=16)
    for y in range(6):
        for x in range(8):
            area = shapely.box(x, y, x + 1, y + 1).intersection(polygon).area
            if area > fraction + 0.125:
                assert blocked[y, x]
            if area < fraction - 0.125:
                assert not blocked[y, x]


@settings(max_examples=40, deadline=None)
@given(triangles)
def test_all_land_rule_blocks_exactly_the_cells_inside(points):
    """land_fraction = 1: blocked cells lie inside the polygon; cells well inside are blocked."""
    polygon = shapely.Polygon(points)
    blocked = rasterise_land([polygon], (6, 8), (0.0, 0.0), 1.0, 1.0)
    for y in range(6):
        for x in range(8):
            square = shapely.box(x, y, x + 1, y + 1)
            if blocked[y, x]:  # GDAL's touch test may miss a shoreline sliver (< 1 %)
                assert square.intersection(polygon).area >= 0.99
            if polygon.boundary.distance(square) > 1e-6 and polygon.contains(square):
                assert blocked[y, x]


def test_cli_geotiff_with_crs_and_refusals(tmp_path, capsys):
    from usvplan.cli.main import main
    from usvplan.maps.georef import load_frame
    from usvplan.maps.io import load_map

    out = tmp_path / "gate.tif"
    argv = ["coast", "--south", "37.78", "--west", "-122.50", "--north", "37.83"]
    assert main([*argv, "--east", "-122.45", "--resolution", "50", str(out)]) == 0
    grid, frame = load_map(out), load_frame(out)
    lat, lon, *_ = PASSAGES["Golden Gate"]
    assert grid.is_free(_cell(grid, frame, lat, lon))
    presidio = _cell(grid, frame, 37.790, -122.460)  # inland in San Francisco's Presidio
    assert 0 <= presidio[0] < grid.width and 0 <= presidio[1] < grid.height
    assert not grid.is_free(presidio)
    wide = ["coast", "--south", "0", "--west", "-170", "--north", "1", "--east", "20"]
    assert main([*wide, "--resolution", "100000", str(tmp_path / "w.yaml")]) == 2
    assert "spans 190 degrees" in capsys.readouterr().err
    assert not (tmp_path / "w.yaml").exists()
    assert main([*argv, "--east", "-122.45", "--resolution", "50", "--source", "x", "y.yaml"]) == 2
