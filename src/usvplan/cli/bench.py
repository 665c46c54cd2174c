"""``usvplan bench MAP.map --scen FILE.scen --planner NAME``: Moving AI check of a planner.

Run every scenario of a Moving AI .scen file (or the first --limit) with a planner and
compare the length found with the file's optimal length (8-connected, diagonal sqrt(2), no
corner cutting). Starts and goals are printed in usvplan cells (y up: the file's (x, y) is
the cell (x, H-1-y), converted by the reader).

A length matches when it is within max(1e-6 * optimal, rounding) of the file's value, where
rounding is one unit of the last digit the file prints (half a unit for the rounding
itself, and as much again for the float error of the program that wrote the file:
lak304d.map.scen prints 265.764 for the exact 265.7645020): files written with a fixed
number of decimals (2.00000000) give 1e-8; files written with 6 significant digits (%g:
62.1543, 1) give one unit of the sixth digit. Exit status 0 when every scenario matches, 1
otherwise, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path
from typing import Any

from usvplan.cli.plan import add_planner_options, planner_params

__all__ = ["HELP", "add_arguments", "printed_tolerances", "run"]


def _significant_digits(text: str) -> int:
    digits = text.replace("-", "").replace(".", "").lstrip("0")
    return len(digits)


def printed_tolerances(texts: list[str]) -> list[float]:
    """One unit of the last printed digit of each optimal-length field.

    Examples
    --------
    >>> printed_tolerances(["2.00000000", "760.34732971"])
    [1e-08, 1e-08]
    >>> [f"{t:.1e}" for t in printed_tolerances(["1", "62.1543", "3.41421", "310.806"])]
    ['1.0e-05', '1.0e-04', '1.0e-05', '1.0e-03']
    """
    fixed = any("." in t and t.endswith("0") for t in texts)
    sig_g = not fixed and all(_significant_digits(t) <= 6 for t in texts)
    out = []
    for text in texts:
        decimals = len(text.partition(".")[2])
        value = abs(float(text))
        if sig_g and value > 0:
            exponent = math.floor(math.log10(value))
            out.append(10.0 ** (exponent - 5))
        else:
            out.append(10.0 ** (-decimals))
    return out


def _optimal_fields(path: str) -> list[str]:
    lines = Path(path).read_text(encoding="utf-8", errors="replace").splitlines()
    return [line.split("\t")[8].strip() for line in lines[1:] if line.strip()]


HELP = "run Moving AI scenarios and compare lengths with the optimal ones"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan bench``."""
    p.add_argument("map", help="Moving AI .map file")
    p.add_argument("--scen", required=True, help="Moving AI .scen file of that map")
    add_planner_options(p)
    p.add_argument("--limit", type=int, metavar="N", help="run only the first N scenarios")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    """Run the scenarios; print one line each and a summary."""
    from usvplan.errors import InvalidQuery, ParameterError, ScenarioError
    from usvplan.maps.formats.movingai import read_movingai_map, read_scen
    from usvplan.planning.registry import PLANNERS

    if args.limit is not None and args.limit < 1:
        raise ParameterError(f"--limit must be >= 1, got {args.limit}")
    grid = read_movingai_map(args.map)
    scenarios = read_scen(args.scen, grid.height, width=grid.width)
    tolerances = printed_tolerances(_optimal_fields(args.scen))
    planner = PLANNERS.make(args.planner, **planner_params(args))
    chosen = scenarios if args.limit is None else scenarios[: args.limit]
    if chosen:  # warm-up: numba kernels load from their cache once
        warm = next((sc.start for sc in chosen if grid.is_free(sc.start)), None)
        if warm is not None:
            planner.plan(grid, warm, warm)
    rows: list[dict[str, Any]] = []
    mismatches = 0
    started = time.perf_counter()
    for sc in chosen:
        try:
            result = planner.plan(grid, sc.start, sc.goal)
        except InvalidQuery as exc:  # a blocked or outside cell: the .scen is another map's
            raise ScenarioError(
                f"{args.scen}: scenario {sc.index}: {exc} (is the .scen for {args.map}?)"
            ) from None
        length = result.length / grid.resolution if result.found else None
        tol = max(1e-6 * sc.optimal, tolerances[sc.index]) + 1e-12
        match = length is not None and abs(length - sc.optimal) <= tol
        mismatches += not match
        rows.append(
            {
                "index": sc.index,
                "start": list(sc.start),
                "goal": list(sc.goal),
                "optimal": sc.optimal,
                "length": length,
                "time_s": result.planning_time_s,
                "match": bool(match),
            }
        )
        if not args.json:
            shown = "none" if length is None else f"{length:.8f}"
            flag = "" if match else "  MISMATCH"
            print(
                f"{sc.index:6d}  start {sc.start}  goal {sc.goal}  "
                f"optimal {sc.optimal:.8f}  found {shown}{flag}"
            )
    times = [r["time_s"] for r in rows]
    summary = {
        "planner": planner.name,
        "map": str(args.map),
        "count": len(rows),
        "mismatches": mismatches,
        "max_abs_error": max(
            (abs(r["length"] - r["optimal"]) for r in rows if r["length"] is not None),
            default=None,
        ),
        "median_time_s": statistics.median(times) if times else None,
        "total_time_s": time.perf_counter() - started,
    }
    if args.json:
        print(json.dumps({"scenarios": rows, "summary": summary}))
    else:
        median = summary["median_time_s"]
        med = "n/a" if median is None else f"{1e3 * median:.3g} ms"
        print(
            f"{summary['count']} scenarios, {mismatches} mismatches, "
            f"max |error| {summary['max_abs_error']}, median time {med}"
        )
    return 0 if mismatches == 0 else 1
