"""Figure of one planning query: map, start, goal, path and its nodes (PNG)."""

from __future__ import annotations

import io
import os
from collections.abc import Sequence

import numpy as np

from usvplan._atomic import atomic_write_bytes
from usvplan.maps.grid import GridMap
from usvplan.planning.base import PlanResult

__all__ = ["plot_plan"]


def plot_plan(
    grid: GridMap,
    result: PlanResult,
    out: str | os.PathLike[str],
    *,
    start: Sequence[int],
    goal: Sequence[int],
    title: str | None = None,
    dpi: int = 120,
) -> None:
    """Write a PNG of ``result`` on ``grid`` to ``out`` (atomically).

    World coordinates [m], origin lower-left (y up); obstacles dark, water white;
    start (green circle) and goal (red star) at their cell centres; the path as a
    line with its nodes as dots. A result without a path shows start and goal only.

    Examples
    --------
    >>> import numpy as np, tempfile, pathlib
    >>> from usvplan.planning.astar import AStar
    >>> occ = np.zeros((6, 8), dtype=bool); occ[1:5, 4] = True
    >>> r = AStar(AStar.Params()).plan(occ, (1, 1), (6, 4))
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "plan.png"
    >>> plot_plan(GridMap(occ), r, out, start=(1, 1), goal=(6, 4))
    >>> out.read_bytes()[:4] == b"\\x89PNG"
    True
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ox, oy = grid.origin
    res = grid.resolution
    extent = (ox, ox + grid.width * res, oy, oy + grid.height * res)
    aspect = grid.height / max(grid.width, 1)
    fig, ax = plt.subplots(figsize=(7.0, max(2.5, 7.0 * aspect)))
    ax.imshow(
        grid.occupancy,
        origin="lower",
        extent=extent,
        cmap="Greys",
        vmin=0,
        vmax=1.25,
        interpolation="nearest",
    )
    path = np.asarray(result.path, dtype=float)
    if len(path):
        ax.plot(path[:, 0], path[:, 1], "-", color="tab:blue", lw=1.6, label="path")
        if len(path) <= 400:
            ax.plot(path[:, 0], path[:, 1], ".", color="tab:blue", ms=4)
    s, g = grid.cell_to_world([list(start), list(goal)])
    ax.plot(*s, "o", color="tab:green", ms=8, label="start")
    ax.plot(*g, "*", color="tab:red", ms=12, label="goal")
    length = f"{result.length:.2f} m" if np.isfinite(result.length) else "no path"
    ax.set_title(title or f"{result.planner}: {result.status.value}, {length}")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.legend(loc="upper right", fontsize=8)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    atomic_write_bytes(out, buffer.getvalue())
