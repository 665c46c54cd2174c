"""Figures of the global-planning experiments (paper Figs. 2, 5, 8, 12, 13).

Each figure is a row of panels; a panel shows the grid (cell lines), obstacles
(black squares), the start (green square) and goal (red square), one path
(line) and its nodes (circles). matplotlib is imported inside the function,
with the Agg backend.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from usvplan._atomic import atomic_write_bytes
from usvplan.maps.grid import GridMap

__all__ = ["Panel", "plot_panels"]


@dataclass(frozen=True)
class Panel:
    """One panel: a label, the path [m] (dense for curves) and its nodes [m]."""

    label: str
    path: np.ndarray
    nodes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


def plot_panels(
    grid: GridMap,
    start: Sequence[int],
    goal: Sequence[int],
    panels: Sequence[Panel],
    out: str | Path,
    *,
    title: str = "",
    ncols: int | None = None,
    dpi: int = 110,
) -> Path:
    """Draw ``panels`` side by side and write a PNG to ``out`` (atomically).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> g = GridMap(np.eye(4, dtype=bool)[::-1])
    >>> p = Panel("a", g.cell_to_world([[0, 0], [1, 1]]))
    >>> out = plot_panels(g, (0, 0), (1, 1), [p], pathlib.Path(tempfile.mkdtemp()) / "f.png")
    >>> out.read_bytes()[:4] == b"\\x89PNG"
    True
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    n = max(1, len(panels))
    ncols = ncols or min(n, 4)
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 4.4 * nrows), squeeze=False)
    res = grid.resolution
    ox, oy = grid.origin
    ys, xs = np.nonzero(grid.occupancy)
    s_w = grid.cell_to_world([start])[0]
    g_w = grid.cell_to_world([goal])[0]
    for k, ax in enumerate(axes.ravel()):
        if k >= n:
            ax.axis("off")
            continue
        panel = panels[k]
        ax.set_xlim(ox, ox + grid.width * res)
        ax.set_ylim(oy, oy + grid.height * res)
        ax.set_aspect("equal")
        if grid.width <= 80 and grid.height <= 80:
            ax.set_xticks(ox + np.arange(grid.width + 1) * res, minor=True)
            ax.set_yticks(oy + np.arange(grid.height + 1) * res, minor=True)
            ax.grid(which="minor", color="0.85", linewidth=0.5)
        squares = [
            Rectangle((ox + x * res, oy + y * res), res, res) for x, y in zip(xs, ys, strict=False)
        ]
        ax.add_collection(PatchCollection(squares, facecolor="black", edgecolor="none"))
        for centre, colour in ((s_w, "tab:green"), (g_w, "tab:red")):
            ax.add_patch(
                Rectangle(centre - 0.5 * res, res, res, facecolor=colour, edgecolor="none")
            )
        path = np.asarray(panel.path, dtype=float)
        if len(path):
            ax.plot(path[:, 0], path[:, 1], color="tab:red", linewidth=1.6)
        nodes = np.asarray(panel.nodes, dtype=float)
        if len(nodes):
            ax.plot(
                nodes[:, 0], nodes[:, 1], "o", markersize=4.5, markerfacecolor="none",
                markeredgecolor="tab:blue", markeredgewidth=1.1,
            )  # fmt: skip
        ax.set_title(panel.label, fontsize=10)
        ax.tick_params(labelsize=7)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    plt.close(fig)
    out = Path(out)
    atomic_write_bytes(out, buffer.getvalue())
    return out
