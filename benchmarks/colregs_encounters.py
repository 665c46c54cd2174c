"""Random encounters (``usvplan.colregs.encounters``) judged, by encounter type.

Runs ``--count`` worlds of each kind with the current DWA (``usvplan.simulate``,
colregs off) and/or the stand-in controller of ``colregs_critic_loop.py`` (the COLREGs
cost in closed loop), and prints per kind: runs, collisions, domain intrusions, goal
reached, compliant by the independent judge.

    python benchmarks/colregs_encounters.py --count 50 --seed 0 --controller dwa critic
"""

from __future__ import annotations

import argparse
import collections
import importlib.util
import time
from pathlib import Path

import usvplan
from usvplan.colregs.encounters import KINDS, generate
from usvplan.colregs.imazu import judge_run

LOOP = Path(__file__).resolve().parent / "colregs_critic_loop.py"


def stand_in():
    spec = importlib.util.spec_from_file_location("colregs_critic_loop", LOOP)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=50, help="worlds per kind")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--controller", nargs="+", default=["dwa", "critic"],
                    choices=("dwa", "critic"))  # fmt: skip
    args = ap.parse_args()
    loop = stand_in() if "critic" in args.controller else None
    print("| controller | kind | runs | collisions | domain intrusions | reached | compliant |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for controller in args.controller:
        start = time.perf_counter()
        for kind in KINDS:
            tally = collections.Counter()
            for scenario in generate(kind, args.count, args.seed):
                target = scenario.pop("encounter")["target"]
                if controller == "dwa":
                    result = usvplan.simulate(scenario)
                    verdicts = judge_run(result, [target])
                    tally["reached"] += result.outcome == "reached"
                    tally["collisions"] += result.outcome == "collision"
                else:
                    verdicts, t_end = loop.run_targets([target])
                    tally["reached"] += t_end < scenario["time_limit"]
                    tally["collisions"] += verdicts[0].min_distance < 0.5 * (
                        target["length"] + loop.SC.own_length
                    )
                tally["runs"] += 1
                tally["intrusions"] += verdicts[0].domain_intrusion > 0
                tally["compliant"] += verdicts[0].compliant
            print(
                f"| {controller} | {kind} | {tally['runs']} | {tally['collisions']} "
                f"| {tally['intrusions']} | {tally['reached']} | {tally['compliant']} |"
            )
        print(f"<!-- {controller}: {time.perf_counter() - start:.0f} s wall -->")


if __name__ == "__main__":
    main()
