"""Process-level cost of the coastline: `usvplan coast` and `usvplan ocean`, cached vs not.

Run::

    python benchmarks/coast_cache.py [--before /path/to/old/src] [--repeat 3]

Each configuration is a fresh ``usvplan`` process (what a user runs), timed from the
outside (wall clock, and the CPU time it used, which the other jobs of a shared
machine disturb less) with its peak resident memory (``os.wait4``'s usage of the
child). ``after``: this tree, the coastline cache already built (warm); ``cold``:
this tree with an empty cache folder (the one-off build); ``before``: the same
command with ``--before`` (a checkout of the code without the cache) first on the
path, which decodes the wheel's polygons in every process. Ocean: the peer is
``searoute`` between the same two points, timed in this process after one warm-up
call (its network loads once). Medians of ``--repeat`` runs (``--before-repeat`` for
the code without the cache), the configurations in turn.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1] / "src"
COAST = ["coast", "--south", "50.70", "--west", "-1.40", "--north", "50.88", "--east", "-1.12",
         "--resolution", "50"]  # fmt: skip  # the Solent, 20 km x 20 km at 50 m
OCEAN = [("Dover-Calais", (51.05, 1.45), (50.97, 1.80)),
         ("Piraeus-Istanbul", (37.92, 23.60), (40.98, 28.98)),
         ("Sydney-Auckland", (-33.85, 151.30), (-36.80, 174.85))]  # fmt: skip


def run(src: Path, argv: list[str], cache: str) -> tuple[float, float, int, float]:
    """(wall [s], peak RSS [MB], exit status, CPU [s]) of one ``usvplan`` process."""
    env = {**os.environ, "PYTHONPATH": str(src), "USVPLAN_CACHE_DIR": cache}
    t = time.perf_counter()
    child = subprocess.Popen([sys.executable, "-m", "usvplan.cli.main", *argv], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    _, status, usage = os.wait4(child.pid, 0)  # this child's own peak memory
    wall = time.perf_counter() - t
    child.returncode = os.waitstatus_to_exitcode(status)
    return wall, usage.ru_maxrss / 1024.0, child.returncode, usage.ru_utime + usage.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", type=Path, help="src folder of the code without the cache")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--before-repeat", type=int, default=1,
                    help="runs of the code without the cache (each decodes the wheel)")  # fmt: skip
    ap.add_argument("--cold", action="store_true", help="also time one build of the cache")
    args = ap.parse_args()
    warm = os.environ.get("USVPLAN_CACHE_DIR") or tempfile.mkdtemp(prefix="usvplan-cache-")
    out = Path(tempfile.mkdtemp()) / "m.yaml"
    if args.cold:
        cold = tempfile.mkdtemp(prefix="usvplan-cold-")
        wall, rss, code, cpu = run(HERE, [*COAST, str(out)], cold)
        print(f"cold (builds the cache): coast {wall:.1f} s wall, {cpu:.1f} s CPU, {rss:.0f} MB "
              f"peak, exit {code}")  # fmt: skip
    run(HERE, [*COAST, str(out)], warm)  # builds the warm cache if absent
    configs = [("after", HERE)] + ([("before", args.before)] if args.before else [])
    jobs = [("coast", [*COAST, str(out)])] + [
        (name, ["ocean", "--start-geo", f"{a[0]},{a[1]}", "--goal-geo", f"{b[0]},{b[1]}"])
        for name, a, b in OCEAN
    ]
    print("| command | code | wall [s] (median) | CPU [s] (median) | peak RSS [MB] | exit |")
    print("|---|---|---|---|---|---|")
    for job, argv in jobs:
        for label, src in configs:
            count = args.repeat if label == "after" else args.before_repeat
            walls = [run(src, argv, warm) for _ in range(count)]
            med = statistics.median(w[0] for w in walls)
            cpu = statistics.median(w[3] for w in walls)
            rss = statistics.median(w[1] for w in walls)
            print(f"| {job} | {label} | {med:.2f} | {cpu:.2f} | {rss:.0f} | {walls[0][2]} |",
                  flush=True)  # fmt: skip
    import searoute

    searoute.searoute([1.45, 51.05], [1.80, 50.97])  # its network loads once
    for name, a, b in OCEAN:
        t = time.perf_counter()
        searoute.searoute([a[1], a[0]], [b[1], b[0]])
        print(f"searoute {name}: {time.perf_counter() - t:.3f} s (network loaded)")


if __name__ == "__main__":
    main()
