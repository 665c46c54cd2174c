"""A run as an MCAP file for Foxglove: ``usvplan simulate --mcap`` and ``usvplan export-run``.

Written with the Foxglove SDK (``foxglove-sdk``, extra ``view``) in a context of its
own; message times are the run's times from 0 [ns]; every pose is in frame ``map``
(x east, y north [m], z up; yaw counter-clockwise from x). Topics:

=====================  ==================  ======================================
topic                  schema              content
=====================  ==================  ======================================
``/usv/pose``          ``PoseInFrame``     own pose, every trace row
``/usv/trace``         JSON                every trace column, every trace row
``/usv/location``      ``LocationFix``     own latitude/longitude (geo runs only)
``/obstacles``         ``SceneUpdate``     every obstacle (cylinder of its radius,
                                           hull box of a vessel, name), every row
``/paths``             ``PosesInFrame``    the global path at 0 s, each replanned
                                           or timed path at its event's time
``/map``               ``Grid``            the occupancy (0 water, 100 land), at 0 s
``/goal``              ``SceneUpdate``     the goal and its tolerance disc, at 0 s
``/events``            ``Log``             the run's events at their times
=====================  ==================  ======================================

Examples
--------
>>> import io, tempfile, usvplan
>>> from mcap.reader import make_reader
>>> from usvplan.viz.report import write_outputs
>>> from usvplan.view.rundata import load_run
>>> result = usvplan.simulate({"map": {"rows": ["......"] * 3}, "planner": "astar",
...     "start": [0.5, 1.5, 0], "goal": [5.5, 1.5], "vehicle": {"v_max": 0.5},
...     "time_limit": 60, "control_dt": 0.2})
>>> folder = tempfile.mkdtemp()
>>> _ = write_outputs(result, folder)
>>> counts = write_mcap(load_run(folder), folder + "/run.mcap")
>>> counts["/usv/pose"] == len(result.trace["t"])
True
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write

__all__ = ["TOPICS", "write_mcap"]

TOPICS = ("/usv/pose", "/usv/trace", "/usv/location", "/obstacles", "/paths", "/map", "/goal",
          "/events")  # fmt: skip
"""The topics :func:`write_mcap` may write."""

FRAME_ID = "map"


def _ns(t: float) -> int:
    return round(t * 1e9)


class _Writer:
    """The SDK's channels of one file, and the helpers that build its messages."""

    def __init__(self, handle: Any) -> None:
        import foxglove
        from foxglove import channels as ch
        from foxglove import messages as msg

        self.msg = msg
        self.context = foxglove.Context()
        self.sink = foxglove.open_mcap(handle, context=self.context)
        ctx = {"context": self.context}
        self.pose = ch.PoseInFrameChannel("/usv/pose", **ctx)
        self.trace = foxglove.Channel("/usv/trace", schema=_TRACE_SCHEMA, **ctx)
        self.location = ch.LocationFixChannel("/usv/location", **ctx)
        self.obstacles = ch.SceneUpdateChannel("/obstacles", **ctx)
        self.paths = ch.PosesInFrameChannel("/paths", **ctx)
        self.map = ch.GridChannel("/map", **ctx)
        self.goal = ch.SceneUpdateChannel("/goal", **ctx)
        self.events = ch.LogChannel("/events", **ctx)
        self.counts = dict.fromkeys(TOPICS, 0)

    def stamp(self, t: float) -> Any:
        ns = _ns(t)
        return self.msg.Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)

    def pose_of(self, x: float, y: float, yaw: float) -> Any:
        m = self.msg
        return m.Pose(
            position=m.Vector3(x=float(x), y=float(y), z=0.0),
            orientation=m.Quaternion(z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0)),
        )

    def log(self, channel: Any, topic: str, message: Any, t: float) -> None:
        channel.log(message, log_time=_ns(t))
        self.counts[topic] += 1


_TRACE_SCHEMA = {
    "type": "object",
    "title": "usvplan.Trace",
    "description": "one row of trace.csv (SI units, radians; null for infinity)",
    "properties": {},
}


def _obstacle_entities(w: _Writer, run: Any, k: int, t: float, heading: np.ndarray) -> list:
    m = w.msg
    orange = m.Color(r=1.0, g=0.5, b=0.05, a=0.6)
    out = []
    for j, (x, y) in enumerate(run.obstacle_tracks[k]):
        r = float(run.obstacle_radii[j])
        pose = w.pose_of(x, y, float(heading[k, j]))
        cubes = []
        if run.obstacle_vessel[j] and run.obstacle_length[j] > 0:
            size = m.Vector3(x=float(run.obstacle_length[j]), y=float(run.obstacle_beam[j]), z=1.0)
            cubes = [m.CubePrimitive(pose=pose, size=size, color=m.Color(r=0.8, g=0.3, a=0.9))]
        label = m.TextPrimitive(
            pose=w.pose_of(x, y + r, 0.0), billboard=True, font_size=14.0,
            scale_invariant=True, color=m.Color(r=1.0, g=1.0, b=1.0, a=1.0),
            text=run.obstacle_names[j],
        )  # fmt: skip
        out.append(
            m.SceneEntity(
                timestamp=w.stamp(t),
                frame_id=FRAME_ID,
                id=f"obstacle/{j}",
                metadata=[m.KeyValuePair(key="name", value=run.obstacle_names[j])],
                cylinders=[
                    m.CylinderPrimitive(
                        pose=pose,
                        size=m.Vector3(x=2 * r, y=2 * r, z=0.5),
                        bottom_scale=1.0,
                        top_scale=1.0,
                        color=orange,
                    )
                ],
                cubes=cubes,
                texts=[label],
            )
        )
    return out


def _write_static(w: _Writer, run: Any) -> None:
    """The map, the goal, the paths and the events."""
    m = w.msg
    if run.occupancy is not None:
        occ = np.asarray(run.occupancy, dtype=np.uint8) * 100
        width = occ.shape[1]
        grid = m.Grid(
            timestamp=w.stamp(0.0), frame_id=FRAME_ID,
            pose=w.pose_of(run.origin[0], run.origin[1], 0.0), column_count=width,
            cell_size=m.Vector2(x=run.resolution, y=run.resolution), row_stride=width,
            cell_stride=1,
            fields=[m.PackedElementField(name="occupancy", offset=0,
                                         type=m.PackedElementFieldNumericType.Uint8)],
            data=occ.tobytes(),
        )  # fmt: skip
        w.log(w.map, "/map", grid, 0.0)
    gx, gy = (float(v) for v in run.goal[:2])
    tol = max(run.goal_tolerance, 1e-3)
    goal = m.SceneEntity(
        timestamp=w.stamp(0.0), frame_id=FRAME_ID, id="goal",
        cylinders=[m.CylinderPrimitive(pose=w.pose_of(gx, gy, 0.0),
                                       size=m.Vector3(x=2 * tol, y=2 * tol, z=0.1),
                                       bottom_scale=1.0, top_scale=1.0,
                                       color=m.Color(r=1.0, g=0.85, a=0.6))],
        texts=[m.TextPrimitive(pose=w.pose_of(gx, gy, 0.0), billboard=True, font_size=14.0,
                               scale_invariant=True, color=m.Color(r=1, g=1, b=1, a=1),
                               text="goal")],
    )  # fmt: skip
    w.log(w.goal, "/goal", m.SceneUpdate(entities=[goal]), 0.0)
    events = run.summary.get("events", [])
    path_times = [0.0] + [
        float(e["t"]) for e in events if e.get("kind") in ("replanned", "timed_path", "retimed")
    ]
    for i, path in enumerate(run.paths):
        t = path_times[i] if i < len(path_times) else path_times[-1]
        d = np.diff(path, axis=0)
        heading = np.append(np.arctan2(d[:, 1], d[:, 0]), 0.0)  # along each leg
        poses = [w.pose_of(x, y, a) for (x, y), a in zip(path, heading, strict=True)]
        w.log(w.paths, "/paths", m.PosesInFrame(timestamp=w.stamp(t), frame_id=FRAME_ID,
                                                 poses=poses), t)  # fmt: skip
    final = {"collision", "gave_up", "no_path", "timeout", "replan_failed"}
    for e in events:
        t = float(e.get("t") or 0.0)
        level = m.LogLevel.Warning if e.get("kind") in final else m.LogLevel.Info
        text = f"{e.get('kind')}: {e.get('detail', '')}"
        w.log(w.events, "/events", m.Log(timestamp=w.stamp(t), level=level, message=text,
                                          name="usvplan"), t)  # fmt: skip


def write_mcap(run: Any, path: str | os.PathLike[str]) -> dict[str, int]:
    """Write ``run`` (a :class:`~usvplan.view.rundata.RunData`) to ``path`` as MCAP.

    Returns the number of messages per topic. The file is written whole or not at all.

    Raises
    ------
    ModuleNotFoundError
        ``foxglove-sdk`` is not installed (``pip install usvplan[view]``).
    """
    from usvplan.view.rundata import obstacle_motion

    tr = run.trace
    columns = list(tr)
    heading, _ = obstacle_motion(run.obstacle_tracks, tr["t"])
    lat = lon = None
    if run.frame is not None:
        lat, lon = run.frame.to_geodetic(tr["x"], tr["y"])
    with atomic_write(Path(path), "wb") as handle:
        w = _Writer(handle)
        _write_static(w, run)
        m = w.msg
        for k, t in enumerate(tr["t"]):
            t = float(t)
            x, y, psi = float(tr["x"][k]), float(tr["y"][k]), float(tr["psi"][k])
            pose = m.PoseInFrame(timestamp=w.stamp(t), frame_id=FRAME_ID, pose=w.pose_of(x, y, psi))
            w.log(w.pose, "/usv/pose", pose, t)
            row = {c: float(tr[c][k]) for c in columns}
            w.trace.log(json.dumps({c: v if math.isfinite(v) else None for c, v in row.items()}),
                        log_time=_ns(t))  # fmt: skip
            w.counts["/usv/trace"] += 1
            if lat is not None:
                fix = m.LocationFix(timestamp=w.stamp(t), frame_id=FRAME_ID,
                                    latitude=float(lat[k]), longitude=float(lon[k]))  # fmt: skip
                w.log(w.location, "/usv/location", fix, t)
            if run.obstacle_tracks.shape[1]:
                update = m.SceneUpdate(entities=_obstacle_entities(w, run, k, t, heading))
                w.log(w.obstacles, "/obstacles", update, t)
        w.sink.close()
    return {k: v for k, v in w.counts.items() if v}
