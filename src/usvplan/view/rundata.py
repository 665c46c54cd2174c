"""What a run folder holds, read back: ``trace.csv``, ``summary.json`` and ``run.npz``.

``usvplan simulate`` writes ``run.npz`` beside the trace (:func:`run_arrays`): what the
trace and summary lack to replay the run — the map, every obstacle's true position at
each trace time, the radii, hulls and names of the obstacles, every global and timed
path, the start, the goal and the geo frame of the map when it has one. The viewer
(:mod:`usvplan.view.html`) and the MCAP export (:mod:`usvplan.view.mcap`) read a run
folder through :func:`load_run`; without ``run.npz`` (a folder of an older version) the
run loads with no map, obstacles or replans, and says so in :attr:`RunData.missing`.

Examples
--------
>>> import usvplan, tempfile
>>> from usvplan.viz.report import write_outputs
>>> result = usvplan.simulate({"map": {"rows": ["......"] * 3}, "planner": "astar",
...     "start": [0.5, 1.5, 0], "goal": [5.5, 1.5], "vehicle": {"v_max": 0.5},
...     "time_limit": 60, "control_dt": 0.2,
...     "obstacles": [{"name": "buoy", "radius": 0.2, "velocity": [0, 0], "start": [3, 0.2]}]})
>>> folder = tempfile.mkdtemp()
>>> _ = write_outputs(result, folder)
>>> run = load_run(folder)
>>> run.outcome, run.obstacle_names, run.obstacle_tracks.shape == (len(run.trace["t"]), 1, 2)
('reached', ['buoy'], True)
"""

from __future__ import annotations

import dataclasses
import io
import itertools
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from usvplan.errors import UsvplanError

__all__ = ["RunData", "load_run", "obstacle_motion", "run_arrays"]

RUN_ARRAYS = "run.npz"
"""The file name of :func:`run_arrays` in a run folder."""


def run_arrays(result: Any, frame: Any = None) -> bytes:
    """The ``run.npz`` bytes of a :class:`~usvplan.sim.simulator.SimResult`.

    ``frame`` is the map's :class:`~usvplan.geo.GeoFrame` (or ``None``). Obstacle
    positions are stored as float32 (0.1 mm at 1 km, a few cm at 1000 km), the map as
    booleans, every path as float64; compressed.
    """
    sc = result.scenario
    grid = sc.grid
    paths = [np.asarray(p, dtype=float).reshape(-1, 2) for p in result.paths]
    offsets = np.cumsum([0] + [len(p) for p in paths])
    obstacles = sc.obstacles
    critic = _colregs_spec(sc)
    buf = io.BytesIO()
    np.savez_compressed(
        buf,
        occupancy=np.asarray(grid.occupancy, dtype=bool),
        resolution=np.float64(grid.resolution),
        origin=np.asarray(grid.origin, dtype=float),
        start=np.asarray(sc.start, dtype=float),
        goal=np.asarray(sc.goal, dtype=float),
        robot_radius=np.float64(sc.vehicle.robot_radius),
        goal_tolerance=np.float64(sc.goal_tolerance),
        path_points=np.concatenate(paths) if paths else np.zeros((0, 2)),
        path_offsets=offsets.astype(np.int64),
        obstacle_tracks=np.asarray(result.obstacle_tracks, dtype=np.float32),
        obstacle_radii=np.asarray(result.obstacle_radii, dtype=float),
        obstacle_vessel=np.array([bool(ob.vessel) for ob in obstacles], dtype=bool),
        obstacle_length=np.array([ob.length for ob in obstacles], dtype=float),
        obstacle_beam=np.array([ob.beam for ob in obstacles], dtype=float),
        obstacle_names=np.array([ob.name or f"obstacle {i}" for i, ob in enumerate(obstacles)]),
        colregs=np.bool_(critic is not None),
        own_hull=np.array([float((critic or {}).get(k, 0.0)) for k in ("own_length", "own_beam")]),
        frame=np.array(json.dumps(frame.to_dict()) if frame is not None else ""),
    )
    return buf.getvalue()


def _colregs_spec(scenario: Any) -> Mapping[str, Any] | None:
    """The COLREGs critic's spec when the controller ran it, else ``None``."""
    for spec in getattr(scenario, "critic_specs", None) or ():
        if (spec.get("type") if isinstance(spec, Mapping) else spec) == "colregs":
            return spec if isinstance(spec, Mapping) else {}
    return None


@dataclasses.dataclass(frozen=True, eq=False)
class RunData:
    """A run read from its folder (:func:`load_run`); SI units, radians."""

    folder: Path
    trace: dict[str, np.ndarray]  # trace.csv, one array per column
    summary: dict[str, Any]  # summary.json
    occupancy: np.ndarray | None  # (H, W) bool, row 0 at y = origin[1]
    resolution: float
    origin: np.ndarray  # (2,) [m]
    start: np.ndarray  # (3,) x, y [m], heading [rad]
    goal: np.ndarray  # (2,) [m]
    robot_radius: float  # [m]
    goal_tolerance: float  # [m]
    paths: list[np.ndarray]  # global path, then every replan / timed path [m]
    obstacle_tracks: np.ndarray  # (T, n, 2) true positions at the trace times [m]
    obstacle_radii: np.ndarray  # (n,) [m]
    obstacle_vessel: np.ndarray  # (n,) bool: a ship with a hull (COLREGs)
    obstacle_length: np.ndarray  # (n,) [m]
    obstacle_beam: np.ndarray  # (n,) [m]
    obstacle_names: list[str]
    colregs: bool  # the controller ran the COLREGs critic
    own_hull: np.ndarray  # (2,) own length, beam [m] (0, 0: a disc of robot_radius)
    frame: Any  # GeoFrame or None
    missing: tuple[str, ...] = ()

    @property
    def outcome(self) -> str:
        """The run's outcome (``summary.json``)."""
        return str(self.summary.get("outcome", ""))


def _read_trace(path: Path) -> dict[str, np.ndarray]:
    try:
        with open(path) as handle:
            header = handle.readline().strip().split(",")
            table = np.loadtxt(handle, delimiter=",", ndmin=2)
    except (OSError, ValueError) as exc:
        raise UsvplanError(f"{path}: not a usvplan trace ({exc})") from None
    if "t" not in header or "x" not in header or table.shape[1] != len(header):
        raise UsvplanError(f"{path}: not a usvplan trace (header {','.join(header)})")
    return {name: table[:, i].copy() for i, name in enumerate(header)}


def _check_size(path: Path) -> None:
    """Refuse a trace larger than the longest run can write, before reading it."""
    from usvplan.limits import MAX_PHYSICS_STEPS

    # a row of trace_csv: 11 numbers of at most 16 characters ("%.9g") and their separators
    most = (MAX_PHYSICS_STEPS + 2) * 11 * 17
    size = path.stat().st_size
    if size > most:
        raise UsvplanError(
            f"{path}: {size} bytes, more than a run of MAX_PHYSICS_STEPS = {MAX_PHYSICS_STEPS} "
            f"steps writes ({most} bytes; see docs/limits.md)"
        )


def load_run(folder: str | os.PathLike[str]) -> RunData:
    """Read the run in ``folder`` (``trace.csv``, ``summary.json``, ``run.npz``).

    Raises
    ------
    UsvplanError
        ``folder`` has no ``trace.csv`` or ``summary.json``, one of them is not a
        usvplan file, or the trace is larger than the longest run writes.
    """
    folder = Path(folder)
    for name in ("trace.csv", "summary.json"):
        if not (folder / name).is_file():
            raise UsvplanError(f"{folder}: no {name} (not a `usvplan simulate` folder)")
    _check_size(folder / "trace.csv")
    trace = _read_trace(folder / "trace.csv")
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError) as exc:
        raise UsvplanError(f"{folder / 'summary.json'}: not JSON ({exc})") from None
    if not isinstance(summary, dict):
        raise UsvplanError(f"{folder / 'summary.json'}: expected a JSON object")
    arrays = folder / RUN_ARRAYS
    if arrays.is_file():
        return _with_arrays(folder, trace, summary, arrays)
    n = len(trace["t"])
    path = np.asarray(summary.get("global_path") or np.zeros((0, 2)), dtype=float).reshape(-1, 2)
    return RunData(
        folder=folder, trace=trace, summary=summary, occupancy=None, resolution=1.0,
        origin=np.zeros(2), start=np.array([trace["x"][0], trace["y"][0], trace["psi"][0]]),
        goal=path[-1] if len(path) else np.array([trace["x"][-1], trace["y"][-1]]),
        robot_radius=0.0, goal_tolerance=0.0, paths=[path] if len(path) else [],
        obstacle_tracks=np.zeros((n, 0, 2)), obstacle_radii=np.zeros(0),
        obstacle_vessel=np.zeros(0, dtype=bool), obstacle_length=np.zeros(0),
        obstacle_beam=np.zeros(0), obstacle_names=[], colregs=False, own_hull=np.zeros(2),
        frame=None,
        missing=(RUN_ARRAYS,),
    )  # fmt: skip


def _with_arrays(folder: Path, trace: dict, summary: dict, arrays: Path) -> RunData:
    from usvplan.geo import frame_from_dict

    try:
        with np.load(arrays, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise UsvplanError(f"{arrays}: not a usvplan run.npz ({exc})") from None
    offsets = d["path_offsets"]
    points = d["path_points"]
    tracks = np.asarray(d["obstacle_tracks"], dtype=float)
    if len(tracks) != len(trace["t"]):
        raise UsvplanError(
            f"{arrays}: {len(tracks)} obstacle samples for {len(trace['t'])} trace rows"
        )
    frame_text = str(d["frame"])
    return RunData(
        folder=folder, trace=trace, summary=summary, occupancy=d["occupancy"],
        resolution=float(d["resolution"]), origin=d["origin"], start=d["start"],
        goal=d["goal"], robot_radius=float(d["robot_radius"]),
        goal_tolerance=float(d["goal_tolerance"]),
        paths=[points[a:b] for a, b in itertools.pairwise(offsets)],
        obstacle_tracks=tracks, obstacle_radii=d["obstacle_radii"],
        obstacle_vessel=d["obstacle_vessel"], obstacle_length=d["obstacle_length"],
        obstacle_beam=d["obstacle_beam"], obstacle_names=[str(s) for s in d["obstacle_names"]],
        colregs=bool(d["colregs"]), own_hull=d["own_hull"],
        frame=frame_from_dict(json.loads(frame_text)) if frame_text else None,
    )  # fmt: skip


def obstacle_motion(tracks: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Heading [rad] and speed [m/s] of each obstacle at each row, ``(T, n)`` each.

    From central differences of ``tracks`` ``(T, n, 2)`` [m] at times ``t`` [s]; at rest
    an obstacle keeps the last heading it had (its first one before it moves).

    >>> t = np.array([0.0, 1.0, 2.0, 3.0])
    >>> tracks = np.array([[[0, 0]], [[0, 1]], [[0, 2]], [[0, 2]]], dtype=float)
    >>> heading, speed = obstacle_motion(tracks, t)
    >>> np.round(heading[:, 0], 3).tolist(), speed[:, 0].tolist()
    ([1.571, 1.571, 1.571, 1.571], [1.0, 1.0, 0.5, 0.0])
    """
    if len(t) < 2:
        return np.zeros(tracks.shape[:2]), np.zeros(tracks.shape[:2])
    vel = np.gradient(tracks, t, axis=0)
    speed = np.hypot(vel[..., 0], vel[..., 1])
    heading = np.arctan2(vel[..., 1], vel[..., 0])
    heading[speed < 1e-6] = np.nan  # at rest: keep the last heading seen
    for j in range(heading.shape[1]):
        col = heading[:, j]
        ok = np.flatnonzero(~np.isnan(col))
        if ok.size == 0:
            col[:] = 0.0
            continue
        idx = np.maximum.accumulate(np.where(~np.isnan(col), np.arange(len(col)), 0))
        col[:] = np.where(np.arange(len(col)) < ok[0], col[ok[0]], col[idx])
    return heading, speed
