"""The viewer's data: a run (:class:`~usvplan.view.rundata.RunData`) as one JSON-ready dict.

:func:`run_document` decimates the run for display, converts every position to the
map's coordinates — ``[lat, lon]`` [deg] when the run has a geo frame, ``[y, x]`` [m]
otherwise (Leaflet's order: north first) — and renders the map as a PNG image layer.

Display limits (the run's files keep every sample):

* at most :data:`MAX_FRAMES` instants on the time slider, evenly spaced over the trace
  rows (the first and the last row always among them), and fewer when there are many
  obstacles: at most :data:`MAX_OBSTACLE_VALUES` obstacle coordinates in all;
* the driven track drawn with at most :data:`MAX_TRACK_POINTS` points;
* the map image at most :data:`MAX_MAP_PIXELS` pixels on its longer side (a pixel is
  land when any cell in it is: narrow land stays visible).

Headings [rad] are counter-clockwise from the map's x axis (east on a geo map);
obstacle headings and speeds come from their motion (central differences of the track).
"""

from __future__ import annotations

import base64
import io
import math
from typing import Any

import numpy as np

from usvplan.view.rundata import obstacle_motion

__all__ = [
    "MAX_FRAMES",
    "MAX_MAP_PIXELS",
    "MAX_OBSTACLE_VALUES",
    "MAX_TRACK_POINTS",
    "frame_rows",
    "run_document",
]

MAX_FRAMES = 2000
"""Most instants on the viewer's time slider."""
MAX_TRACK_POINTS = 20_000
"""Most points of the driven track as drawn."""
MAX_OBSTACLE_VALUES = 400_000
"""Most obstacle coordinates (frames x obstacles x 2) in one viewer file."""
MAX_MAP_PIXELS = 2048
"""Longest side of the map image [pixels]."""


def frame_rows(n_rows: int, n_obstacles: int) -> np.ndarray:
    """The trace rows shown on the slider: evenly spaced, first and last included.

    >>> frame_rows(5, 0).tolist()
    [0, 1, 2, 3, 4]
    >>> rows = frame_rows(100_000, 0)
    >>> len(rows), int(rows[0]), int(rows[-1])
    (2000, 0, 99999)
    >>> len(frame_rows(100_000, 1000))  # 400 000 coordinates / (1000 obstacles x 2)
    200
    """
    if n_rows <= 0:
        return np.zeros(0, dtype=int)
    budget = MAX_OBSTACLE_VALUES // max(1, 2 * n_obstacles)
    count = max(2, min(n_rows, MAX_FRAMES, budget))
    return np.unique(np.linspace(0, n_rows - 1, count).round().astype(int))


class _Projection:
    """Map coordinates of the run: geodetic with a frame, else metres as ``[y, x]``."""

    def __init__(self, frame: Any, scale: float) -> None:
        self.frame = frame
        # positions to about 1/100 of the hull size (and no finer than 0.1 mm)
        self.decimals = int(np.clip(math.ceil(-math.log10(max(scale, 1e-9) / 100.0)), 0, 4))
        if frame is not None:
            self.decimals = min(self.decimals + 5, 8)  # 1 deg of latitude is about 1e5 m

    def points(self, xy: np.ndarray) -> list:
        """``(N, 2)`` world points [m] as a list of ``[north, east]`` map coordinates."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if self.frame is None:
            out = np.column_stack([xy[:, 1], xy[:, 0]])
        else:
            lat, lon = self.frame.to_geodetic(xy[:, 0], xy[:, 1])
            out = np.column_stack([lat, lon])
        return np.round(out, self.decimals).tolist()


def _map_layer(run: Any, proj: _Projection) -> dict[str, Any] | None:
    """The occupancy as a PNG data URL with its corner coordinates (land dark, water clear)."""
    if run.occupancy is None or not run.occupancy.any():
        return None
    from PIL import Image

    occ = np.asarray(run.occupancy, dtype=bool)
    k = max(1, math.ceil(max(occ.shape) / MAX_MAP_PIXELS))
    if k > 1:  # max-pool k x k blocks: a pixel is land if any of its cells is
        h, w = (math.ceil(s / k) * k for s in occ.shape)
        padded = np.zeros((h, w), dtype=bool)
        padded[: occ.shape[0], : occ.shape[1]] = occ
        occ = padded.reshape(h // k, k, w // k, k).any(axis=(1, 3))
    rgba = np.zeros((*occ.shape, 4), dtype=np.uint8)
    rgba[occ] = (120, 112, 96, 255)
    buf = io.BytesIO()
    Image.fromarray(rgba[::-1], mode="RGBA").save(buf, format="PNG", optimize=True)
    ox, oy = (float(v) for v in run.origin)
    h_m = run.occupancy.shape[0] * run.resolution
    w_m = run.occupancy.shape[1] * run.resolution
    corners = proj.points(np.array([[ox, oy], [ox + w_m, oy + h_m]]))
    return {
        "image": "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode(),
        "bounds": corners,
    }


def _obstacles(run: Any, rows: np.ndarray, proj: _Projection) -> list[dict[str, Any]]:
    t = run.trace["t"]
    heading, speed = obstacle_motion(run.obstacle_tracks, t)
    out = []
    for j in range(run.obstacle_tracks.shape[1]):
        item = {
            "name": run.obstacle_names[j] if j < len(run.obstacle_names) else f"obstacle {j}",
            "radius": float(run.obstacle_radii[j]),
            "vessel": bool(run.obstacle_vessel[j]),
            "length": float(run.obstacle_length[j]),
            "beam": float(run.obstacle_beam[j]),
            "pos": proj.points(run.obstacle_tracks[rows, j]),
            "heading": np.round(heading[rows, j], 3).tolist(),
        }
        if run.colregs and item["vessel"]:
            from usvplan.colregs.domain import domain_axes

            axes = domain_axes(np.full(len(rows), item["length"]), speed[rows, j])
            item["domain"] = np.round(axes, 1).tolist()  # fore, aft, starboard, port [m]
        out.append(item)
    return out


def _closest_approaches(run: Any, proj: _Projection) -> list[dict[str, Any]]:
    """Per obstacle: the instant of the least hull gap, both positions and the gap [m]."""
    tr = run.trace
    own = np.column_stack([tr["x"], tr["y"]])
    out = []
    for j in range(run.obstacle_tracks.shape[1]):
        gap = np.hypot(*(run.obstacle_tracks[:, j] - own).T) - run.obstacle_radii[j]
        gap = gap - run.robot_radius
        k = int(np.argmin(gap))
        out.append(
            {
                "obstacle": j,
                "t": float(tr["t"][k]),
                "gap": round(float(gap[k]), 3),
                "own": proj.points(own[k])[0],
                "other": proj.points(run.obstacle_tracks[k, j])[0],
            }
        )
    return out


def _events(run: Any, proj: _Projection) -> list[dict[str, Any]]:
    tr = run.trace
    out = []
    for e in run.summary.get("events", []):
        k = int(np.clip(np.searchsorted(tr["t"], float(e.get("t", 0.0))), 0, len(tr["t"]) - 1))
        pos = proj.points(np.array([tr["x"][k], tr["y"][k]]))[0]
        out.append({"t": e.get("t"), "kind": e.get("kind"), "detail": e.get("detail"), "pos": pos})
    return out


def _paths(run: Any, proj: _Projection) -> list[dict[str, Any]]:
    out = []
    for i, path in enumerate(run.paths):
        label = "global path" if i == 0 else f"replanned path {i}"
        out.append({"label": label, "points": proj.points(path)})
    return out


def run_document(run: Any, title: str = "") -> dict[str, Any]:
    """The viewer's JSON-ready description of ``run`` (a :class:`RunData`).

    Keys: ``mode`` (``"geo"`` or ``"metric"``), ``title``, ``summary``, ``times`` [s]
    and ``own`` (positions, headings [rad], surge [m/s] at the slider's instants),
    ``track`` (the driven track), ``obstacles``, ``paths``, ``events``, ``cpa``,
    ``encounters``, ``start``, ``goal``, ``map``, ``limits``.
    """
    tr = run.trace
    n = len(tr["t"])
    n_obs = run.obstacle_tracks.shape[1]
    rows = frame_rows(n, n_obs)
    scale = run.robot_radius if run.robot_radius > 0 else max(run.resolution, 1e-3)
    proj = _Projection(run.frame, scale)
    own = np.column_stack([tr["x"], tr["y"]])
    step = max(1, math.ceil(n / MAX_TRACK_POINTS))
    track_rows = np.unique(np.r_[np.arange(0, n, step), n - 1]) if n else rows
    summary = {k: v for k, v in run.summary.items() if k not in ("events", "global_path")}
    return {
        "mode": "metric" if run.frame is None else "geo",
        "title": title or str(run.summary.get("scenario") or run.folder.name),
        "summary": summary,
        "times": np.round(tr["t"][rows], 3).tolist(),
        "rows": rows.tolist(),
        "own": {
            "pos": proj.points(own[rows]),
            "heading": np.round(tr["psi"][rows], 4).tolist(),
            "speed": np.round(tr["u"][rows], 3).tolist(),
            "radius": run.robot_radius,
            "length": float(run.own_hull[0]),
            "beam": float(run.own_hull[1]),
        },
        "track": proj.points(own[track_rows]),
        "track_times": np.round(tr["t"][track_rows], 3).tolist(),
        "obstacles": _obstacles(run, rows, proj),
        "paths": _paths(run, proj),
        "events": _events(run, proj),
        "cpa": _closest_approaches(run, proj),
        "encounters": run.summary.get("encounters") or [],
        "colregs": run.colregs,
        "start": proj.points(run.start[:2])[0],
        "goal": proj.points(run.goal[:2])[0],
        "goal_tolerance": run.goal_tolerance,
        "map": _map_layer(run, proj),
        "limits": {"frames": MAX_FRAMES, "track_points": MAX_TRACK_POINTS},
        "missing": list(run.missing),
    }
