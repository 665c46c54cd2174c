"""Start-up of the CLI: a whole ``usvplan plan`` process against importing its libraries.

Times, as whole processes, interleaved (one of each per round):

* ``usvplan plan scenarios/maps/paper_40x40.txt --start 0,0 --goal 39,39 --planner hybrid
  --json`` (the warm case: numba's cache of the kernels is filled);
* the same with ``USVPLAN_KERNELS=compiled``: every kernel from numba's cache, as
  before the tiered kernels (``usvplan._tiered``): what their rule saves;
* ``python -c "import numpy, scipy, numba"`` (the floor: what any numba program pays).

Prints the medians, the best of each and their ratios to the floor (the target is
1.5x). With ``--cold`` two more runs go with an empty numba cache (``NUMBA_CACHE_DIR``
set to a fresh folder), as on the first run after installing: tiered (a small map
compiles nothing) and with every kernel compiled.

Run::

    python benchmarks/startup.py --rounds 15 --cold
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PLAN = [
    sys.executable,
    "-m",
    "usvplan.cli.main",
    "plan",
    str(ROOT / "scenarios" / "maps" / "paper_40x40.txt"),
    "--start",
    "0,0",
    "--goal",
    "39,39",
    "--planner",
    "hybrid",
    "--json",
]
IMPORTS = [sys.executable, "-c", "import numpy, scipy, numba"]
COMPILED = {**os.environ, "USVPLAN_KERNELS": "compiled"}


def wall(cmd: list[str], env: dict[str, str] | None = None) -> float:
    """Wall time [s] of one whole process (its output discarded; a failure raises)."""
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=15, help="interleaved rounds")
    ap.add_argument("--cold", action="store_true", help="also one run with an empty numba cache")
    args = ap.parse_args()
    wall(PLAN, COMPILED)  # fill the cache (and the OS's file cache) first
    wall(PLAN)
    wall(IMPORTS)
    rows: dict[str, list[float]] = {"tiered": [], "compiled": [], "floor": []}
    for _ in range(args.rounds):
        rows["tiered"].append(wall(PLAN))
        rows["compiled"].append(wall(PLAN, COMPILED))
        rows["floor"].append(wall(IMPORTS))
    floor, floor_best = statistics.median(rows["floor"]), min(rows["floor"])
    names = {
        "tiered": "usvplan plan ... --planner hybrid --json",
        "compiled": "  the same, USVPLAN_KERNELS=compiled",
        "floor": "python -c 'import numpy, scipy, numba'",
    }
    print(f"{'':40s} median   best  ratio (median, best) [s, whole process, {args.rounds} rounds]")
    for key, name in names.items():
        m, b = statistics.median(rows[key]), min(rows[key])
        print(f"{name:40s} {m:6.3f} {b:6.3f}  {m / floor:4.2f} {b / floor_best:4.2f}")
    print("target: usvplan plan within 1.5x of the floor")
    if args.cold:
        for key, env in (("tiered", {}), ("compiled", {"USVPLAN_KERNELS": "compiled"})):
            folder = tempfile.mkdtemp(prefix="usvplan-numba-cache-")
            try:
                cold = wall(PLAN, {**os.environ, **env, "NUMBA_CACHE_DIR": folder})
            finally:
                shutil.rmtree(folder, ignore_errors=True)
            print(f"cold (empty numba cache), {key:8s}: {cold:.3f} s")


if __name__ == "__main__":
    main()
