"""The hybrid global pipeline (improved A* -> prune -> smoothing), stage by stage.

Run:  python benchmarks/pipeline.py [--quick] [--reps N] [--write-docs]

Maps: the paper's 40x40 (scenarios/maps/paper_40x40.txt, (0,0) -> (39,39); the
paper reports 0.143 s in MATLAB, our target is < 2 ms median), seeded
1024x1024 maps (random 25 % and 15 % blocked, seed 1; 120 round islands of
radius 8-45 cells, seed 7 — the generators of benchmarks/planners.py) and the
coast grids of ../shared/data/coast (skipped when absent). Random maps: the
far pair of the largest 4-connected region, improved A* with relaxed endpoints
(on 25 % the safety rules disconnect the map: NO_PATH is the answer). Others:
the lower-left-most and upper-right-most cells (smallest and largest x + y) of the
largest open-water region (cells with all 8 neighbours free, 8-connected). The
paper's radii are in cells, so the pipeline runs with safe radius 0.4, robot
radius 0.1 and margin 0.2 cells times the map's resolution.

Timed per query, interleaved in one process after a warm-up: ``hybrid`` (G2),
``improved_astar+prune+bezier_paper`` (the paper's smoothing) and, as reference
points, plain ``astar`` (octile, no-cut) and ``theta_star``. Medians over the
repetitions; per-stage medians from ``info["stage_times_s"]`` of the hybrid runs.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

import usvplan
from _maps import far_pair4, islands_map, random_map
from usvplan.maps.grid import GridMap
from usvplan.planning import PLANNERS

ROOT = Path(__file__).resolve().parents[1]
COAST = ROOT / ".." / "shared" / "data" / "coast"
PLANNER_NAMES = ("hybrid", "improved_astar+prune+bezier_paper", "astar", "theta_star")


def far_pair(grid):
    """Lower-left-most and upper-right-most cells of the largest open-water region.

    Open water = cells whose 8 neighbours are all free (centre clearance >= 1.5
    cells), 8-connected: improved A*'s rules never bite between such cells, so
    the pair is connected for every planner here.
    """
    core = grid.clearance_field >= 1.5 * grid.resolution
    labels, _ = ndimage.label(core, structure=np.ones((3, 3), dtype=bool))
    big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    ys, xs = np.nonzero(labels == big)
    i, j = np.argmin(xs + ys), np.argmax(xs + ys)
    return (int(xs[i]), int(ys[i])), (int(xs[j]), int(ys[j]))


def cases(quick):
    reps = 3 if quick else 9
    grid40 = usvplan.load_map(ROOT / "scenarios" / "maps" / "paper_40x40.txt")
    yield "paper 40x40", grid40, (0, 0), (39, 39), 200 if not quick else 30
    # random maps: the 4-connected far pair (as benchmarks/planners.py), relaxed endpoints
    for density in (0.25, 0.15):
        grid = GridMap(random_map(density=density))
        yield f"random 1024 {density:.0%} (relaxed)", grid, *far_pair4(grid.occupancy), reps
    grid = GridMap(islands_map())
    yield "islands 1024", grid, *far_pair(grid), reps
    for yaml_file in sorted(COAST.glob("*/*.yaml")) if COAST.is_dir() else []:
        grid = usvplan.load_map(yaml_file)
        yield f"coast {yaml_file.stem}", grid, *far_pair(grid), reps


def bench(grid, start, goal, reps, endpoints="strict"):
    # the paper's radii are in cells: scale them by the resolution (0.4, 0.1, 0.2 cells)
    res = grid.resolution
    radii = {"safe_radius": 0.4 * res, "robot_radius": 0.1 * res, "margin": 0.2 * res}
    radii["endpoints"] = endpoints
    planners = {
        n: PLANNERS.make({"type": n, **radii}) if n in PLANNER_NAMES[:2] else PLANNERS.make(n)
        for n in PLANNER_NAMES
    }
    results = {n: p.plan(grid, start, goal) for n, p in planners.items()}  # warm-up
    times = {n: [] for n in planners}
    stages = {"improved_astar": [], "prune": [], "smooth": []}
    for _ in range(reps):
        for name, planner in planners.items():  # interleaved
            t0 = time.perf_counter()
            r = planner.plan(grid, start, goal)
            times[name].append(time.perf_counter() - t0)
            if name == "hybrid" and r.found:
                for k, v in r.info["stage_times_s"].items():
                    stages[k].append(v)
    med = {n: statistics.median(v) for n, v in times.items()}
    st = {k: statistics.median(v) if v else float("nan") for k, v in stages.items()}
    return med, st, results


def fmt_ms(s):
    return f"{s * 1e3:.3g}" if s == s else "—"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--reps", type=int, default=None, help="repetitions per map")
    ap.add_argument("--write-docs", action="store_true", help="update docs/performance.md")
    args = ap.parse_args()
    head = (
        "| map | cells | hybrid ms | stages A* / prune / G2 ms | paper-smoothing ms | "
        "astar ms | theta* ms | hybrid length m (turns) | astar length m |"
    )
    lines = [head, "|" + "---|" * 9]
    for name, grid, start, goal, reps in cases(args.quick):
        reps = args.reps or reps
        med, st, res = bench(grid, start, goal, reps, "relaxed" if "relaxed" in name else "strict")
        hy, astar = res["hybrid"], res["astar"]
        hy_len = f"{hy.length:.1f} ({hy.turning_points})" if hy.found else str(hy.status)
        line = (
            f"| {name} | {grid.width}x{grid.height} | {fmt_ms(med['hybrid'])} | "
            f"{fmt_ms(st['improved_astar'])} / {fmt_ms(st['prune'])} / {fmt_ms(st['smooth'])} | "
            f"{fmt_ms(med['improved_astar+prune+bezier_paper'])} | {fmt_ms(med['astar'])} | "
            f"{fmt_ms(med['theta_star'])} | {hy_len} | {astar.length:.1f} |"
        )
        print(line if len(lines) > 2 else "\n".join([*lines, line]), flush=True)
        lines.append(line)
    if args.write_docs:
        write_docs("\n".join(lines), args)


def write_docs(table, args):
    from usvplan._atomic import atomic_write_text

    doc = ROOT / "docs" / "performance.md"
    content = doc.read_text(encoding="utf-8")
    head = "## Hybrid global pipeline\n"
    start = content.index(head) + len(head)
    nxt = content.find("\n## ", start)
    end = len(content) if nxt < 0 else nxt + 1
    cmd = "python benchmarks/pipeline.py" + (" --quick" if args.quick else "")
    body = (
        f"\nCommand: `{cmd} --write-docs` (medians; the 40x40 over 200 interleaved runs, "
        "the large maps over 9). The paper reports 0.143 s for its whole pipeline on its "
        "40x40 map (MATLAB 2024a, i5-10300H). Start/goal and radii (0.4/0.1/0.2 cells): "
        "see the script's docstring. `hybrid` = improved A* -> prune -> G2; stage medians "
        "from the hybrid runs. Measured on the shared 2-core machine while other jobs ran: "
        "repeated runs vary by up to ~1.5x (the 40x40 hybrid median ranged 0.6-1.1 ms).\n\n"
        + table
        + "\n\n"
    )
    atomic_write_text(doc, content[:start] + body + content[end:])


if __name__ == "__main__":
    sys.exit(main())
