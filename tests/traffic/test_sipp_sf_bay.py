"""SIPP in the closed loop on San Francisco Bay: AIS tracks known ahead (planner: sipp)."""

import pytest

import usvplan
from usvplan.experiments._paths import scenario_path
from usvplan.traffic.scenario import traffic_scenario

pytest.importorskip("global_land_mask", reason="optional dependency usvplan[coast] not installed")

# the AIS tracks are the movers' known futures; lengths on the bay's scale (200 m cells, 8 m/s)
SIPP = {
    "type": "sipp",
    "futures": "known",
    "cruise": 1.0,  # 11 km in the 25 min the AIS data covers: no time to spare
    "margin": 50.0,  # [m] as the DWA's safety margin
    "lead_time": 40.0,
    "replan_period": 60.0,
    "replan_offset": 150.0,
    "replan_drift": 150.0,
}


def test_crossing_on_a_timed_path_among_vessels_whose_tracks_are_known(request):
    data = request.getfixturevalue("shared_data")
    ais = data / "ais" / "marinecadastre_2022-01-03" / "san_francisco_bay.csv"
    sc = traffic_scenario(scenario_path("sf_bay_ais.yaml"), ais_file=ais)
    result = usvplan.simulate({**sc, "planner": SIPP})
    s = result.summary()
    assert s["outcome"] == "reached"
    assert s["min_dist_moving_m"] >= sc["dwa"]["safety_margin"]
    assert s["min_dist_static_m"] >= sc["dwa"]["static_margin"]
    timed = [e for e in result.events if e.kind == "replanned" and e.detail.startswith("timed")]
    assert len(timed) >= 10  # followed and replanned along the way, not a static route
