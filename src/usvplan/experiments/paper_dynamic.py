"""``usvplan reproduce dynamic``: the paper's section 4.3 (Figs. 14-15) in closed loop.

Runs the shipped ``scenarios/paper_dynamic.yaml`` (found through
:func:`usvplan.experiments._paths.scenario_path`, in a checkout and in an
installed package) and writes what ``usvplan simulate`` writes — ``trace.csv``,
``summary.json``, ``fig14.png``, ``fig15.png`` — plus ``comparison.md``, our
numbers beside the paper's statements.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan.experiments._paths import scenario_path

__all__ = ["crossing_times", "run"]

SCENARIO = "paper_dynamic.yaml"

# What section 4.3 of the paper states (Figs. 14-15 are missing from the text).
PAPER = {
    "avoidance_window_s": (650.0, 700.0),
    "global_path_length": 56.13,  # Table 4, "ours", cells
    "usv_speed": 0.03,
    "obstacle_speed": 0.01,
}


def crossing_times(result: Any, obstacle: Any) -> dict[str, float] | None:
    """Where and when the driven track crosses a two-waypoint obstacle's track.

    Returns the crossing point, the USV's time there and the time the obstacle
    passes the same point (``None`` if the tracks do not cross).
    """
    ob = obstacle
    a, b = ob.points[0], ob.points[-1]
    xy = np.column_stack([result.trace["x"], result.trace["y"]])
    for k in range(len(xy) - 1):
        p, q = xy[k], xy[k + 1]
        m = np.column_stack([q - p, a - b])
        if abs(np.linalg.det(m)) < 1e-15:
            continue
        s, u = np.linalg.solve(m, a - p)
        if 0.0 <= s <= 1.0 and 0.0 <= u <= 1.0:
            point = p + s * (q - p)
            t_usv = float(
                result.trace["t"][k] + s * (result.trace["t"][k + 1] - result.trace["t"][k])
            )
            t_obs = float(np.interp(u, [0.0, 1.0], [ob.times[0], ob.times[-1]]))
            return {"x": float(point[0]), "y": float(point[1]), "t_usv": t_usv, "t_obstacle": t_obs}
    return None


def _note(summary: dict[str, Any], crossing: dict[str, float] | None, free_run: Any) -> str:
    lo, hi = PAPER["avoidance_window_s"]
    t_min = summary["t_min_dist_moving_s"]
    lines = [
        "# Paper section 4.3 (dynamic obstacle avoidance): ours beside the paper",
        "",
        "| quantity | paper | usvplan |",
        "|---|---|---|",
        f"| outcome | goal reached, no collision | {summary['outcome']}, "
        f"collision: {summary['collision']} |",
        f"| global path length [cells] | {PAPER['global_path_length']} (Table 4) | "
        f"{summary['global_path_length_m']:.2f} |",
        f"| driven length [cells] | not given | {summary['driven_length_m']:.2f} |",
        f"| time to goal [s] | not given (Fig. 15 missing) | {summary['time_s']:.1f} |",
        f"| avoidance manoeuvre [s] | {lo:g}-{hi:g} | closest approach at {t_min:.0f} |"
        if t_min is not None
        else "| avoidance | 650-700 s | none |",
        f"| min hull-obstacle gap [cells] | 'safe distance at all times' | "
        f"{summary['min_dist_moving_m']:.3f} (safety margin "
        f"{summary['safety_margin_m']:g}) |",
        f"| min hull-map gap [cells] | not given | {summary['min_dist_static_m']:.3f} |",
        "",
        "Why the times differ: at the paper's 0.03 cells/s the USV needs about "
        f"{summary['global_path_length_m'] / PAPER['usv_speed']:.0f} s for the route, and any "
        "route from (0,0) meets the obstacle's track (19,24)->(30,16) only after about 30 "
        "cells, i.e. after ~1000 s — the paper's 650-700 s cannot be reached at the stated "
        "speed. We keep the stated speeds and choose the obstacle's start time (the paper gives "
        "none) so that it arrives at the crossing point together with the USV.",
    ]
    if free_run is not None:
        lines += [
            "",
            "Check of that choice (the same run with the obstacle removed): "
            f"the free USV crosses the obstacle's track at ({free_run['x']:.2f}, "
            f"{free_run['y']:.2f}) at t = {free_run['t_usv']:.0f} s; the obstacle passes there "
            f"at t = {free_run['t_obstacle']:.0f} s.",
        ]
    if crossing is not None:
        lines += [
            "",
            f"With avoidance the driven track crosses it at ({crossing['x']:.2f}, "
            f"{crossing['y']:.2f}) at t = {crossing['t_usv']:.0f} s (obstacle there at "
            f"{crossing['t_obstacle']:.0f} s).",
        ]
    return "\n".join(lines) + "\n"


def run(out: Path, *, quick: bool = False, progress: bool = True) -> list[Path]:
    """Simulate the paper's case; write the run files and ``comparison.md`` into ``out``.

    ``quick`` changes nothing (the run takes a few seconds); ``progress`` prints
    one status line to stderr.
    """
    from usvplan.sim.scenario import Scenario
    from usvplan.sim.simulator import run as simulate
    from usvplan.viz.report import write_outputs

    scenario = Scenario.from_yaml(scenario_path(SCENARIO))
    if progress:
        sys.stderr.write(f"dynamic: simulating {scenario.name} ...\n")
    result = simulate(scenario)
    # The same scenario with the obstacle removed: where would the USV have crossed?
    obstacle = scenario.obstacles[0]
    free = simulate(dataclasses.replace(scenario, obstacles=()))
    free_cross = crossing_times(free, obstacle)
    summary = result.summary()
    summary["safety_margin_m"] = scenario.dwa.safety_margin
    written = write_outputs(result, out, extra={"paper": PAPER, "free_run_crossing": free_cross})
    note = out / "comparison.md"
    atomic_write_text(note, _note(summary, crossing_times(result, obstacle), free_cross))
    written.append(note)
    if progress:
        sys.stderr.write(f"dynamic: {result.outcome} in {summary['time_s']:.0f} s simulated\n")
    return written
