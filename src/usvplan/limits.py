"""Every size and range limit of a scenario and a closed-loop run, with its reason.

Work and memory are bounded before they start: a scenario whose run would exceed
one of these is refused when it is loaded, by a :class:`~usvplan.errors.ScenarioError`
naming the key, the value, the limit and why (``docs/limits.md`` lists them all).
The limits are far above every shipped scenario and the paper's (a few obstacles,
12 000 physics steps, 600 rollout samples of 30 steps).

Examples
--------
>>> check_count("obstacles", 12, "MAX_OBSTACLES", "moving obstacles")
>>> try:
...     check_count("obstacles", 800_000, "MAX_OBSTACLES", "moving obstacles")
... except ValueError as exc:
...     print(exc)
obstacles: 800000 moving obstacles, at most 10000 (DWA work per control step;
see docs/limits.md)
"""

from __future__ import annotations

import math
import os

from usvplan.errors import ScenarioError

__all__ = [
    "MAX_ACCELERATION",
    "MAX_BATCH_CELLS",
    "MAX_CHART_BYTES",
    "MAX_CHART_FEATURES",
    "MAX_COORDINATE",
    "MAX_HEADING_DEG",
    "MAX_MAP_CELLS",
    "MAX_NMEA_BYTES",
    "MAX_OBSTACLES",
    "MAX_OBSTACLE_POINTS",
    "MAX_PHYSICS_STEPS",
    "MAX_ROLLOUT_POINTS",
    "MAX_RUNS",
    "MAX_SCENARIO_BYTES",
    "MAX_SPEED",
    "MAX_SWEEP_RUNS",
    "MAX_TIME",
    "MAX_TRACK_VALUES",
    "MAX_TRAFFIC_BYTES",
    "REASONS",
    "ScenarioCounts",
    "check_count",
    "check_file_size",
]

#: Largest |coordinate| [m] of a start, goal, obstacle or waypoint: 2.5x the Earth's
#: circumference (any projected map fits); beyond it squares and products of
#: coordinates lose all precision in float64 and can overflow.
MAX_COORDINATE = 1e8
#: Largest |speed| [m/s] of a moving obstacle or the water current: 1000 m/s is 20x
#: the fastest vessel; above it a control step of 0.1 s moves an obstacle across
#: whole maps and the closed loop means nothing.
MAX_SPEED = 1e3
#: Largest surge acceleration [m/s^2] of the vehicle: 1000 g, far beyond any hull;
#: with the speed limit it keeps every product of the vehicle model finite.
MAX_ACCELERATION = 1e4
#: Largest time [s] in a scenario (``start_time``, trajectory times): ``time_limit``'s
#: own limit (about 11.6 days); a later time is never reached by the run.
MAX_TIME = 1e6
#: Largest |start heading| [deg]: ten turns. The controller wraps angles by adding
#: whole turns (cheap for a few), so 1e300 degrees would loop practically for ever.
MAX_HEADING_DEG = 3600.0
#: Most cells of a scenario's map: the planners keep about 40 bytes per cell (costs,
#: parents, the distance field), 2 GB at the limit (an 8000 x 6000 map).
MAX_MAP_CELLS = 50_000_000
#: Most moving obstacles: every control step scores every rollout against every
#: obstacle in range, so the work grows with their number (10 000 discs already
#: take seconds per control step).
MAX_OBSTACLES = 10_000
#: Most runs of one Monte Carlo batch (``usvplan montecarlo --runs``): one result row
#: of about 1 kB each is kept, 1 GB at the limit.
MAX_RUNS = 1_000_000
#: Most runs one sweep spec expands to (``usvplan sweep``; the batch's own limit): each
#: is a job held in memory (its scenario and overrides) and a result row.
MAX_SWEEP_RUNS = 100_000
#: Most waypoints + trajectory samples over all obstacles: 24 bytes each, 240 MB.
MAX_OBSTACLE_POINTS = 10_000_000
#: Most physics steps (``time_limit / physics_dt``): the trace keeps 11 numbers per
#: step (about 1 kB per step with Python's lists: 2 GB at the limit).
MAX_PHYSICS_STEPS = 2_000_000
#: Most obstacle positions the trace keeps (physics steps x obstacles, 16 bytes each:
#: 320 MB at the limit).
MAX_TRACK_VALUES = 20_000_000
#: Most rollout poses one DWA control step computes (velocity samples x yaw-rate
#: samples x ``ceil(predict_time / dt)`` steps, about 64 bytes each with the critics'
#: arrays: 320 MB). ``dt: 1e-6`` would need 14 GB, ``predict_time: 1e6`` a MemoryError.
MAX_ROLLOUT_POINTS = 5_000_000
#: Largest scenario YAML file [bytes], refused from its size before it is parsed:
#: building and validating the objects takes about 2.4 s of CPU per MB (libyaml),
#: 40 s at the limit, which holds 10 000 obstacles with 60 trajectory samples each (the
#: traffic command's scenarios are far smaller); 200 000 obstacles (12 MB) are refused
#: at the 10 001st, from the parser's events.
MAX_SCENARIO_BYTES = 16 * 2**20
#: Largest AIS CSV file [bytes]: the reader keeps about 200 bytes of Python objects
#: per report of about 130 bytes (400 MB at the limit) and reads 10 MB a second.
MAX_TRAFFIC_BYTES = 256 * 2**20
#: Most map cells over all the scenarios of one batch, added up from the maps'
#: headers before any is loaded (each is loaded in full when the batch is validated,
#: about 20 M cells a second): ten maps at :data:`MAX_MAP_CELLS`.
MAX_BATCH_CELLS = 10 * MAX_MAP_CELLS
#: Largest AIS NMEA log [bytes]: pyais decodes about 2 MB a second (30 s at the limit).
MAX_NMEA_BYTES = 64 * 2**20
#: Largest vector chart file [bytes] (GeoPackage, S-57 cell, GeoJSON, Shapefile's
#: ``.shp``): GDAL reads the polygons whole, about 50 MB a second; an S-57 cell is at
#: most 5 MB by the standard, OSM's whole-world land polygons 800 MB.
MAX_CHART_BYTES = 1024 * 2**20
#: Most features of one chart layer, counted from the file's header or index before
#: any geometry is read: each becomes a shapely polygon (about 1 kB).
MAX_CHART_FEATURES = 2_000_000

#: Name -> (value, unit, reason): the table of ``docs/limits.md``.
REASONS: dict[str, tuple[float, str, str]] = {
    "MAX_COORDINATE": (MAX_COORDINATE, "m", "float64 precision of squared distances"),
    "MAX_SPEED": (MAX_SPEED, "m/s", "20x the fastest vessel"),
    "MAX_ACCELERATION": (MAX_ACCELERATION, "m/s^2", "1000 g"),
    "MAX_TIME": (MAX_TIME, "s", "time_limit's own limit"),
    "MAX_HEADING_DEG": (MAX_HEADING_DEG, "deg", "angle wrap by whole turns"),
    "MAX_MAP_CELLS": (MAX_MAP_CELLS, "", "planner memory per cell"),
    "MAX_OBSTACLES": (MAX_OBSTACLES, "", "DWA work per control step"),
    "MAX_OBSTACLE_POINTS": (MAX_OBSTACLE_POINTS, "", "memory of the obstacle tables"),
    "MAX_RUNS": (MAX_RUNS, "", "memory of the result rows"),
    "MAX_SWEEP_RUNS": (MAX_SWEEP_RUNS, "", "jobs and rows of one batch"),
    "MAX_PHYSICS_STEPS": (MAX_PHYSICS_STEPS, "", "memory of the trace"),
    "MAX_TRACK_VALUES": (MAX_TRACK_VALUES, "", "memory of the obstacle tracks"),
    "MAX_ROLLOUT_POINTS": (MAX_ROLLOUT_POINTS, "", "memory of one DWA step's rollouts"),
    "MAX_SCENARIO_BYTES": (MAX_SCENARIO_BYTES, "bytes", "time to parse; size read first"),
    "MAX_TRAFFIC_BYTES": (MAX_TRAFFIC_BYTES, "bytes", "memory of the AIS reports"),
    "MAX_NMEA_BYTES": (MAX_NMEA_BYTES, "bytes", "time to decode the AIS sentences"),
    "MAX_CHART_BYTES": (MAX_CHART_BYTES, "bytes", "time to read the chart's polygons"),
    "MAX_BATCH_CELLS": (MAX_BATCH_CELLS, "", "time to load every map of a batch"),
    "MAX_CHART_FEATURES": (MAX_CHART_FEATURES, "", "memory of the chart's polygons"),
}


def check_count(
    where: str, count: float, limit: str, what: str, error: type[ValueError] = ScenarioError
) -> None:
    """Refuse ``count`` above the limit named ``limit`` (a key of :data:`REASONS`),
    naming the key, the limit and its reason.

    Raises
    ------
    ScenarioError
        (or ``error``) ``"{where}: {count} {what}, at most {value} ({reason}; see
        docs/limits.md)"``.
    """
    value, _, reason = REASONS[limit]
    if not count <= value:  # also refuses nan
        shown = f"{count:.6g}" if isinstance(count, float) and math.isfinite(count) else count
        raise error(f"{where}: {shown} {what}, at most {value:g} ({reason}; see docs/limits.md)")


def check_file_size(
    path: str | os.PathLike[str], limit: str, error: type[ValueError] = ScenarioError
) -> int:
    """The size [bytes] of file ``path``, refused above the limit named ``limit``
    from the file system's record, before a byte is read (``OSError`` if absent).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.NamedTemporaryFile() as f:
    ...     check_file_size(f.name, "MAX_NMEA_BYTES")
    0
    """
    size = os.stat(path).st_size
    check_count(os.fspath(path), size, limit, "bytes", error)
    return size


class ScenarioCounts:
    """The list limits of a scenario, checked item by item while the file is parsed.

    Called by :func:`usvplan._yaml.count_sequence_items` with each sequence item's
    path and index while libyaml composes the node tree: ``obstacles`` beyond
    :data:`MAX_OBSTACLES`, and waypoints + trajectory samples beyond
    :data:`MAX_OBSTACLE_POINTS` over all obstacles, are refused at the first item
    too many, before the rest of the file is parsed and before any value is built.

    Examples
    --------
    >>> counts = ScenarioCounts()
    >>> counts(("obstacles", 4, "waypoints"), 0)
    >>> counts.points
    1
    >>> counts(("obstacles",), MAX_OBSTACLES)
    Traceback (most recent call last):
    ...
    usvplan.errors.ScenarioError: obstacles: 10001 moving obstacles (or more), at most 10000
    (DWA work per control step; see docs/limits.md)
    """

    def __init__(self) -> None:
        self.points = 0

    def __call__(self, path: tuple[object, ...], index: int) -> None:
        if path == ("obstacles",):
            if index >= MAX_OBSTACLES:
                check_count("obstacles", index + 1, "MAX_OBSTACLES", "moving obstacles (or more)")
        elif len(path) == 3 and path[0] == "obstacles" and path[2] in ("waypoints", "trajectory"):
            self.points += 1
            if self.points > MAX_OBSTACLE_POINTS:
                check_count(
                    f"obstacles[{path[1]}]",
                    self.points,
                    "MAX_OBSTACLE_POINTS",
                    "points over all obstacles so far",
                )
