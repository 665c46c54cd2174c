"""Start-up of the CLI: a whole ``usvplan plan`` process against importing its libraries.

Times, as whole processes, interleaved (one of each per round):

* ``usvplan plan scenarios/maps/paper_40x40.txt --start 0,0 --goal 39,39 --planner hybrid
  --json`` (the warm case: numba's cache of the kernels is filled);
* ``python -c "import numpy, scipy, numba"`` (the floor: what any numba program pays).

Prints the medians, the best of each and their ratio (the target is 1.5x). With
``--cold`` one more run goes with an empty numba cache (``NUMBA_CACHE_DIR`` set to a
fresh folder): the kernels are compiled, as on the first run after installing.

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
    wall(PLAN)  # fill the cache (and the OS's file cache) first
    wall(IMPORTS)
    plan, imports = [], []
    for _ in range(args.rounds):
        plan.append(wall(PLAN))
        imports.append(wall(IMPORTS))
    mp, mi = statistics.median(plan), statistics.median(imports)
    print(f"{'':38s}median     best  [s, whole process, {args.rounds} rounds]")
    print(f"usvplan plan ... --planner hybrid --json: {mp:.3f}   {min(plan):.3f}")
    print(f"python -c 'import numpy, scipy, numba' : {mi:.3f}   {min(imports):.3f}")
    print(
        f"ratio (target 1.5)                      : {mp / mi:.2f}    {min(plan) / min(imports):.2f}"
    )
    if args.cold:
        folder = tempfile.mkdtemp(prefix="usvplan-numba-cache-")
        try:
            cold = wall(PLAN, {**os.environ, "NUMBA_CACHE_DIR": folder})
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        print(f"cold (empty numba cache: compiles)     : {cold:.3f}")


if __name__ == "__main__":
    main()
