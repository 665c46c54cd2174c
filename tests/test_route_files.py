"""Route files: RTZ against IEC 61174's published schema, third-party RTZ files read,
every format written and read back, bad files refused with a typed error.

The RTZ schemas 1.0 and 1.1 and two sample routes are third-party test data
(tests/data/rtz/README.md); lxml validates against the schema.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")
gpxpy = pytest.importorskip("gpxpy", reason="optional dependency usvplan[geo] not installed")
etree = pytest.importorskip("lxml.etree", reason="lxml (test extra) validates RTZ")

from usvplan.errors import RouteFormatError  # noqa: E402
from usvplan.export import EXPORTERS  # noqa: E402
from usvplan.export.readers import read_route  # noqa: E402
from usvplan.export.route import Route  # noqa: E402
from usvplan.export.rtz import read_rtz  # noqa: E402

DATA = Path(__file__).parent / "data" / "rtz"
SCHEMA_10 = DATA / "RTZ_Schema_version_1_0.xsd"


def route(lat, lon, legs="rhumb", clearance=123.4):
    n = len(lat)
    return Route(np.full((n, 2), np.nan), np.asarray(lat, float), np.asarray(lon, float),
                 np.linspace(1.0, 3.0, n), 1000.0, clearance, 10.0, "test route", legs,
                 ("geodesic", "rhumb", "local", "latlon"), 0.5)  # fmt: skip


@pytest.mark.parametrize("legs, geometry", [("rhumb", "Loxodrome"), ("geodesic", "Orthodrome")])
def test_rtz_is_valid_against_the_published_schema(tmp_path, legs, geometry):
    out = tmp_path / "r.rtz"
    r = route([-33.9, -34.5, -34.2, -29.9], [18.4, 20.0, 26.0, 179.9999999999], legs, 2_000.0)
    EXPORTERS[".rtz"](r, out)
    schema = etree.XMLSchema(etree.parse(str(SCHEMA_10)))
    doc = etree.parse(str(out))
    schema.assertValid(doc)
    ns = {"r": "http://www.cirm.org/RTZ/1/0"}
    wps = doc.findall(".//r:waypoint", ns)
    assert [w.get("name") for w in wps] == ["WP0", "WP1", "WP2", "WP3"]
    assert wps[0].find("r:leg", ns) is None  # RTZ: a waypoint's leg is the one arriving at it
    legs_xml = [w.find("r:leg", ns) for w in wps[1:]]
    assert {g.get("geometryType") for g in legs_xml} == {geometry}
    assert {g.get("portsideXTD") for g in legs_xml} == {f"{2_000 / 1852:.5f}"}
    speeds = [float(e.get("speed")) for e in doc.findall(".//r:sheduleElement", ns)]
    assert np.allclose(speeds, r.speed * 3600 / 1852, atol=1e-3)  # knots
    back = read_rtz(out)
    assert np.allclose(back["lat"], r.lat) and back["legs"] == [legs] * 3
    assert back["lon"][-1] == pytest.approx(-180.0)  # the schema's longitude is below 180


def test_an_rtz_xtd_is_capped_at_the_schema_limit(tmp_path):
    EXPORTERS[".rtz"](route([0.0, 1.0], [0.0, 1.0], clearance=1e6), tmp_path / "r.rtz")
    schema = etree.XMLSchema(etree.parse(str(SCHEMA_10)))
    schema.assertValid(etree.parse(str(tmp_path / "r.rtz")))


def test_third_party_rtz_files_are_read():
    mandatory = read_route(DATA / "RTZ1.0MandatoryElementsAndAttributes.rtz")
    assert len(mandatory.lat) == 6
    assert mandatory.lat[0] == 34.25855 and mandatory.lon[1] == -158.686186
    assert mandatory.legs == "rhumb"  # no geometryType anywhere: RTZ's loxodrome
    full = read_rtz(DATA / "RTZ1.1AllOptionalElementsAndAttributes.rtz")
    root = ET.parse(DATA / "RTZ1.1AllOptionalElementsAndAttributes.rtz").getroot()
    ns = {"r": "http://www.cirm.org/RTZ/1/1"}
    positions = root.findall(".//r:waypoint/r:position", ns)
    assert np.allclose(full["lat"], [float(p.get("lat")) for p in positions])
    declared = [w.find("r:leg", ns) for w in root.findall(".//r:waypoint", ns)][1:]
    default = root.find(".//r:defaultWaypoint/r:leg", ns).get("geometryType")
    expect = [{"Loxodrome": "rhumb", "Orthodrome": "geodesic"}[
        (g.get("geometryType") if g is not None and g.get("geometryType") else default)]
        for g in declared]  # fmt: skip
    assert full["legs"] == expect


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda t: t.replace('id="2"', 'id="11"'), "repeated"),
        (lambda t: t.replace('<waypoint id="2">', "<waypoint>"), "id"),
        (lambda t: t.replace('lat="22.2433308"', 'lat="95"'), "outside"),
        (lambda t: t.replace('routeName="RTZ1.0MandatoryElementsAndAttributes"', ""), "routeName"),
        (lambda t: t.replace("http://www.cirm.org/RTZ/1/0", "http://example.org/x"), "not an RTZ"),
        (lambda t: t[: len(t) // 2], "not a readable XML"),
    ],
)
def test_bad_rtz_files_are_refused(tmp_path, change, message):
    text = (DATA / "RTZ1.0MandatoryElementsAndAttributes.rtz").read_text()
    (tmp_path / "bad.rtz").write_text(change(text))
    with pytest.raises(RouteFormatError, match=message):
        read_route(tmp_path / "bad.rtz")


@pytest.mark.parametrize("suffix", [".gpx", ".geojson", ".rtz", ".kml", ".waypoints"])
def test_every_format_reads_back_its_waypoints_and_legs(tmp_path, suffix):
    r = route([50.0, 50.2, 50.1, 49.9], [-1.0, -0.5, 0.3, 1.1], "geodesic")
    out = tmp_path / f"r{suffix}"
    EXPORTERS[suffix](r, out)
    back = read_route(out)
    assert np.allclose(back.lat, r.lat, atol=1e-6) and np.allclose(back.lon, r.lon, atol=1e-6)
    assert back.legs == ("local" if suffix == ".waypoints" else "geodesic")
    if suffix == ".waypoints":  # the mission itself has no room: the statement is beside it
        side = json.loads(Path(f"{out}.legs.json").read_text())
        assert side["clearance"] == 123.4 and side["legs"] == "local"


def test_gpx_and_kml_state_the_legs_and_the_clearance(tmp_path):
    r = route([50.0, 50.2], [-1.0, -0.5])
    EXPORTERS[".gpx"](r, tmp_path / "r.gpx")
    rte = gpxpy.parse((tmp_path / "r.gpx").read_text()).routes[0]
    assert "legs are rhumb lines" in rte.description
    assert "clearance 123.40 m holds for legs read as geodesic, rhumb, local, latlon" in (
        rte.description
    )
    EXPORTERS[".kml"](r, tmp_path / "r.kml")
    root = ET.parse(tmp_path / "r.kml").getroot()
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    line = root.find(".//k:LineString/k:coordinates", ns).text.split()
    lon, lat = np.array([[float(v) for v in c.split(",")] for c in line]).T
    assert len(line) > 2 and (lat[0], lon[0], lat[-1], lon[-1]) == (50.0, -1.0, 50.2, -0.5)
    # the drawn line is the rhumb line: one course from end to end (the constant-azimuth
    # check of tests/test_route_legs.py, here on the file's own points)
    import pyproj

    az = pyproj.Geod(ellps="WGS84").inv(lon[:-1], lat[:-1], lon[1:], lat[1:])[0]
    assert np.ptp(az) < 1e-3


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("x.gpx", "<gpx><rte><rtept lat='1' lon='2'/></rte></gpx>", "fewer than two"),
        ("x.gpx", "not xml", "GPX"),
        ("x.geojson", '{"type": "Point", "coordinates": [0, 0]}', "LineString"),
        ("x.geojson", "{", "GeoJSON"),
        ("x.waypoints", "QGC WPL 110\n0\t1\t0\t16\n", "WPL"),
        ("x.kml", "<kml xmlns='http://www.opengis.net/kml/2.2'/>", "no route"),
        ("x.csv", "", "unknown route format"),
    ],
)
def test_bad_route_files_are_refused(tmp_path, name, text, message):
    (tmp_path / name).write_text(text)
    with pytest.raises(RouteFormatError, match=message):
        read_route(tmp_path / name)
