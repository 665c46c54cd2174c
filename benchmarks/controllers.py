"""Two controllers through the same simulator: the DWA against pure pursuit with braking.

The same scenarios (the paper's dynamic case, ``--count`` generated post-clutter worlds
and ``--arenas`` arenas of moving discs, seed ``--seed``) are run once with each
registered controller named in ``--controllers`` (default ``dwa pure_pursuit``), each
with its own defaults: only ``controller:`` is replaced (a world's ``dwa:`` block is
kept for the DWA and dropped for the others, whose defaults keep the same margins).
Both get the same global route, the same snapshots of the movers (positions and
velocities, no futures) and the same physics. Prints one markdown row per
controller and world family: outcome rates, the mean time to the goal over the time at
full speed along the hull-feasible shortest path, the least gap to the map and to a
mover [m], and the median wall time per run.

Run::

    python benchmarks/controllers.py --count 20 --arenas 10 --out /tmp/controllers
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from clutter import full_speed_time
from usvplan._yaml import read_yaml_file
from usvplan.sim.scenario import Scenario
from usvplan.sim.simulator import run
from usvplan.worlds.io import write_worlds

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
OUTCOMES = ("reached", "collision", "timeout", "no_path", "gave_up")


def with_controller(path: Path, name: str) -> Scenario:
    data = dict(read_yaml_file(path))
    if name != "dwa":
        data.pop("dwa", None)
    data["controller"] = name
    return Scenario.from_dict(data, base_dir=path.parent, source=str(path))


def row(name: str, family: str, results: list, ideal: list[float], walls: list[float]) -> str:
    n = len(results)
    rates = [sum(r.outcome == k for r in results) / n for k in OUTCOMES]
    ratios = [r.trace["t"][-1] / i for r, i in zip(results, ideal, strict=True) if r.reached]
    gaps = [float(r.trace["dist_static"].min()) for r in results]
    moving = [float(r.trace["dist_moving"].min()) for r in results]
    mean = f"{statistics.mean(ratios):.2f}" if ratios else "-"
    least_moving = f"{min(moving):.2f}" if all(m < float("inf") for m in moving) else "-"
    return (
        f"| {name} | {family} | {n} | "
        + " | ".join(f"{v:.2f}" for v in rates)
        + f" | {mean} | {min(gaps):.3f} | {least_moving} | {statistics.median(walls):.2f} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=20, help="post-clutter worlds")
    ap.add_argument("--arenas", type=int, default=10, help="arenas of moving discs")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--controllers", nargs="+", default=["dwa", "pure_pursuit"])
    ap.add_argument("--out", type=Path, required=True, help="folder for the generated worlds")
    args = ap.parse_args()
    families = {
        "paper dynamic": [SCENARIOS / "paper_dynamic.yaml"],
        "clutter": write_worlds("clutter", args.count, args.seed, args.out / "clutter"),
        "arenas": write_worlds("dynamic", args.arenas, args.seed, args.out / "arenas"),
    }
    head = "| controller | worlds | n | " + " | ".join(OUTCOMES)
    head += " | time / full-speed time | least map gap [m] | least mover gap [m] | wall [s] |"
    lines = [head, "|" + "---|" * (len(OUTCOMES) + 7)]
    for family, paths in families.items():
        ideal = [full_speed_time(Scenario.from_yaml(p)) for p in paths]
        for name in args.controllers:  # interleaved: one family at a time, both controllers
            results, walls = [], []
            for p in paths:
                sc = with_controller(Path(p), name)
                t0 = time.perf_counter()
                results.append(run(sc))
                walls.append(time.perf_counter() - t0)
            lines.append(row(name, family, results, ideal, walls))
            print(lines[-1], flush=True)
    print("\n" + "\n".join(lines))


if __name__ == "__main__":
    main()
