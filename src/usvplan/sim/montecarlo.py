"""Random closed-loop scenarios on any map: start/goal pairs in open water, crossing discs.

For Monte Carlo runs on your own map: :func:`water_pairs` draws start/goal pairs
far apart in the largest connected stretch of water that keeps a clearance, and
:func:`crossing_scenario` turns one pair into a scenario dict (the input of
:func:`usvplan.simulate`) with moving discs aimed at the straight start-goal line
about when the USV gets there; :func:`run_batch` runs a batch of them and returns
one row per run (``usvplan montecarlo`` writes them as CSV) through the
batch runner (:mod:`usvplan.sim.batch`). Everything is drawn
from the ``rng`` given, so a seed gives the same scenarios.

Examples
--------
>>> import numpy as np
>>> from usvplan.maps.grid import GridMap
>>> grid = GridMap(np.zeros((20, 30), dtype=bool), resolution=1.0)
>>> rng = np.random.default_rng(0)
>>> (a, b), = water_pairs(grid, clearance=2.0, count=1, rng=rng)
>>> bool(np.hypot(*(a - b)) >= 0.3 * 30)
True
>>> sc = crossing_scenario({"vehicle": {"v_max": 1.0}}, grid, a, b, rng, max_discs=2)
>>> sorted(sc)
['goal', 'map', 'obstacles', 'start', 'time_limit', 'vehicle']
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from scipy import ndimage

from usvplan.errors import ScenarioError
from usvplan.limits import check_count
from usvplan.maps.grid import GridMap

__all__ = [
    "HARBOUR_USV",
    "PRESETS",
    "RUN_COLUMNS",
    "SMALL_MAX_SIDE_M",
    "SMALL_ROBOT",
    "crossing_scenario",
    "pair_clearance",
    "pick_preset",
    "run_batch",
    "water_pairs",
]

# The simulator plans on the map inflated by robot_radius + inflation_margin: the
# hybrid's own clearances would count the hull twice.
_ON_INFLATED_MAP = {
    "type": "hybrid",
    "safe_radius": 0.0,
    "robot_radius": 0.0,
    "margin": 0.0,
    "endpoints": "relaxed",
}

HARBOUR_USV: dict[str, Any] = {
    "vehicle": {"robot_radius": 3.0, "v_max": 5.0, "a_v_max": 0.3, "max_yaw_rate_deg": 8.0},
    "dwa": {
        "dt": 1.0,
        "predict_time": 30.0,
        "clearance_cap": 100.0,
        "sensing_range": 500.0,
        "safety_margin": 30.0,
        "static_margin": 10.0,
        "caution_margin": 60.0,
        "lookahead": 200.0,
        "stuck_time": 120.0,
        "stuck_progress": 10.0,
    },
    "physics_dt": 0.5,
    "control_dt": 1.0,
    "inflation_margin": 15.0,
    "goal_tolerance": 50.0,
    "planner": _ON_INFLATED_MAP,
}
"""A 6 m USV at up to 5 m/s (~10 kn) for coastline grids of 10-500 m cells; discs for
traffic should be 20-60 m in radius at 2-4 m/s."""

SMALL_ROBOT: dict[str, Any] = {
    "vehicle": {"robot_radius": 0.25, "v_max": 0.8, "a_v_max": 0.5, "max_yaw_rate_deg": 60.0},
    "dwa": {
        "dt": 0.1,
        "predict_time": 3.0,
        "clearance_cap": 1.0,
        "sensing_range": 3.0,
        "safety_margin": 0.3,
        "static_margin": 0.05,
        "caution_margin": 0.3,
        "lookahead": 1.5,
        "stuck_time": 15.0,
    },
    "physics_dt": 0.05,
    "control_dt": 0.2,
    "inflation_margin": 0.1,
    "goal_tolerance": 0.3,
    "planner": _ON_INFLATED_MAP,
}
"""A 0.5 m model boat at up to 0.8 m/s for 3-5 cm grids (ROS map_server maps); discs of
0.2-0.4 m at 0.2-0.5 m/s."""

PRESETS: dict[str, dict[str, Any]] = {"harbour": HARBOUR_USV, "small": SMALL_ROBOT}
"""The presets by name, the larger first (:func:`pick_preset` tries them in this order)."""

SMALL_MAX_SIDE_M = 500.0
"""Largest map side [m] :func:`pick_preset` gives the small robot: at 0.8 m/s a run across
it takes minutes of simulated time at 5 Hz (a coastline grid wants a vessel of its scale)."""


def water_pairs(
    grid: GridMap,
    clearance: float,
    count: int,
    rng: np.random.Generator,
    min_fraction: float = 0.3,
    max_tries: int = 10_000,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``count`` (start, goal) world points [m] in the largest 4-connected region of
    cells whose centres keep ``clearance`` [m] from the map, at least ``min_fraction``
    of the map's larger side apart.

    Raises
    ------
    ScenarioError
        No cell keeps the clearance, or no such pairs are found in ``max_tries`` draws.
    """
    clear = grid.clearance_field >= clearance
    labels, n = ndimage.label(clear)
    if n == 0:
        most = float(np.max(grid.clearance_field, initial=0.0))
        raise ScenarioError(
            f"no water cell keeps {clearance:g} m from the map (its most open water is "
            f"{most:.3g} m from it)"
        )
    biggest = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
    ys, xs = np.nonzero(labels == biggest)
    span = min_fraction * max(grid.shape) * grid.resolution
    pairs: list[tuple[np.ndarray, np.ndarray]] = []
    for _ in range(max_tries):
        if len(pairs) == count:
            return pairs
        i, j = rng.integers(len(xs), size=2)
        a = grid.cell_to_world([xs[i], ys[i]])
        b = grid.cell_to_world([xs[j], ys[j]])
        if math.hypot(*(a - b)) >= span:
            pairs.append((a, b))
    if len(pairs) == count:
        return pairs
    raise ScenarioError(f"found {len(pairs)} of {count} start/goal pairs {span:g} m apart")


def crossing_scenario(
    base: Mapping[str, Any],
    grid: GridMap | Any,
    start: np.ndarray,
    goal: np.ndarray,
    rng: np.random.Generator,
    max_discs: int = 3,
    disc_speed: tuple[float, float] | None = None,
    disc_radius: tuple[float, float] | None = None,
    time_factor: float = 4.0,
) -> dict[str, Any]:
    """A scenario dict: ``base`` (vehicle, dwa, rates, ...) plus map, start, goal, discs.

    The start heading points at the goal; ``0..max_discs`` discs of radius in
    ``disc_radius`` [m] moving at a speed in ``disc_speed`` [m/s] in a random
    direction cross the start-goal line at a random fraction of it when the USV,
    at ``v_max``, would get there (defaults: 0.2-0.6 ``v_max`` and 1-2 hull
    radii). A disc whose start lies within its radius plus two hull radii of the
    USV's start is drawn again (at most 100 times, then left out): a disc on top of
    the USV at ``t = 0`` is a collision no controller can avoid. The time limit is
    ``time_factor`` times the straight-line time plus 60 s. ``grid`` is the map as a
    :class:`GridMap` (the scenario's distance field is then shared across runs) or
    anything the scenario's ``map`` key takes.
    """
    check_count("max_discs", max_discs, "MAX_OBSTACLES", "discs per run")
    vehicle = base.get("vehicle", {})
    v_max = float(vehicle.get("v_max", 1.0))
    hull = float(vehicle.get("robot_radius", 0.1))
    disc_speed = disc_speed or (0.2 * v_max, 0.6 * v_max)
    disc_radius = disc_radius or (hull, 2.0 * hull)
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    dist = float(math.hypot(*(goal - start)))
    obstacles = []
    for _ in range(int(rng.integers(0, max_discs + 1))):
        for _attempt in range(100):
            f = rng.uniform(0.2, 0.8)
            cross = start + f * (goal - start)
            speed = rng.uniform(*disc_speed)
            ang = rng.uniform(0.0, 2.0 * math.pi)
            vel = speed * np.array([math.cos(ang), math.sin(ang)])
            radius = float(rng.uniform(*disc_radius))
            origin = cross - vel * (f * dist / v_max)
            if math.hypot(*(origin - start)) > radius + 2.0 * hull:
                obstacles.append(
                    {"radius": radius, "velocity": vel.tolist(), "start": origin.tolist()}
                )
                break
    heading = math.degrees(math.atan2(goal[1] - start[1], goal[0] - start[0]))
    return {
        **base,
        "map": grid,
        "start": [float(start[0]), float(start[1]), heading],
        "goal": [float(goal[0]), float(goal[1])],
        "time_limit": time_factor * dist / v_max + 60.0,
        "obstacles": obstacles,
    }


RUN_COLUMNS: tuple[str, ...] = (
    "run",
    "start_x",
    "start_y",
    "goal_x",
    "goal_y",
    "discs",
    "outcome",
    "time_s",
    "driven_length_m",
    "min_dist_static_m",
    "min_dist_moving_m",
    "replans",
    "wall_time_s",
    "detail",
)
"""Columns of :func:`run_batch`'s rows (positions [m], times [s], gaps hull-obstacle [m];
``min_dist_moving_m`` is ``None`` without discs, ``detail`` the final event's)."""


def pair_clearance(grid: GridMap, base: Mapping[str, Any]) -> float:
    """Check ``base`` (a scenario without ``map``, ``start``, ``goal``, ``obstacles``) on
    ``grid``; return the clearance [m] the pairs keep: twice ``robot_radius +
    inflation_margin``.

    Raises
    ------
    ScenarioError
        A bad ``base``; the message names the key.
    """
    from usvplan.sim.scenario import Scenario

    for key in ("map", "start", "goal", "obstacles"):
        if key in base:
            raise ScenarioError(f"{key}: drawn for every run, not part of the base scenario")
    cy, cx = np.unravel_index(int(np.argmax(grid.clearance_field)), grid.shape)
    x, y = (float(v) for v in grid.cell_to_world([cx, cy]))  # the most open water
    probe = Scenario.from_dict({**base, "map": grid, "start": [x, y, 0.0], "goal": [x, y]})
    return 2.0 * (probe.vehicle.robot_radius + probe.settings.inflation_margin)


def pick_preset(grid: GridMap) -> str:
    """The name of the first preset of :data:`PRESETS` that fits ``grid``.

    ``harbour`` when some water keeps its pairs' clearance (36 m); else ``small`` when
    the map's larger side is at most :data:`SMALL_MAX_SIDE_M`; else ``harbour`` (whose
    error then says the water is too narrow for it).

    >>> pick_preset(GridMap(np.zeros((40, 40), dtype=bool), resolution=1.0))
    'small'
    >>> pick_preset(GridMap(np.zeros((40, 40), dtype=bool), resolution=25.0))
    'harbour'
    """
    most = float(np.max(grid.clearance_field, initial=0.0))
    if most >= pair_clearance(grid, HARBOUR_USV):
        return "harbour"
    side = max(grid.shape) * grid.resolution
    return "small" if side <= SMALL_MAX_SIDE_M else "harbour"


def run_batch(
    grid: GridMap,
    base: Mapping[str, Any],
    count: int,
    rng: np.random.Generator,
    max_discs: int = 3,
    disc_speed: tuple[float, float] | None = None,
    disc_radius: tuple[float, float] | None = None,
    progress: bool = False,
    pairs: list[tuple[np.ndarray, np.ndarray]] | None = None,
    workers: int = 1,
    out: str | os.PathLike[str] | None = None,
    on_start: Callable[[Any], None] | None = None,
) -> list[dict[str, Any]]:
    """Simulate ``count`` random crossing scenarios on ``grid``; one row per run.

    ``base`` holds everything of a scenario but ``map``, ``start``, ``goal`` and
    ``obstacles`` (e.g. :data:`HARBOUR_USV`); it is checked before the first run
    (:func:`pair_clearance`, whose clearance the pairs keep from the map). ``pairs``
    drawn beforehand from the same ``rng`` (:func:`water_pairs`) give the same batch.
    The runs go through :func:`usvplan.sim.batch.run` in ``workers`` processes;
    every scenario is drawn before the first run, so the rows do not depend on
    ``workers``. With ``out`` (a batch results ``.csv`` file or folder) each run is
    stored as it ends, and a run whose scenario (its content: map, base, start,
    goal, discs), parameters and code version are already there is not run again:
    an interrupted batch, called again with the same seed, resumes and gives the
    rows of an uninterrupted one. ``on_start`` gets the batch's
    :class:`~usvplan.sim.batch.Resume` before the first run.

    Raises
    ------
    ScenarioError
        A bad ``base`` (the message names the key) or no water for the pairs.
    usvplan.sim.batch.BatchInterrupted
        Ctrl-C, after the finished runs are stored in ``out``.
    """
    from usvplan.sim.batch import job_from_mapping
    from usvplan.sim.batch import run as run_jobs

    check_count("max_discs", max_discs, "MAX_OBSTACLES", "discs per run")
    check_count("count", count, "MAX_RUNS", "runs")
    if pairs is None:
        pairs = water_pairs(grid, pair_clearance(grid, base), count, rng)
    # every draw first, in the order of the runs: the same rng gives the same batch
    # whatever the number of worker processes
    scenarios = [
        crossing_scenario(
            base,
            grid,
            a,
            b,
            rng,
            max_discs=max_discs,
            disc_speed=disc_speed,
            disc_radius=disc_radius,
        )
        for a, b in pairs
    ]
    jobs = [job_from_mapping(f"run {k}", sc) for k, sc in enumerate(scenarios)]
    results = run_jobs(jobs, workers, out, progress=progress, on_start=on_start)
    rows = []
    for k, ((a, b), sc, res) in enumerate(zip(pairs, scenarios, results, strict=True)):
        if res["outcome"] == "error":
            raise ScenarioError(f"run {k}: {res['detail']}")
        rows.append(
            {
                "run": k,
                "start_x": float(a[0]),
                "start_y": float(a[1]),
                "goal_x": float(b[0]),
                "goal_y": float(b[1]),
                "discs": len(sc["obstacles"]),
                "outcome": res["outcome"],
                "time_s": res["time_s"],
                "driven_length_m": res["path_length_m"],
                "min_dist_static_m": res["min_clearance_map_m"],
                "min_dist_moving_m": res["min_clearance_moving_m"],
                "replans": res["replans"],
                "wall_time_s": res["wall_time_s"],
                "detail": res["detail"],
            }
        )
    return rows
