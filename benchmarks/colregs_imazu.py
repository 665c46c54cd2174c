"""The 22 Imazu encounters with the current DWA, judged by ``usvplan.colregs.judge``.

Prints the markdown table of ``docs/colregs.md``: per case the outcome, least centre
distance to a target, deepest ship-domain intrusion, time lost against the straight
run, the largest course change (+ = starboard) and the judge's verdict per target.
The scenarios are ``usvplan.experiments.imazu.vessel_scenario`` at ``--scale`` (usv,
coastal, ship: only the ships' sizes and speeds differ), COLREGs critic on unless
``--off``; extra scenario keys can be given as YAML::

    python benchmarks/colregs_imazu.py [--scale ship] [--off] [--set '{...}'] [--cases 1:23]
"""

from __future__ import annotations

import argparse
import time

import yaml

from usvplan.colregs.imazu import SCALES
from usvplan.experiments.imazu import run_case


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="1:23", help="range a:b of case numbers")
    ap.add_argument("--set", default="{}", help="YAML mapping of scenario keys to override")
    ap.add_argument("--scale", choices=tuple(SCALES), default="usv", help="ships' sizes, speeds")
    ap.add_argument("--off", action="store_true", help="COLREGs critic off")
    args = ap.parse_args()
    lo, hi = (int(v) for v in args.cases.split(":"))
    overrides = yaml.safe_load(args.set) or {}
    print("| case | outcome | least distance [m] | domain intrusion [m] | time lost [s] "
          "| course change [deg] | verdicts (judge) |")  # fmt: skip
    print("|---:|---|---:|---:|---:|---:|---|")
    tally = {"compliant": 0, "collision": 0, "intrusion": 0}
    start = time.perf_counter()
    for case in range(lo, hi):
        row = run_case(case, not args.off, SCALES[args.scale], **overrides)
        verdicts = row["verdicts"]
        print(f"| {case} | {row['outcome']} | {row['min_distance_m']:.1f} "
              f"| {row['domain_intrusion_m']:.1f} | {row['time_lost_s']:.1f} "
              f"| {row['course_change_deg']:+.1f} | {verdicts} |")  # fmt: skip
        tally["compliant"] += row["compliant"]
        tally["collision"] += row["outcome"] == "collision"
        tally["intrusion"] += row["domain_intrusion_m"] > 0
    n = hi - lo
    print(f"\n{tally['compliant']} of {n} cases compliant for every target, "
          f"{tally['collision']} collisions, {tally['intrusion']} with a domain intrusion "
          f"({time.perf_counter() - start:.0f} s wall)")  # fmt: skip


if __name__ == "__main__":
    main()
