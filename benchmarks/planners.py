"""Global planners against C/C++ peers: tcod (CustomGraph, no-cut) and pyastar2d.

Run:  python benchmarks/planners.py [--quick] [--reps N] [--write-docs]

* usvplan ``astar`` (octile, no-cut) and ``jps``;
* tcod 21 ``CustomGraph`` + ``Pathfinder`` (C): 8 edges, the diagonal ones with a
  per-node ``condition`` (both orthogonal cells free) = our no-cut rule; integer
  edge costs 2378/3363 (3363/2378 = 1.4142136, the Pell approximation of sqrt2)
  and the matching A* heuristic. Its graph is built once per map (not timed);
  a query = ``Pathfinder`` + ``add_root`` + ``path_to``.
* pyastar2d 1.x (C++): 8-connected WITH corner cutting and diagonal cost 1 (it
  weighs a step by the cell entered), so it solves an easier, different
  problem; its times are indicative only.

All peers run in one process, interleaved query by query, after a warm-up;
figures are medians over the repetitions. ns/expansion = our median time /
our expansions. Peak memory = tracemalloc peak of one ``plan()`` call / cells.
Moving AI: every scenario of every map in ../shared/data/movingai (``--quick``:
a seeded sample of 100 per map), lengths checked against the ``.scen`` values.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

from _maps import far_pair4, islands_map, random_map
from usvplan.maps.grid import GridMap
from usvplan.planning import PLANNERS

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / ".." / "shared" / "data" / "movingai"
MOVINGAI = [
    ("dao/arena.map", "dao/arena.map.scen"),
    ("dao/lak304d.map", "dao/lak304d.map.scen"),
    ("small/random-32-32-20.map", "small/random-32-32-20-random-1.scen"),
    ("street/Boston_0_256.map", "street/Boston_0_256.map.scen"),
    ("random/random512-20-0.map", "random/random512-20-0.map.scen"),
    ("maze/maze512-1-0.map", "maze/maze512-1-0.map.scen"),
]
CARD, DIAG = 2378, 3363


class Tcod:
    """tcod CustomGraph with the no-cut rule as per-direction conditions (ij order)."""

    def __init__(self, occ):
        import tcod.path

        self.tcod = tcod.path
        free = ~occ
        cost = free.astype(np.int32)
        graph = tcod.path.CustomGraph(occ.shape)
        padded = np.pad(free, 1)
        h, w = occ.shape
        for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            graph.add_edge((di, dj), CARD, cost=cost)
        for di, dj in ((-1, -1), (-1, 1), (1, -1), (1, 1)):
            side_i = padded[1 + di : 1 + di + h, 1 : 1 + w]
            side_j = padded[1 : 1 + h, 1 + dj : 1 + dj + w]
            graph.add_edge((di, dj), DIAG, cost=cost, condition=side_i & side_j)
        graph.set_heuristic(cardinal=CARD, diagonal=DIAG)
        self.graph = graph

    def plan(self, start, goal):
        pf = self.tcod.Pathfinder(self.graph)
        pf.add_root((start[1], start[0]))
        return pf.path_to((goal[1], goal[0]))  # (i, j) = (y, x) rows, start included


class PyAstar:
    def __init__(self, occ):
        import pyastar2d

        self.astar = pyastar2d.astar_path
        self.weights = np.where(occ, np.inf, 1.0).astype(np.float32)

    def plan(self, start, goal):
        return self.astar(self.weights, (start[1], start[0]), (goal[1], goal[0]), True)


def octile_length(path_ij):
    if path_ij is None or len(path_ij) < 2:
        return math.inf if path_ij is None or len(path_ij) == 0 else 0.0
    d = np.abs(np.diff(np.asarray(path_ij), axis=0)).sum(axis=1)
    return float(np.sum(np.where(d == 2, math.sqrt(2.0), 1.0)))


def peak_bytes(planner, grid, start, goal):
    tracemalloc.start()
    planner.plan(grid, start, goal)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def bench_map(label, occ, reps):
    grid = GridMap(occ)
    start, goal = far_pair4(occ)
    ours = {name: PLANNERS.make(name) for name in ("astar", "jps")}
    peers = {"tcod CustomGraph": Tcod(occ), "pyastar2d (cut, unit diag)": PyAstar(occ)}
    runners = {f"usvplan {n}": (lambda p=p: p.plan(grid, start, goal)) for n, p in ours.items()}
    runners.update({n: (lambda p=p: p.plan(start, goal)) for n, p in peers.items()})
    results = {name: run() for name, run in runners.items()}  # warm-up
    times = {name: [] for name in runners}
    for _ in range(reps):
        for name, run in runners.items():
            t0 = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - t0)
    med = {name: statistics.median(v) for name, v in times.items()}
    a = results["usvplan astar"]
    rows = []
    for name in runners:
        r = results[name]
        length = r.length if hasattr(r, "length") else octile_length(r)
        rows.append((name, med[name], length))
    cells = occ.size
    from usvplan.planning._paths import padded_state
    from usvplan.planning.jps import straight_tables

    state, wp = padded_state(grid)
    table_s = []
    for _ in range(3):
        t0 = time.perf_counter()
        straight_tables(state, wp)
        table_s.append(time.perf_counter() - t0)
    return {
        "jps_table_s": statistics.median(table_s),
        "label": label,
        "start": start,
        "goal": goal,
        "rows": rows,
        "astar_expansions": a.expansions,
        "jps_expansions": results["usvplan jps"].expansions,
        "ns_per_expansion": 1e9 * med["usvplan astar"] / a.expansions,
        "astar_over_tcod": med["usvplan astar"] / med["tcod CustomGraph"],
        "astar_over_jps": med["usvplan astar"] / med["usvplan jps"],
        # on a fresh GridMap, so that JPS's per-map jump tables are built and counted
        "peak_bytes_per_cell": {
            n: peak_bytes(p, GridMap(occ), start, goal) / cells for n, p in ours.items()
        },
    }


def bench_movingai(limit):
    from usvplan.cli.bench import _optimal_fields, printed_tolerances
    from usvplan.maps.formats.movingai import read_movingai_map, read_scen

    out = []
    for map_name, scen_name in MOVINGAI:
        grid = read_movingai_map(DATA / map_name)
        scen = read_scen(DATA / scen_name, grid.height, width=grid.width)
        tols = printed_tolerances(_optimal_fields(str(DATA / scen_name)))
        if limit is not None and len(scen) > limit:
            picks = np.random.default_rng(5).choice(len(scen), size=limit, replace=False)
            scen = [scen[i] for i in sorted(picks)]
        occ = grid.occupancy
        ours = {n: PLANNERS.make(n) for n in ("astar", "jps", "dijkstra")}
        tc = Tcod(occ)
        for p in ours.values():
            p.plan(grid, scen[0].start, scen[0].goal)
        tc.plan(scen[0].start, scen[0].goal)
        times = {f"usvplan {n}": [] for n in ours}
        times["tcod CustomGraph"] = []
        bad = dict.fromkeys(times, 0)
        for sc in scen:
            tol = max(1e-6 * sc.optimal, tols[sc.index])
            for name in times:
                t0 = time.perf_counter()
                if name == "tcod CustomGraph":
                    length = octile_length(tc.plan(sc.start, sc.goal))
                else:
                    length = ours[name.split()[1]].plan(grid, sc.start, sc.goal).length
                times[name].append(time.perf_counter() - t0)
                bad[name] += abs(length - sc.optimal) > tol
        out.append(
            {
                "map": map_name,
                "count": len(scen),
                "median_s": {n: statistics.median(v) for n, v in times.items()},
                "total_s": {n: sum(v) for n, v in times.items()},
                "mismatches": bad,
            }
        )
    return out


def report(maps, movingai, command):
    lines = [
        f"Command: `{command}` (numba kernels cached; medians; one process, interleaved).",
        "",
        "tcod = `tcod.path.CustomGraph` + `Pathfinder` (C), no-cut via per-direction conditions,",
        f"integer costs {CARD}/{DIAG}, A* heuristic; pyastar2d = C++ A*, 8-connected WITH corner",
        "cutting and diagonal cost 1: a different, easier problem, its times are indicative only.",
        "",
    ]
    rnd, isl = maps[0], maps[1]
    mem = max(b for m in maps for b in m["peak_bytes_per_cell"].values())
    lines += [
        "Targets of issue 3 on this machine:",
        "",
        f"- octile no-cut A* on the 1024x1024 random map: {rnd['astar_over_tcod']:.2f}x tcod "
        f"CustomGraph's time (target <= 0.5) and {rnd['ns_per_expansion']:.0f} ns per expanded "
        "node (target <= 150);",
        f"- JPS {isl['astar_over_jps']:.1f}x faster than A* on the islands map (target >= 5);",
        f"- peak memory at most {mem:.1f} bytes per cell (target < 100);",
    ]
    if movingai:
        total = sum(r["count"] for r in movingai)
        wrong = sum(r["mismatches"][n] for r in movingai for n in r["mismatches"] if "usvplan" in n)
        lines.append(
            f"- Moving AI: {total} scenarios x (astar, jps, dijkstra), {wrong} lengths off the "
            ".scen optimal."
        )
    lines.append("")
    for m in maps:
        lines += [
            f"### {m['label']} (start {m['start']}, goal {m['goal']})",
            "",
            "| planner | median time [ms] | length [cells] | time / usvplan astar |",
            "|---|---:|---:|---:|",
        ]
        base = next(t for n, t, _ in m["rows"] if n == "usvplan astar")
        for name, t, length in m["rows"]:
            lines.append(f"| {name} | {1e3 * t:.2f} | {length:.4f} | {t / base:.2f} |")
        mem = ", ".join(f"{n} {b:.1f}" for n, b in m["peak_bytes_per_cell"].items())
        lines += [
            "",
            f"- usvplan astar: {m['astar_expansions']} expansions, "
            f"**{m['ns_per_expansion']:.0f} ns per expanded node** (whole `plan()` call); "
            f"astar / tcod time = **{m['astar_over_tcod']:.2f}**",
            f"- jps: {m['jps_expansions']} jump points; astar / jps time = "
            f"**{m['astar_over_jps']:.1f}x** (its per-map straight-jump tables take "
            f"{1e3 * m['jps_table_s']:.1f} ms to build, once per GridMap, not in these times)",
            f"- peak memory of the first `plan()` call on a map [bytes per cell]: {mem} "
            "(jps includes its per-map straight-jump tables, 16 bytes per cell, built once "
            "and kept on the GridMap; later queries on the same map allocate 13)",
            "",
        ]
    if movingai:
        lines += [
            "### Moving AI maps (lengths vs the .scen optimal)",
            "",
            "| map | scenarios | astar median [ms] | jps median [ms] | dijkstra median [ms] "
            "| tcod median [ms] | mismatches astar / jps / dijkstra / tcod |",
            "|---|---:|---:|---:|---:|---:|---|",
        ]
        for r in movingai:
            med, bad = r["median_s"], r["mismatches"]
            names = ("usvplan astar", "usvplan jps", "usvplan dijkstra", "tcod CustomGraph")
            cols = " | ".join(f"{1e3 * med[n]:.3f}" for n in names)
            errs = " / ".join(str(bad[n]) for n in names)
            lines.append(f"| {r['map']} | {r['count']} | {cols} | {errs} |")
        lines.append("")
    return "\n".join(lines)


def write_docs(text):
    from usvplan._atomic import atomic_write_text

    doc = ROOT / "docs" / "performance.md"
    content = doc.read_text()
    head = "## Global planners\n"
    start = content.index(head) + len(head)
    nxt = content.find("\n## ", start)
    end = len(content) if nxt < 0 else nxt + 1
    atomic_write_text(doc, content[:start] + "\n" + text.strip() + "\n\n" + content[end:])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions and scenarios")
    ap.add_argument("--reps", type=int, help="repetitions per 1024x1024 map (default 15, quick 5)")
    ap.add_argument("--write-docs", action="store_true", help="update docs/performance.md")
    args = ap.parse_args()
    reps = args.reps or (5 if args.quick else 15)
    maps = [
        bench_map("1024x1024 random, 25 % blocked (seed 1)", random_map(), reps),
        bench_map("1024x1024 open water with 120 islands (seed 7)", islands_map(), reps),
    ]
    movingai = bench_movingai(100 if args.quick else None) if DATA.is_dir() else []
    command = "python benchmarks/planners.py" + (" --quick" if args.quick else "")
    command += " --write-docs" if args.write_docs else ""
    if args.reps:
        command += f" --reps {args.reps}"
    text = report(maps, movingai, command)
    print(text)
    if args.write_docs:
        write_docs(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
