"""A USV crossing San Francisco Bay among real AIS traffic, on the real coastline.

    python examples/sf_bay_traffic.py --out results/sf_bay [--ais PATH]

Run from the repository root: the AIS file defaults to
../shared/data/ais/marinecadastre_2022-01-03/san_francisco_bay.csv (MarineCadastre, not
shipped with usvplan). Writes the files of `usvplan simulate`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import usvplan
from usvplan.experiments._paths import scenario_path
from usvplan.traffic.scenario import traffic_scenario
from usvplan.viz.report import write_outputs

DEFAULT_AIS = Path("../shared/data/ais/marinecadastre_2022-01-03/san_francisco_bay.csv")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/sf_bay"))
    parser.add_argument("--ais", type=Path, default=DEFAULT_AIS, help="MarineCadastre AIS CSV")
    args = parser.parse_args()
    scenario = traffic_scenario(scenario_path("sf_bay_ais.yaml"), ais_file=args.ais)
    result = usvplan.simulate(scenario)
    write_outputs(result, args.out)
    s = result.summary()
    print(
        f"{result.outcome}: {len(scenario['obstacles'])} moving vessels, "
        f"{s['time_s']:.0f} s, closest vessel {s['min_dist_moving_m']:.0f} m, "
        f"closest coast {s['min_dist_static_m']:.0f} m -> {args.out}"
    )


if __name__ == "__main__":
    main()
