"""Figures of batch results: success against a swept key, time-to-goal distributions.

matplotlib is imported inside the functions (Agg backend); files are written
atomically (:mod:`usvplan.viz.sim_plots`' helpers).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from usvplan.viz.sim_plots import _pyplot, _save

__all__ = ["plot_success", "plot_times"]


def plot_success(table: Sequence[Mapping[str, Any]], key: str, path: Path) -> Path:
    """Success rate with its 95 % Wilson interval per value of ``key`` (a rate table
    of :func:`usvplan.experiments.results_report.rate_table`): a line over numbers,
    points over names."""
    plt = _pyplot()
    values = [g["value"] for g in table]
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
    x = np.array(values, dtype=float) if numeric else np.arange(len(values), dtype=float)
    rate = np.array([g["reached_rate"] for g in table])
    lo = np.array([g["reached_lo"] for g in table])
    hi = np.array([g["reached_hi"] for g in table])
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    ax.errorbar(x, rate, yerr=[rate - lo, hi - rate], fmt="o-" if numeric else "o",
                capsize=4, color="tab:blue", label="success (95 % Wilson)")  # fmt: skip
    for xi, g in zip(x, table, strict=True):
        ax.annotate(f"n={g['runs']}", (xi, g["reached_lo"]), textcoords="offset points",
                    xytext=(0, -14), ha="center", fontsize=8, color="0.35")  # fmt: skip
    if not numeric:
        ax.set_xticks(x, [str(v) for v in values])
    ax.set_ylim(-0.08, 1.05)
    ax.set_xlabel(key)
    ax.set_ylabel("success rate (reached)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    try:
        return _save(fig, path)
    finally:
        plt.close(fig)


def plot_times(panels: Mapping[str, Mapping[str, Sequence[float]]], path: Path) -> Path:
    """Empirical distribution (CDF) of the time to goal [s], one panel per grouping
    (``{"by difficulty": {"easy": [...], ...}, ...}``), one line per group."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(5.0 * len(panels), 4.0), squeeze=False)
    for ax, (title, series) in zip(axes[0], panels.items(), strict=True):
        for name, times in series.items():
            t = np.sort(np.asarray(times, dtype=float))
            if t.size == 0:
                continue
            frac = np.arange(1, t.size + 1) / t.size
            ax.step(np.concatenate([[t[0]], t]), np.concatenate([[0.0], frac]), where="post",
                    label=f"{name} (n={t.size})")  # fmt: skip
        ax.set_title(title)
        ax.set_xlabel("time to goal [s] (reached runs)")
        ax.set_ylim(0.0, 1.02)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8, loc="lower right")
    axes[0][0].set_ylabel("fraction of the group's reached runs")
    fig.tight_layout()
    try:
        return _save(fig, path)
    finally:
        plt.close(fig)
