"""Plots of a closed-loop run: the paper's Fig. 14 (map and tracks), Fig. 15 (time series), a GIF.

matplotlib is imported inside the functions with the Agg backend; every file is
written atomically (temporary file, then rename).
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write
from usvplan.viz.scene import hull_outline, latlon_ticks, scene_of

__all__ = ["animation_rows", "plot_fig14", "plot_fig15", "write_animation"]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path, **kwargs: Any) -> Path:
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format=path.suffix.lstrip(".") or "png", dpi=120, **kwargs)
    return path


def _draw_map(ax: Any, result: Any) -> None:
    grid = result.scenario.grid
    ox, oy = grid.origin
    extent = (ox, ox + grid.width * grid.resolution, oy, oy + grid.height * grid.resolution)
    ax.imshow(
        grid.occupancy,
        cmap="Greys",
        origin="lower",
        extent=extent,
        vmin=0,
        vmax=1.4,
        interpolation="nearest",
    )
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _obstacle_artists(ax: Any, plt: Any, scene: Any, k: int, label: bool = True) -> list:
    """Every visible obstacle at row ``k``: true-size hull or disc, a heading marker, its name."""
    artists = []
    size = 7.0  # [pt] the heading marker: seen at any zoom
    for j in np.flatnonzero(scene.visible(k)):
        x, y = scene.tracks[k, j]
        psi = float(scene.headings[k, j])
        length, beam = scene.hulls[j]
        if scene.vessel[j] and length > 0:
            shape = plt.Polygon(
                hull_outline(x, y, psi, length, beam),
                closed=True,
                color="tab:orange",
                alpha=0.8,
                zorder=4,
            )
        else:
            shape = plt.Circle((x, y), scene.radii[j], color="tab:orange", alpha=0.5, zorder=4)
        artists.append(ax.add_patch(shape))
        artists += ax.plot(
            [x],
            [y],
            marker=(3, 0, np.degrees(psi) - 90.0),
            ms=size,
            color="tab:orange",
            mec="k",
            mew=0.5,
            ls="none",
            zorder=5,
        )
        if label:
            artists.append(
                ax.annotate(
                    scene.names[j],
                    (x, y),
                    xytext=(5, 5),
                    textcoords="offset points",
                    fontsize=7,
                    zorder=6,
                )
            )
    return artists


def _own_artists(ax: Any, plt: Any, scene: Any, k: int) -> list:
    """Own hull at row ``k``: the disc of ``robot_radius``, a hull inside it, a heading marker."""
    x, y = scene.own[k]
    psi = float(scene.psi[k])
    r = scene.robot_radius
    return [
        ax.add_patch(plt.Circle((x, y), r, color="tab:red", alpha=0.35, zorder=6)),
        ax.add_patch(plt.Polygon(hull_outline(x, y, psi, 2 * r, r), color="tab:red", zorder=7)),
        *ax.plot([x], [y], marker=(3, 0, np.degrees(psi) - 90.0), ms=8, color="tab:red",
                 mec="k", mew=0.6, ls="none", zorder=8),
    ]  # fmt: skip


def _draw_goal(ax: Any, plt: Any, result: Any) -> None:
    sx, sy, _ = result.scenario.start
    gx, gy = result.scenario.goal
    ax.plot([sx], [sy], "s", color="tab:green", ms=8, mec="k", zorder=9, label="start")
    ax.plot([gx], [gy], "*", color="gold", ms=15, mec="k", zorder=9, label="goal")
    ax.add_patch(plt.Circle((gx, gy), result.scenario.goal_tolerance, fill=False,
                            color="darkgoldenrod", lw=0.8, zorder=9))  # fmt: skip


def _draw_paths(ax: Any, result: Any) -> None:
    """Global path on top of the driven track (dashed, so both stay visible)."""
    for i, p in enumerate(result.paths):
        label = "global path" if i == 0 else ("replanned path" if i == 1 else None)
        ax.plot(p[:, 0], p[:, 1], "--" if i == 0 else ":", color="tab:blue" if i == 0 else
                "tab:cyan", lw=1.6 if i == 0 else 1.0, zorder=5, label=label)  # fmt: skip


def plot_fig14(result: Any, path: str | os.PathLike[str], frame: Any = None) -> Path:
    """Map, paths, driven track, obstacle tracks and the closest approaches (paper Fig. 14).

    Zoomed on the route (:class:`~usvplan.viz.scene.Scene`); every obstacle is drawn
    with its hull (or disc), heading and name at the instant of its closest approach,
    joined to own hull there by a dotted line; the five closest are annotated with the
    gap [m] and the time [s], the eight closest named. With ``frame`` (a GeoFrame) the
    axes are in degrees.
    """
    plt = _pyplot()
    scene = scene_of(result)
    fig, ax = plt.subplots(figsize=(9.5, 7))
    _draw_map(ax, result)
    tr = result.trace
    ax.plot(tr["x"], tr["y"], "-", color="tab:red", lw=2.4, alpha=0.55, zorder=3,
            label="driven track")  # fmt: skip
    _draw_paths(ax, result)
    for j in range(scene.tracks.shape[1]):
        ax.plot(scene.tracks[:, j, 0], scene.tracks[:, j, 1], "-", color="tab:orange", lw=0.9,
                alpha=0.8, zorder=2, label="obstacle tracks" if j == 0 else None)  # fmt: skip
    order = np.argsort(scene.gaps[scene.cpa, np.arange(len(scene.cpa))])
    closest, named = order[:5], order[:8]  # gaps of the 5 closest, names of the 8 closest
    for j in range(scene.tracks.shape[1]):
        k = int(scene.cpa[j])
        if not scene.visible(k)[j]:
            continue
        _obstacle_artists(ax, plt, _only(scene, j), k, label=j in named)
        (ox, oy), (x, y) = scene.tracks[k, j], scene.own[k]
        ax.plot([x, ox], [y, oy], ":", color="k", lw=1.0, zorder=5)
        if j in closest:
            _own_artists(ax, plt, scene, k)
            note = f"{scene.gaps[k, j]:.2f} m at {scene.t[k]:.0f} s"
            box = {"boxstyle": "round,pad=0.2", "fc": "white", "alpha": 0.8}
            ax.annotate(note, ((x + ox) / 2, (y + oy) / 2), xytext=(6, -10), bbox=box,
                        textcoords="offset points", fontsize=7, zorder=9)  # fmt: skip
    _draw_goal(ax, plt, result)
    ax.set_xlim(scene.box[0], scene.box[1])
    ax.set_ylim(scene.box[2], scene.box[3])
    if frame is not None:
        latlon_ticks(ax, frame, scene.box)
    ax.set_title(f"{result.scenario.name or 'scenario'}: {result.outcome} "
                 "(closest approaches: dotted, hulls at that instant)", fontsize=10)  # fmt: skip
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
    fig.tight_layout()
    out = _save(fig, Path(path), bbox_inches="tight")  # the legend beside the map
    plt.close(fig)
    return out


class _only:
    """A view of a :class:`Scene` in which only obstacle ``j`` is visible."""

    def __init__(self, scene: Any, j: int) -> None:
        self._scene, self._j = scene, j

    def __getattr__(self, name: str) -> Any:
        return getattr(self._scene, name)

    def visible(self, k: int) -> np.ndarray:
        mask = np.zeros(self._scene.tracks.shape[1], dtype=bool)
        mask[self._j] = True
        return mask


def plot_fig15(result: Any, path: str | os.PathLike[str]) -> Path:
    """Attitude, linear velocity, angular velocity, distance to the moving obstacle (Fig. 15)."""
    plt = _pyplot()
    tr = result.trace
    t = tr["t"]
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    axes[0].plot(t, np.degrees(np.unwrap(tr["psi"])), color="tab:blue")
    axes[0].set_ylabel("attitude ψ [deg]")
    axes[1].plot(t, tr["u"], color="tab:blue", label="surge u")
    axes[1].plot(t, tr["cmd_v"], "--", color="tab:gray", lw=0.8, label="command")
    axes[1].set_ylabel("linear velocity [m/s]")
    axes[1].legend(fontsize=8)
    axes[2].plot(t, np.degrees(tr["r"]), color="tab:blue", label="yaw rate r")
    axes[2].plot(t, np.degrees(tr["cmd_omega"]), "--", color="tab:gray", lw=0.8, label="command")
    axes[2].set_ylabel("angular velocity [deg/s]")
    axes[2].legend(fontsize=8)
    moving = tr["dist_moving"]
    if np.isfinite(moving).any():
        axes[3].plot(t, moving, color="tab:red", label="hull to moving obstacle")
        margin = result.scenario.dwa.safety_margin
        axes[3].axhline(margin, color="k", ls=":", lw=1, label=f"safety margin {margin:g} m")
        axes[3].set_ylim(0, max(3.0, 1.2 * margin))
        axes[3].legend(fontsize=8)
    axes[3].set_ylabel("distance [m]")
    axes[3].set_xlabel("t [s]")
    labels = ("(a) attitude", "(b) linear velocity", "(c) angular velocity", "(d) distance")
    for ax, label in zip(axes, labels, strict=True):
        ax.set_title(label, loc="left", fontsize=9)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    out = _save(fig, Path(path))
    plt.close(fig)
    return out


def animation_rows(result: Any, max_frames: int = 150) -> np.ndarray:
    """The trace rows an animation shows: evenly spaced in time, at most ``max_frames``,
    one per control period at most, and the instant of the closest approach among them.

    >>> import types
    >>> r = types.SimpleNamespace(trace={"t": np.arange(0, 2000.0, 0.1),
    ...     "dist_moving": np.r_[np.ones(9999), 0.1, np.ones(10000)]},
    ...     scenario=types.SimpleNamespace(settings=types.SimpleNamespace(control_dt=0.5,
    ...     physics_dt=0.1)))
    >>> rows = animation_rows(r)
    >>> len(rows), 9999 in rows.tolist()
    (151, True)
    """
    tr = result.trace
    n = len(tr["t"])
    st = result.scenario.settings
    per_control = max(1, round(st.control_dt / st.physics_dt))
    count = max(2, min(max_frames, math.ceil(n / per_control)))
    rows = np.linspace(0, n - 1, min(count, n)).round().astype(int)
    moving = np.asarray(tr["dist_moving"], dtype=float)
    if np.isfinite(moving).any():
        rows = np.append(rows, int(np.argmin(moving)))
    return np.unique(rows)


def write_animation(
    result: Any,
    path: str | os.PathLike[str],
    frames: int = 150,
    fps: int | None = None,
    frame: Any = None,
) -> Path:
    """GIF of the run, written atomically: at most ``frames`` instants (:func:`animation_rows`),
    zoomed on the route, with own hull and trail, every obstacle's hull, heading, name and
    trail, the goal, and the time and least gap so far in the title.

    ``fps`` defaults to what makes the GIF last about 12 s (5 to 15 frames a second).
    """
    plt = _pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    tr = result.trace
    scene = scene_of(result)
    idx = animation_rows(result, frames)
    fps = fps or int(np.clip(round(len(idx) / 12.0), 5, 15))
    fig, ax = plt.subplots(figsize=(6, 6), dpi=80)
    _draw_map(ax, result)
    _draw_paths(ax, result)
    _draw_goal(ax, plt, result)
    ax.set_xlim(scene.box[0], scene.box[1])
    ax.set_ylim(scene.box[2], scene.box[3])
    if frame is not None:
        latlon_ticks(ax, frame, scene.box)
    (track,) = ax.plot([], [], "-", color="tab:red", lw=1.8, zorder=4)
    trails = [ax.plot([], [], "-", color="tab:orange", lw=1.0, zorder=3)[0]
              for _ in range(scene.tracks.shape[1])]  # fmt: skip
    title = ax.set_title("", fontsize=10)
    moving = np.asarray(tr["dist_moving"], dtype=float)
    tail = max(2, len(tr["t"]) // 20)  # obstacle trails: the last 1/20 of the run
    dynamic: list = []

    def draw(k: int) -> list:
        for artist in dynamic:
            artist.remove()
        dynamic.clear()
        track.set_data(tr["x"][: k + 1], tr["y"][: k + 1])
        for j, trail in enumerate(trails):
            trail.set_data(scene.tracks[max(0, k - tail) : k + 1, j, 0],
                           scene.tracks[max(0, k - tail) : k + 1, j, 1])  # fmt: skip
        dynamic.extend(_obstacle_artists(ax, plt, scene, k))
        dynamic.extend(_own_artists(ax, plt, scene, k))
        least = np.nanmin(moving[: k + 1]) if np.isfinite(moving[: k + 1]).any() else None
        gap = f", least gap so far {least:.2f} m" if least is not None else ""
        title.set_text(f"{result.scenario.name or 'run'}: t = {tr['t'][k]:.1f} s{gap}")
        return [track, title, *trails, *dynamic]

    anim = FuncAnimation(fig, draw, frames=idx, blit=False)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".gif", dir=target.parent)
    os.close(fd)
    try:
        anim.save(tmp, writer=PillowWriter(fps=fps))
        os.replace(tmp, target)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        plt.close(fig)
    return target
