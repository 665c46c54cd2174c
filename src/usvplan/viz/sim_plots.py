"""Plots of a closed-loop run: the paper's Fig. 14 (map and tracks), Fig. 15 (time series), a GIF.

matplotlib is imported inside the functions with the Agg backend; every file is
written atomically (temporary file, then rename).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write

__all__ = ["plot_fig14", "plot_fig15", "write_animation"]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> Path:
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format=path.suffix.lstrip(".") or "png", dpi=120)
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


def plot_fig14(result: Any, path: str | os.PathLike[str]) -> Path:
    """Map, global path(s), driven track and moving-obstacle tracks (paper Fig. 14)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 7))
    _draw_map(ax, result)
    for i, p in enumerate(result.paths):
        label = "global path" if i == 0 else ("replanned path" if i == 1 else None)
        style = "--" if i == 0 else ":"
        ax.plot(p[:, 0], p[:, 1], style, color="tab:blue", lw=1.2, label=label)
    tr = result.trace
    ax.plot(tr["x"], tr["y"], "-", color="tab:red", lw=1.6, label="USV track")
    tracks = result.obstacle_tracks
    for j in range(tracks.shape[1]):
        ax.plot(
            tracks[:, j, 0],
            tracks[:, j, 1],
            "-",
            color="tab:orange",
            lw=1.0,
            label="moving obstacle" if j == 0 else None,
        )
        k = int(np.argmin(np.hypot(tracks[:, j, 0] - tr["x"], tracks[:, j, 1] - tr["y"])))
        ax.add_patch(
            plt.Circle(tracks[k, j], result.obstacle_radii[j], color="tab:orange", alpha=0.5)
        )
        ax.add_patch(
            plt.Circle(
                (tr["x"][k], tr["y"][k]),
                result.scenario.vehicle.robot_radius,
                color="tab:red",
                alpha=0.6,
            )
        )
    sx, sy, _ = result.scenario.start
    gx, gy = result.scenario.goal
    ax.plot([sx], [sy], "s", color="tab:green", ms=8, label="start")
    ax.plot([gx], [gy], "s", color="tab:red", ms=8, label="goal")
    ax.set_title(f"{result.scenario.name or 'scenario'}: {result.outcome}")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    out = _save(fig, Path(path))
    plt.close(fig)
    return out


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


def write_animation(
    result: Any, path: str | os.PathLike[str], frames: int = 80, fps: int = 10
) -> Path:
    """GIF of the run (``frames`` evenly spaced instants), written atomically."""
    plt = _pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    tr = result.trace
    n = len(tr["t"])
    idx = np.unique(np.linspace(0, n - 1, max(2, min(frames, n))).astype(int))
    fig, ax = plt.subplots(figsize=(5, 5))
    _draw_map(ax, result)
    ax.plot(result.path[:, 0], result.path[:, 1], "--", color="tab:blue", lw=1)
    (track,) = ax.plot([], [], "-", color="tab:red", lw=1.5)
    hull = plt.Circle(
        (tr["x"][0], tr["y"][0]), result.scenario.vehicle.robot_radius * 3, color="tab:red"
    )
    ax.add_patch(hull)
    discs = []
    for j in range(result.obstacle_tracks.shape[1]):
        disc = plt.Circle(
            result.obstacle_tracks[0, j], result.obstacle_radii[j], color="tab:orange", alpha=0.7
        )
        ax.add_patch(disc)
        discs.append(disc)
    title = ax.set_title("")

    def draw(k: int) -> list:
        track.set_data(tr["x"][: k + 1], tr["y"][: k + 1])
        hull.center = (tr["x"][k], tr["y"][k])
        for j, disc in enumerate(discs):
            disc.center = tuple(result.obstacle_tracks[k, j])
        title.set_text(f"t = {tr['t'][k]:.0f} s")
        return [track, hull, *discs, title]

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
