"""``usvplan simulate SCENARIO --out DIR [--animate] [--seed N] [--mcap FILE]``: one run.

Run a scenario YAML in closed loop and write trace.csv, summary.json, run.npz (what
`usvplan view` replays), fig14.png (map and tracks), fig15.png (attitude, velocities,
distance to the moving obstacle) and, with --animate, run.gif, as a set: all of them
replace their namesakes in --out (other files there stay), or none is written. Exit
status 0 when the goal is reached, 1 otherwise (collision, timeout, stuck, no path), 2 on
bad input. --mcap also writes the run as MCAP for Foxglove (pose, trace, obstacles,
paths, map, events; needs usvplan[view]).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

__all__ = ["HELP", "add_arguments", "run"]


HELP = "simulate a scenario (global plan + DWA + USV model)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan simulate``."""
    p.add_argument("scenario", type=Path, help="scenario YAML file")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--animate", action="store_true", help="also write run.gif")
    p.add_argument("--seed", type=int, default=None, help="override the scenario's seed")
    p.add_argument(
        "--mcap", type=Path, metavar="FILE", help="also write the run as MCAP (Foxglove schemas)"
    )
    from usvplan.cli import _geo

    _geo.add_export_option(p)  # --export: the global route as GPX / GeoJSON / mission
    p.add_argument("--track", type=Path, metavar="FILE.gpx",
                   help="also write the driven track as a GPX track (needs a geo-referenced "
                   "map; trace.csv then carries lat, lon and course_deg too)")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Simulate, write the files, print a one-line result and the file list."""
    from usvplan.cli import _compile_notice

    _compile_notice.install()  # a first run compiles the kernels: say so on a terminal
    from usvplan._atomic import check_source, output_folder
    from usvplan.sim.api import simulate
    from usvplan.sim.scenario import load_scenario
    from usvplan.viz.report import write_outputs

    if args.seed is not None and args.seed < 0:
        raise ValueError(f"--seed: must be >= 0, got {args.seed}")
    check_source(args.scenario)  # a FIFO or device would block or never end
    scenario = load_scenario(args.scenario)  # bad input fails here, leaving nothing behind
    from usvplan.cli import _geo

    export, frame = _geo.export_path(args), _geo.scenario_frame(args.scenario, required=False)
    if export or args.track:
        frame = _geo.scenario_frame(args.scenario, "--export" if export else "--track")
    if args.track:
        _geo.check_track_path(args.track)
    if args.mcap is not None:  # fail before the run: a bad target, no foxglove-sdk
        import foxglove  # noqa: F401

        from usvplan._atomic import check_target

        check_target(args.mcap, inputs=[args.scenario])
    # the files are written as a set: all of them move into --out, or none (an unusable
    # folder fails here, before the run)
    names = ["trace.csv", "summary.json", "run.npz", "fig14.png", "fig15.png"]
    names += ["run.gif"] * args.animate
    with output_folder(args.out, inputs=[args.scenario], names=names) as staging:
        result = simulate(scenario, seed=args.seed)
        written = write_outputs(result, staging, animate=args.animate, frame=frame)
        if frame is not None:  # positions beside the local metres, at the output only
            _geo.add_positions_to_trace(staging / "trace.csv", frame)
    written = [args.out / path.relative_to(staging) for path in written]
    s = result.summary()
    moving = s["min_dist_moving_m"]
    final = result.events[-1].detail if result.events else ""
    print(
        f"{s['outcome']}: {final}; t = {s['time_s']:.1f} s, driven {s['driven_length_m']:.2f} m, "
        f"min gap static {s['min_dist_static_m']:.3f} m"
        + (f", moving {moving:.3f} m" if moving is not None else "")
        + f", {s['replans']} replans, wall {s['wall_time_s']:.2f} s"
    )
    for path in written:
        print(path)
    if args.track:
        trace = result.trace
        lat, lon = frame.to_geodetic(np.asarray(trace["x"]), np.asarray(trace["y"]))
        _geo.write_gpx_track(args.track, lat, lon, np.asarray(trace["t"]), args.scenario.stem)
        print(args.track)
    if export and len(result.path) >= 2:
        from usvplan.export import export_route

        spec = scenario.planner_spec
        planner = spec if isinstance(spec, str) else str(spec.get("type", ""))
        export_route(result.path, scenario.grid, frame, export, _geo.export_params(args), planner)
        print(export)
    if args.mcap is not None:
        from usvplan.view.mcap import write_mcap
        from usvplan.view.rundata import load_run

        write_mcap(load_run(args.out), args.mcap)
        print(args.mcap)
    return 0 if result.reached else 1
