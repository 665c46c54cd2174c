"""A USV crossing San Francisco Bay among real AIS traffic, on the full-resolution coast.

    python examples/sf_bay_traffic.py --out results/sf_bay [--ais PATH] [--resolution 50]

Run from the repository root: the AIS file defaults to
../shared/data/ais/marinecadastre_2022-01-03/san_francisco_bay.csv (MarineCadastre, not
shipped with usvplan). The coast is the OpenStreetMap shoreline of roaring-landmask
(``usvplan[geo]``) rasterised at ``--resolution`` metres, a cell blocked where any part of
it is land. Writes the files of `usvplan simulate` (``usvplan view results/sf_bay`` replays
them on a latitude/longitude map) and the global route as an ArduPilot/QGroundControl mission
(``route.waypoints``) and as GeoJSON (``route.geojson``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import usvplan
from usvplan._yaml import read_yaml_file
from usvplan.experiments._paths import scenario_path
from usvplan.export import ExportParams, export_route
from usvplan.geo import frame_for_box
from usvplan.traffic.scenario import traffic_scenario
from usvplan.viz.report import write_outputs

DEFAULT_AIS = Path("../shared/data/ais/marinecadastre_2022-01-03/san_francisco_bay.csv")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/sf_bay"))
    parser.add_argument("--ais", type=Path, default=DEFAULT_AIS, help="MarineCadastre AIS CSV")
    parser.add_argument("--resolution", type=float, default=50.0, help="coast cell side [m]")
    args = parser.parse_args()
    template = dict(read_yaml_file(scenario_path("sf_bay_ais.yaml")))
    template["coast"] = {**template["coast"], "resolution": args.resolution}
    scenario = traffic_scenario(template, ais_file=args.ais)
    result = usvplan.simulate(scenario)
    # the frame coast_grid used for this box (the template gives no other)
    frame = frame_for_box(*template["coast"]["bounds_deg"])
    write_outputs(result, args.out, frame=frame)  # run.npz keeps it: `usvplan view` in lat/lon
    speed = ExportParams(speed=float(template["vehicle"]["v_max"]), acceptance_radius=30.0)
    for name in ("route.waypoints", "route.geojson"):
        route = export_route(
            result.path, scenario["map"], frame, args.out / name, speed, planner="hybrid"
        )
    s = result.summary()
    print(
        f"{result.outcome}: {len(scenario['obstacles'])} moving vessels, "
        f"{s['time_s']:.0f} s, closest vessel {s['min_dist_moving_m']:.0f} m, "
        f"closest coast {s['min_dist_static_m']:.0f} m; mission of {len(route.xy)} waypoints, "
        f"{route.length:.0f} m, legs >= {route.clearance:.0f} m from land -> {args.out}"
    )


if __name__ == "__main__":
    main()
