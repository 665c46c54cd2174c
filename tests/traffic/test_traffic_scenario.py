"""Closed loop on a real coastline among real AIS traffic (San Francisco Bay)."""

import pytest

import usvplan
from usvplan.errors import ScenarioError
from usvplan.experiments._paths import scenario_path
from usvplan.traffic.scenario import traffic_scenario

pytest.importorskip("global_land_mask", reason="optional dependency usvplan[coast] not installed")


@pytest.fixture(scope="module")
def sf_bay(request):
    data = request.getfixturevalue("shared_data")
    ais = data / "ais" / "marinecadastre_2022-01-03" / "san_francisco_bay.csv"
    return traffic_scenario(scenario_path("sf_bay_ais.yaml"), ais_file=ais)


def test_scenario_is_built_in_the_maps_frame(sf_bay):
    grid = sf_bay["map"]
    assert grid.resolution == 200.0
    assert len(sf_bay["obstacles"]) == 23  # vessels faster than 1 kn with a report in the box
    for point in (sf_bay["start"][:2], sf_bay["goal"]):
        assert grid.is_free(grid.world_to_cell(point))  # both on water in the GLOBE mask


def test_crossing_is_safe_among_real_vessels(sf_bay):
    result = usvplan.simulate(sf_bay)
    s = result.summary()
    assert result.outcome == "reached" and not s["collision"]
    assert s["min_dist_moving_m"] >= sf_bay["dwa"]["safety_margin"]
    assert s["min_dist_static_m"] >= sf_bay["dwa"]["static_margin"]


def test_template_errors_name_the_key(tmp_path):
    template = {"coast": {"bounds_deg": [37.7, -122.5, 37.9, -122.3], "resolution": 200.0}}
    with pytest.raises(ScenarioError, match=r"^ais:"):
        traffic_scenario(template)
    template["ais"] = {"min_speed_kn": 1.0, "colour": "red"}
    with pytest.raises(ScenarioError, match=r"^ais\.colour"):
        traffic_scenario(template)
    template["ais"] = {"min_speed_kn": 1.0}
    template["start_latlon"] = [37.8, -122.4, 0.0]
    template["goal_latlon"] = [37.8, -122.4]
    with pytest.raises(ScenarioError, match=r"^ais\.file"):
        traffic_scenario(template)
    template["goal_latlon"] = [38.5, -122.4]
    csv = tmp_path / "a.csv"
    csv.write_text("MMSI,BaseDateTime,LAT,LON,SOG,COG\n1,2022-01-03T00:00:00,37.8,-122.4,5,0\n")
    with pytest.raises(ScenarioError, match=r"^goal_latlon"):
        traffic_scenario(template, ais_file=csv)


@pytest.mark.parametrize(
    ("coast", "needle"),
    [
        (
            {"bounds_deg": [37.7, -122.5, 37.9, -122.3], "resolution": [1]},
            r"^coast\.resolution: expected",
        ),
        ({"bounds_deg": [37.7, -122.5, 37.9, -122.3]}, r"^coast\.resolution: missing"),
        (
            {"bounds_deg": [37.7, -122.5, 37.9, -122.3], "resolution": 0},
            r"^coast\.resolution: must",
        ),
        ({"bounds_deg": [37.9, -122.5, 37.7, -122.3], "resolution": 200.0}, r"^coast\.bounds_deg"),
        ({"bounds_deg": "x", "resolution": 200.0}, r"^coast\.bounds_deg: expected"),
    ],
)
def test_template_numbers_are_checked_before_use(coast, needle):
    template = {"coast": coast, "ais": {}, "start_latlon": [37.8, -122.4, 0.0]}
    template["goal_latlon"] = [37.8, -122.4]
    with pytest.raises(ScenarioError, match=needle):
        traffic_scenario(template)


def test_template_yaml_errors(tmp_path):
    deep = tmp_path / "deep.yaml"
    deep.write_text("coast: " + "[" * 20000)
    with pytest.raises(ScenarioError, match="nested too deeply"):
        traffic_scenario(deep)
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"coast: \xff\xfe")
    with pytest.raises(ScenarioError, match="not a UTF-8 text file"):
        traffic_scenario(binary)
