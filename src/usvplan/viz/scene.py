"""What the run figures share: the view box, hull outlines, closest approaches, lat/lon ticks.

No matplotlib at import (the axes are passed in).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["Scene", "hull_outline", "latlon_ticks", "scene_of"]


def hull_outline(x: float, y: float, psi: float, length: float, beam: float) -> np.ndarray:
    """A pointed hull of ``length`` x ``beam`` [m] at ``(x, y)`` heading ``psi`` [rad], ``(5, 2)``.

    >>> hull_outline(0.0, 0.0, 0.0, 4.0, 2.0).round(3).tolist()
    [[2.0, 0.0], [1.0, 1.0], [-2.0, 1.0], [-2.0, -1.0], [1.0, -1.0]]
    """
    h, b = length / 2.0, beam / 2.0
    body = np.array([[h, 0.0], [h / 2, b], [-h, b], [-h, -b], [h / 2, -b]])
    c, s = math.cos(psi), math.sin(psi)
    return body @ np.array([[c, s], [-s, c]]) + (x, y)


class Scene:
    """A run's geometry for drawing: own track, obstacles with headings, closest approaches.

    ``box`` is the view (x0, x1, y0, y1) [m]: the track, the paths, the start and the
    goal with a margin — the whole map when it is not much larger (at most 2.5 times
    wider and taller), so a coastal run is drawn at the scale of its route.
    """

    def __init__(self, result: Any) -> None:
        from usvplan.view.rundata import obstacle_motion

        sc = result.scenario
        tr = result.trace
        self.t = tr["t"]
        self.own = np.column_stack([tr["x"], tr["y"]])
        self.psi = tr["psi"]
        self.tracks = result.obstacle_tracks
        self.radii = result.obstacle_radii
        self.names = [ob.name or f"obstacle {i}" for i, ob in enumerate(sc.obstacles)]
        self.vessel = [bool(ob.vessel) for ob in sc.obstacles]
        self.hulls = [(ob.length, ob.beam) for ob in sc.obstacles]
        self.headings, _ = obstacle_motion(self.tracks, self.t)
        self.robot_radius = sc.vehicle.robot_radius
        gap = np.hypot(*(self.tracks - self.own[:, None, :]).transpose(2, 0, 1)) - self.radii
        self.gaps = gap - self.robot_radius  # (T, n) hull-to-hull [m]
        self.cpa = np.argmin(self.gaps, axis=0) if self.gaps.size else np.zeros(0, dtype=int)
        grid = sc.grid
        ox, oy = grid.origin
        self.extent = (
            ox,
            ox + grid.width * grid.resolution,
            oy,
            oy + grid.height * grid.resolution,
        )
        self.box = self._box(result)

    def _box(self, result: Any) -> tuple[float, float, float, float]:
        pts = [
            self.own,
            np.asarray(result.scenario.start[:2])[None],
            np.asarray(result.scenario.goal)[None],
        ]
        pts += [np.asarray(p).reshape(-1, 2) for p in result.paths]
        allp = np.concatenate(pts)
        x0, y0 = allp.min(axis=0)
        x1, y1 = allp.max(axis=0)
        e = self.extent
        pad = max(0.12 * max(x1 - x0, y1 - y0), 6.0 * self.robot_radius)
        x0, x1, y0, y1 = x0 - pad, x1 + pad, y0 - pad, y1 + pad
        if (e[1] - e[0]) <= 2.5 * (x1 - x0) and (e[3] - e[2]) <= 2.5 * (y1 - y0):
            return e
        return (max(x0, e[0]), min(x1, e[1]), max(y0, e[2]), min(y1, e[3]))

    @property
    def marker_scale(self) -> float:
        """Metres per typographic point at the figure's size (7 in across the box)."""
        return (self.box[1] - self.box[0]) / (7.0 * 72.0)

    def visible(self, k: int) -> np.ndarray:
        """Obstacles inside the view box at row ``k``."""
        x, y = self.tracks[k, :, 0], self.tracks[k, :, 1]
        b = self.box
        return (x >= b[0]) & (x <= b[1]) & (y >= b[2]) & (y <= b[3])


def scene_of(result: Any) -> Scene:
    """The :class:`Scene` of a :class:`~usvplan.sim.simulator.SimResult`."""
    return Scene(result)


def latlon_ticks(ax: Any, frame: Any, box: tuple[float, float, float, float]) -> None:
    """Label the axes in degrees of longitude and latitude (``frame``: a GeoFrame).

    The x ticks are read along the box's middle latitude line, the y ticks along its
    middle meridian: exact for the frame's own grid lines, within the convergence of
    the meridians elsewhere (a fraction of a degree of rotation at harbour scale).
    """
    from matplotlib.ticker import FuncFormatter

    xm, ym = (box[0] + box[1]) / 2.0, (box[2] + box[3]) / 2.0
    # enough decimals to tell the ticks apart: about 1/50 of the box in degrees
    span = max(box[1] - box[0], box[3] - box[2]) / 111_320.0
    digits = int(np.clip(math.ceil(-math.log10(max(span / 50.0, 1e-9))), 0, 7))

    def lon_of(x: float, _pos: Any = None) -> str:
        _, lon = frame.to_geodetic(np.array([x]), np.array([ym]))
        return f"{float(lon[0]):.{digits}f}°"

    def lat_of(y: float, _pos: Any = None) -> str:
        lat, _ = frame.to_geodetic(np.array([xm]), np.array([y]))
        return f"{float(lat[0]):.{digits}f}°"

    ax.xaxis.set_major_formatter(FuncFormatter(lon_of))
    ax.yaxis.set_major_formatter(FuncFormatter(lat_of))
    ax.set_xlabel("longitude [deg]")
    ax.set_ylabel("latitude [deg]")
