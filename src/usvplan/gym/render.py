"""RGB frames of the usvplan environments (matplotlib, Agg; imported on the first render)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["draw"]


def draw(figure: Any, scenario: Any, observed: Any, size: int) -> tuple[Any, np.ndarray]:
    """Draw own ship, the obstacles and the goal over the map; return ``(figure, rgb)``.

    ``figure`` is what the previous call returned (``None`` the first time): the map is
    drawn once per scenario and the moving parts are redrawn.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from usvplan.viz.scene import hull_outline

    if figure is None or figure[2] is not scenario:
        if figure is not None:
            plt.close(figure[0])
        fig, ax = plt.subplots(figsize=(size / 100, size / 100), dpi=100)
        fig.subplots_adjust(0, 0, 1, 1)
        grid = scenario.grid
        ox, oy = grid.origin
        extent = (ox, ox + grid.width * grid.resolution, oy, oy + grid.height * grid.resolution)
        ax.imshow(grid.occupancy, cmap="Greys", origin="lower", extent=extent, vmin=0, vmax=1.4,
                  interpolation="nearest")  # fmt: skip
        ax.plot(*scenario.goal, "*", color="gold", ms=12, mec="k")
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        ax.set_axis_off()
        figure = (fig, ax, scenario, [])
    fig, ax, _, moving = figure
    for artist in moving:
        artist.remove()
    moving.clear()
    _, state, snap = observed
    r = scenario.vehicle.robot_radius
    for (x, y), radius in zip(np.asarray(snap.positions).reshape(-1, 2), snap.radii, strict=True):
        moving.append(ax.add_patch(plt.Circle((x, y), radius, color="tab:orange", alpha=0.8)))
    moving.append(ax.add_patch(plt.Circle((state.x, state.y), r, color="tab:red", alpha=0.4)))
    moving.append(ax.add_patch(plt.Polygon(hull_outline(state.x, state.y, state.psi, 2 * r, r),
                                           color="tab:red")))  # fmt: skip
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    return figure, rgb
