"""``usvplan plan MAP --start X,Y --goal X,Y --planner NAME``: one planning query.

Plan a path from --start to --goal with a registered planner. Start and goal are cells
X,Y in usvplan's convention (0-based, y up: row 0 is the bottom row of the map, SPEC
section 1). Planner parameters given as options (--heuristic, --weight, --corner, --seed)
or as --param KEY=VALUE go to the planner's parameter class; one the planner does not have
is an error naming it. A warm-up query (start to start) runs first, so planning_time_s
measures the search, not the loading of the compiled kernels. Exit status: 0 path found, 1
no path or budget spent (said on stderr), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from usvplan.cli._args import bounded_float, split_pair

__all__ = ["HELP", "add_arguments", "cell_arg", "param_arg", "run"]

MAX_SECONDS = 1e6
"""Largest --max-seconds [s] (11.6 days): a finite deadline; no option means no limit."""


def cell_arg(text: str) -> tuple[int, int]:
    """Parse ``X,Y`` (two integers) into a cell."""
    x, y = split_pair(text, int, "X,Y (two integers)")
    if max(abs(x), abs(y)) > 2**53:  # no map is that large; float conversion would overflow
        raise argparse.ArgumentTypeError(f"cell {text!r} is outside every map")
    return x, y


def param_arg(text: str) -> tuple[str, Any]:
    """Parse ``KEY=VALUE``; the value is read as YAML (numbers, true/false, strings)."""
    import yaml

    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        parsed = yaml.safe_load(value) if value.strip() else ""
    except yaml.YAMLError:
        parsed = value
    return key.strip(), parsed


def add_planner_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``plan`` and ``bench`` that set planner parameters."""
    p.add_argument("--planner", default="astar", help="registered planner name (default astar)")
    p.add_argument(
        "--heuristic", choices=("octile", "euclidean", "chebyshev", "manhattan"), help="A* family"
    )
    p.add_argument("--weight", type=float, help="heuristic weight (weighted_astar)")
    p.add_argument("--corner", choices=("no-cut", "cut"), help="corner rule of grid planners")
    p.add_argument("--seed", type=int, help="random seed (rrt)")
    p.add_argument(
        "--param",
        type=param_arg,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="any other planner parameter, e.g. --param step_cells=3 (repeatable)",
    )


def planner_params(args: argparse.Namespace) -> dict[str, Any]:
    """The planner parameters given on the command line."""
    params = {
        name: getattr(args, name)
        for name in ("heuristic", "weight", "corner", "seed")
        if getattr(args, name) is not None
    }
    params.update(dict(args.param))
    return params


HELP = "plan a path between two cells of a map"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan plan``."""
    p.add_argument("map", help="map file (any format usvplan reads)")
    p.add_argument("--start", type=cell_arg, metavar="X,Y", help="start cell")
    p.add_argument("--goal", type=cell_arg, metavar="X,Y", help="goal cell")
    from usvplan.cli import _geo

    # --start-geo/--goal-geo LAT,LON instead of the cells, and --snap
    _geo.add_geo_endpoints(p, snap_default=f"default for geo ends: max({_geo.SNAP_CELLS} cells, "
                           "1 cable = 185.2 m), for cells 0")  # fmt: skip
    _geo.add_export_option(p)  # --export route.gpx / .geojson / .waypoints
    from usvplan.cli import _clearance

    _clearance.add_clearance_options(p)  # --clearance M|auto, --hull-length M
    from usvplan.cli._legs import add_leg_options

    add_leg_options(p)  # --legs rhumb|geodesic, --leg-tolerance
    add_planner_options(p)
    p.add_argument("--max-expansions", type=int, metavar="N", help="expansion/iteration budget")
    p.add_argument("--max-seconds", type=bounded_float(0.0, MAX_SECONDS, open_low=True),
                   metavar="S", help=f"wall-time budget [s], at most {MAX_SECONDS:g} "
                   "(omit for no limit)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="OUT.png", help="write a figure of the result")


def run(args: argparse.Namespace) -> int:
    """Load the map, plan, print the result; return the exit status."""
    from usvplan.cli import _compile_notice

    _compile_notice.install()  # a first run compiles the kernels: say so on a terminal
    from usvplan import _tiered

    _tiered.allow_python_tier()  # one query: a small map need not set numba's compiler up
    from usvplan._atomic import check_target
    from usvplan.errors import ParameterError
    from usvplan.maps.io import load_map
    from usvplan.planning.base import Budget
    from usvplan.planning.registry import PLANNERS

    if args.plot:
        if Path(args.plot).suffix.lower() != ".png":
            raise ParameterError(f"--plot: the figure is a PNG; name a .png file, got {args.plot}")
        check_target(args.plot, inputs=[args.map])
    from usvplan.cli import _geo

    export = _geo.export_path(args)
    _geo.echo_ends(args)
    if export:
        from usvplan.cli._legs import with_leg_options

        with_leg_options(_geo.export_params(args), args)  # bad values fail before the work
    grid = load_map(args.map)
    frame = _geo.plan_frame(args, export)
    for end in ("start", "goal"):
        cell, latlon = getattr(args, end), getattr(args, f"{end}_geo")
        if (cell is None) == (latlon is None):
            raise ParameterError(f"--{end}: give exactly one of --{end} X,Y or --{end}-geo LAT,LON")
        if latlon is not None:
            setattr(args, end, _geo.geo_cell(grid, frame, latlon, f"--{end}-geo"))
        elif not (0 <= cell[0] < grid.width and 0 <= cell[1] < grid.height):
            break  # the planner names the cell outside the map
    else:
        if args.snap is not None or args.start_geo or args.goal_geo:
            _geo.snap_grid_ends(grid, frame, args)
    if args.clearance is not None:
        from usvplan.cli._clearance import plan_standoff

        return plan_standoff(grid, frame, args, export)
    planner = PLANNERS.make(args.planner, **planner_params(args))
    budget = Budget(max_expansions=args.max_expansions, max_seconds=args.max_seconds)
    # warm-up: loads the compiled kernels, so planning_time_s measures the search only
    planner.plan(grid, args.start, args.start)
    result = planner.plan(grid, args.start, args.goal, budget=budget)
    if args.plot:
        from usvplan.viz.plan_plot import plot_plan

        plot_plan(grid, result, args.plot, start=args.start, goal=args.goal)
    if export and result.found:
        from usvplan.cli._legs import with_leg_options
        from usvplan.export import export_route

        params = with_leg_options(_geo.export_params(args), args)
        route = export_route(result.path, grid, frame, export, params, result.planner)
        sys.stderr.write(
            f"route: {len(route.xy)} waypoints, {route.length:.1f} m, clearance "
            f"{route.clearance:.3g} m under every leg reading ({', '.join(route.readings)}; "
            f"legs declared {route.legs}) -> {export}\n"
        )
    if args.json:
        print(json.dumps(_geo.with_positions(result.to_dict(), result, grid, frame, args)))
    else:
        print(_summary(result, args))
    if result.found:
        return 0
    reason = result.info.get("reason", "")
    what = "no path" if result.status.value == "no_path" else "budget spent"
    ends = f" from {_geo.where(grid, frame, args.start)} to {_geo.where(grid, frame, args.goal)}"
    sys.stderr.write(f"usvplan: {what}{ends if frame else ''}" + (f": {reason}" if reason else "")
                     + "\n")  # fmt: skip
    return 1


def _summary(result: Any, args: argparse.Namespace) -> str:
    head = f"{result.planner}: {result.status.value}"
    if result.found:
        nodes = len(result.path)
        head += (
            f", length {result.length:.6g} m, {result.turning_points} turning points, {nodes} nodes"
        )
    head += f", {result.expansions} expansions, {1e3 * result.planning_time_s:.3g} ms"
    return f"{head}\n  start {args.start} -> goal {args.goal} (cells, y up)"
