"""The Imazu figure: one panel per case, own tracks with the COLREGs critic on and off.

matplotlib is imported inside the function (Agg backend); the file is written whole.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

from usvplan.viz.sim_plots import _pyplot, _save

__all__ = ["plot_imazu"]


def plot_imazu(rows: list[dict[str, Any]], path: str | os.PathLike[str]) -> Path:
    """Panels of the runs in ``rows`` (from :func:`usvplan.experiments.imazu.run_case`).

    Each panel: own track with COLREGs off (grey) and on (blue), the targets' tracks
    (red, a dot at the start), metres. A collision is marked with a cross.
    """
    plt = _pyplot()
    cases = sorted({r["case"] for r in rows})
    cols = min(6, len(cases))
    nrows = math.ceil(len(cases) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(2.6 * cols, 2.8 * nrows), squeeze=False)
    for ax in axes.flat:
        ax.set_axis_off()
    for ax, case in zip(axes.flat, cases, strict=False):
        ax.set_axis_on()
        runs = {r["colregs"]: r for r in rows if r["case"] == case}
        any_run = next(iter(runs.values()))
        targets = any_run["targets"]  # (T, n, 2)
        for j in range(targets.shape[1]):
            ax.plot(targets[:, j, 0], targets[:, j, 1], color="tab:red", lw=0.8)
            ax.plot(targets[0, j, 0], targets[0, j, 1], "o", color="tab:red", ms=2.5)
        for mode, colour in ((False, "0.6"), (True, "tab:blue")):
            if mode not in runs:
                continue
            track = runs[mode]["track"]
            ax.plot(track[:, 0], track[:, 1], color=colour, lw=1.0)
            if runs[mode]["outcome"] == "collision":
                ax.plot(track[-1, 0], track[-1, 1], "x", color="k", ms=6)
        ok = "".join(
            f" {'on' if m else 'off'}:{'ok' if runs[m]['compliant'] else 'x'}" for m in sorted(runs)
        )
        ax.set_title(f"Imazu {case}{ok}", fontsize=8)
        ax.set_xlim(0.0, 800.0)
        ax.set_ylim(0.0, 800.0)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
    fig.suptitle("Imazu cases: own ship COLREGs off (grey) / on (blue), targets (red)", fontsize=9)
    fig.tight_layout()
    out = _save(fig, Path(path))
    plt.close(fig)
    return out
