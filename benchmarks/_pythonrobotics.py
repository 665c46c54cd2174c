"""PythonRobotics' DWA as a usvplan controller, so the same simulator drives both.

PythonRobotics (https://github.com/AtsushiSakai/PythonRobotics) is not a
dependency and nothing of it is copied here: :func:`register` loads its
``PathPlanning/DynamicWindowApproach/dynamic_window_approach.py`` from a path the
user gives and adds the controller ``pythonrobotics_dwa`` to
:data:`usvplan.control.base.CONTROLLERS`. A scenario then says
``controller: {type: pythonrobotics_dwa}``.

What the peer gets each control step (:meth:`PeerDWA.compute`):

* the state ``[x, y, psi, u, r]`` (its own layout: pose, surge speed, yaw rate);
* the goal: the *same local goal usvplan's DWA steers at*, the look-ahead point on
  the global path (:class:`usvplan.control.tracking.PathTracker` with the DWA's
  default settings: ``max(lookahead, 1.5 v_max predict_time)`` metres ahead, pulled
  back until the hull sees it). Given the final goal instead, a goal-seeking DWA
  drives straight into the clutter between; the global path is what usvplan's DWA
  is given too, so this is the like-for-like comparison;
* the obstacles as points, as it expects: the centres of the map's boundary
  cells (blocked cells with a free 4-neighbour, and a ring of cells just outside
  the map: its border is land to usvplan too) within ``sensing_range`` of the
  vessel (default: what it can reach over its horizon plus its radius and 0.1 m;
  never none: the nearest one is always given), plus points every
  ``rim_spacing`` metres round each moving disc's rim at its present position (it
  does not predict).

Its ``Config`` is set from the scenario: ``max_speed = v_max``, ``min_speed =
v_min``, ``max_yaw_rate = omega_max``, ``max_accel = a_v_max``,
``max_delta_yaw_rate = a_omega_max``, ``dt`` = the control period (its window
spans one ``dt`` and its command is held that long), ``predict_time``, and
``robot_radius`` = the hull radius plus half a cell's diagonal (a point at a cell
centre stands for the whole square: a hull disc clear of the point by that much
is clear of the square). The resolutions give ``v_samples x omega_samples``
samples of the window (400, as in its own default configuration; its default
resolutions would give 4 x 720 on a vessel that turns on the spot). Every
attribute is set under the name the file has (``max_yaw_rate`` or the older
``max_yawrate``, ...), as ``benchmarks/dwa.py`` does.

Batch runs happen in worker processes (``spawn``): pass :func:`register` and the
peer's path as the batch's ``initializer`` / ``initargs`` so each worker registers
it too (:func:`usvplan.sim.batch.run_jobs`).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from scipy.spatial import cKDTree

from dwa import LIMITS, _attribute
from usvplan.control.base import CONTROLLERS, Command, CommandStatus
from usvplan.control.tracking import PathTracker
from usvplan.maps.grid import GridMap
from usvplan.params import Params, param
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

NAME = "pythonrobotics_dwa"
_PEER: dict[str, Any] = {}  # the loaded module of this process


def load(path: str | Path) -> Any:
    """Load ``dynamic_window_approach.py`` from ``path`` (no animation)."""
    spec = importlib.util.spec_from_file_location("pythonrobotics_dwa", Path(path))
    if spec is None or spec.loader is None:
        raise SystemExit(f"--pythonrobotics: cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.show_animation = False
    return module


def register(path: str | Path) -> None:
    """Load the peer from ``path`` and register :class:`PeerDWA` (once per process)."""
    if "module" not in _PEER:
        _PEER["module"] = load(path)
    if NAME not in CONTROLLERS:
        CONTROLLERS.register(NAME, PeerDWA)


@dataclasses.dataclass(frozen=True)
class PeerParams(Params):
    """How the peer is fed (its own cost gains stay at their defaults)."""

    predict_time: float = param(3.0, unit="s", low=0.0, low_open=True, high=60.0, doc="horizon")
    v_samples: int = param(20, low=1, high=200, doc="speed samples across the window")
    omega_samples: int = param(20, low=1, high=200, doc="yaw-rate samples across the window")
    lookahead: float = param(2.0, unit="m", low=0.0, low_open=True, doc="as usvplan's DWA")
    static_margin: float = param(0.1, unit="m", low=0.0, doc="visibility of the look-ahead point")
    sensing_range: float = param(
        0.0,
        unit="m",
        low=0.0,
        doc="map points and discs within this are given (0: its reach, v_max predict_time, "
        "plus its radius and 0.1 m: farther points cannot change its choice in clutter)",
    )
    rim_spacing: float = param(
        0.05, unit="m", low=0.0, low_open=True, doc="spacing of the points round a moving disc"
    )


class PeerDWA:
    """PythonRobotics' ``dwa_control`` behind usvplan's controller contract."""

    name: ClassVar[str] = NAME
    Params: ClassVar[type] = PeerParams

    def __init__(
        self,
        params: PeerParams,
        vehicle: VehicleParams,
        grid: GridMap,
        control_period: float | None = None,
        current: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        if "module" not in _PEER:
            raise RuntimeError("PythonRobotics' DWA is not loaded: call register(path) first")
        self.peer = _PEER["module"]
        self.params, self.vehicle, self.grid = params, vehicle, grid
        dt = float(control_period or 0.1)
        self.config = self._config(dt)
        self.tracker = PathTracker(
            grid,
            ahead=max(params.lookahead, 1.5 * vehicle.v_max * params.predict_time),
            visible=True,
            need=vehicle.robot_radius + params.static_margin,
            window=max(8, int(4 * params.lookahead / (0.25 * grid.resolution))),
        )
        occ = grid.occupancy
        free = ~occ
        edge = np.zeros_like(occ)
        edge[1:, :] |= free[:-1, :]
        edge[:-1, :] |= free[1:, :]
        edge[:, 1:] |= free[:, :-1]
        edge[:, :-1] |= free[:, 1:]
        rows, cols = np.nonzero(occ & edge)
        # the map's border counts as land in usvplan (GridMap.clearance): a ring of
        # blocked cells just outside it
        h, w = occ.shape
        ring_x = np.concatenate([np.arange(-1, w + 1), np.arange(-1, w + 1), np.full(h, -1),
                                 np.full(h, w)])  # fmt: skip
        ring_y = np.concatenate([np.full(w + 2, -1), np.full(w + 2, h), np.arange(h),
                                 np.arange(h)])  # fmt: skip
        cells = np.column_stack([np.concatenate([cols, ring_x]), np.concatenate([rows, ring_y])])
        self.points = grid.cell_to_world(cells)
        self.tree = cKDTree(self.points)
        self.range = params.sensing_range or (
            vehicle.v_max * params.predict_time + self.config.robot_radius + 0.1
        )

    def _config(self, dt: float) -> Any:
        veh, p = self.vehicle, self.params
        config = self.peer.Config()
        values = {
            "max_speed": veh.v_max,
            "max_yaw_rate": veh.omega_max,
            "max_accel": veh.a_v_max,
            "max_delta_yaw_rate": veh.a_omega_max,
            "dt": dt,
            "predict_time": p.predict_time,
            "robot_radius": veh.robot_radius + self.grid.resolution * math.sqrt(0.5),
        }
        settings = {_attribute(config, role): values[role] for role in LIMITS}
        settings["min_speed"] = veh.v_min
        # a hair over width / n so that np.arange yields exactly n values per axis
        settings[_attribute(config, "v_resolution")] = (
            2 * veh.a_v_max * dt / p.v_samples * (1 + 1e-9)
        )
        settings[_attribute(config, "yaw_rate_resolution")] = (
            2 * veh.a_omega_max * dt / p.omega_samples * (1 + 1e-9)
        )
        for name, value in settings.items():
            setattr(config, name, value)
        return config

    def reset(self, path: np.ndarray) -> None:
        """Follow a new global path ((N, 2) world metres, start -> goal)."""
        self.tracker.reset(path)

    @property
    def remaining(self) -> float:
        """Arc length [m] still to go along the path (only shrinks)."""
        return self.tracker.remaining

    def obstacle_points(self, x: float, y: float, obstacles: ObstacleSnapshot) -> np.ndarray:
        """The points the peer is given at ``(x, y)`` (see the module docs)."""
        near = self.tree.query_ball_point([x, y], self.range)
        if not near:
            near = [int(self.tree.query([x, y])[1])]
        parts = [self.points[np.asarray(near, dtype=int)]]
        if len(obstacles):
            pos, radii = obstacles.positions, obstacles.radii
            gap = np.hypot(pos[:, 0] - x, pos[:, 1] - y) - radii
            seen = gap < self.range
            for (cx, cy), rad in zip(pos[seen], radii[seen], strict=True):
                n = max(8, math.ceil(2 * math.pi * rad / self.params.rim_spacing))
                a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
                parts.append(np.column_stack([cx + rad * np.cos(a), cy + rad * np.sin(a)]))
        return np.vstack(parts)

    def compute(self, state: State, obstacles: ObstacleSnapshot, t: float = 0.0) -> Command:
        """The peer's command for the next control period."""
        x, y = float(state.x), float(state.y)
        target = self.tracker.lookahead_point(x, y)
        xs = np.array([x, y, float(state.psi), float(state.u), float(state.r)])
        ob = self.obstacle_points(x, y, obstacles)
        u, _ = self.peer.dwa_control(xs, self.config, np.asarray(target, dtype=float), ob)
        return Command(float(u[0]), float(u[1]), CommandStatus.OK, {"t": t, "target": target})


def peer_jobs(paths: list[Path]) -> list[Any]:
    """Batch jobs of the scenario files ``paths`` with the peer as their controller.

    Each scenario is read as a mapping, its map file named by absolute path and its
    ``controller`` replaced; the key is the file's path plus ``#pythonrobotics``.
    """
    from usvplan._yaml import read_yaml_file
    from usvplan.sim.batch import job_from_mapping

    jobs = []
    for p in paths:
        data = dict(read_yaml_file(p))
        spec = data["map"]
        if isinstance(spec, dict) and isinstance(spec.get("file"), str):
            data["map"] = {**spec, "file": str((p.parent / spec["file"]).resolve())}
        elif isinstance(spec, str):
            data["map"] = str((p.parent / spec).resolve())
        data["controller"] = {"type": NAME}
        jobs.append(job_from_mapping(f"{p}#pythonrobotics", data))
    return jobs


def run_peer(paths: list[Path], source: Path, workers: int, out: Path) -> list[dict[str, Any]]:
    """Run the peer on the scenario files ``paths`` (rows keyed by the files' paths)."""
    from usvplan.sim.batch import run_jobs

    register(source)  # here too: the scenarios are validated in this process
    rows = run_jobs(
        peer_jobs(paths), workers, out=out, progress=True, initializer=register,
        initargs=(str(source),),
    )  # fmt: skip
    for row in rows:
        row["scenario"] = row["scenario"].removesuffix("#pythonrobotics")
    return rows
