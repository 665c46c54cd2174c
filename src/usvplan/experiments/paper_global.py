"""``usvplan reproduce global``: the paper's Tables 1, 3, 4 and Figs. 2, 5, 8, 12, 13.

The experiments are described in ``scenarios/paper_global.yaml`` (maps, start and
goal per table and figure, the planner spec of every row and the paper's
reported figures). Its format::

    maps:    {name: path of a text grid, relative to the YAML file}
    tables:  {id: {title, map, start: [x, y], goal: [x, y],
                   rows: [{label, planner: {type: ..., **params}, paper: {...}}]}}
    figures: {id: {title, map, start, goal, panels: [{label, planner}]}}

Cells are 0-based ``(x, y)``, y up (the paper's coordinates minus 1). Every row
is planned once for its path and metrics, then timed: median and mean wall time
of ``runs`` calls (50; 5 with ``quick``, which the tables say) after a warm-up.
Metrics (SPEC section 6): turning points, length [m = cells on these maps],
maximum |curvature| [1/m] (``inf`` for polylines that turn), total heading
change [deg], continuity class, minimum clearance [m] (exact per segment for
polylines, at the dense samples for curves), and for grid paths the number of
diagonal steps that graze an obstacle vertex and of path cells inside a one-cell
gap (the hazards improvement 1 removes).

Outputs (all written atomically): ``table1.md/.csv``, ``table3.md/.csv``,
``table4.md/.csv``, ``fig2.png``, ``fig5.png``, ``fig8.png``, ``fig12.png``,
``fig13.png`` and ``summary.json``.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan._yaml import read_yaml_file
from usvplan.errors import ScenarioError
from usvplan.experiments._paths import scenario_path
from usvplan.maps.grid import GridMap
from usvplan.metrics import (
    continuity_class,
    max_abs_curvature,
    polyline_clearance,
    timing_stats,
    total_heading_change_deg,
)
from usvplan.planning.base import PlanResult
from usvplan.planning.registry import PLANNERS

__all__ = [
    "COLUMNS",
    "load_config",
    "measure",
    "one_cell_gaps",
    "run",
    "scenario_file",
    "vertex_grazes",
]

#: CSV columns, in order.
COLUMNS = (
    "label",
    "planner",
    "status",
    "turning_points",
    "length",
    "time_median_ms",
    "time_mean_ms",
    "runs",
    "max_curvature",
    "heading_change_deg",
    "continuity",
    "clearance",
    "vertex_grazes",
    "one_cell_gaps",
    "paper_turning_points",
    "paper_length",
    "paper_time_s",
    "paper_smooth",
)


def scenario_file() -> Path:
    """The experiment description shipped in ``scenarios/`` (also as package data)."""
    return scenario_path("paper_global.yaml")


def load_config(path: str | Path | None = None) -> dict[str, Any]:
    """Read and check the experiment YAML; map paths become absolute."""
    file = Path(path) if path is not None else scenario_file()
    if not file.is_file():
        raise ScenarioError(f"{file}: experiment description not found")
    cfg = read_yaml_file(file)
    if not isinstance(cfg, Mapping) or "maps" not in cfg or "tables" not in cfg:
        raise ScenarioError(f"{file}: needs 'maps' and 'tables'")
    maps = {k: (file.parent / v).resolve() for k, v in cfg["maps"].items()}
    for kind in ("tables", "figures"):
        for key, item in (cfg.get(kind) or {}).items():
            if item.get("map") not in maps:
                raise ScenarioError(f"{file}: {kind}.{key}.map: unknown map {item.get('map')!r}")
            for field in ("start", "goal"):
                v = item.get(field)
                if not (isinstance(v, list) and len(v) == 2):
                    raise ScenarioError(f"{file}: {kind}.{key}.{field}: expected [x, y]")
    return {**cfg, "maps": maps}


def _blocked(occ: np.ndarray, x: int, y: int) -> bool:
    h, w = occ.shape
    return not (0 <= x < w and 0 <= y < h) or bool(occ[y, x])


def vertex_grazes(occ: np.ndarray, cells: np.ndarray) -> int:
    """Diagonal steps of a cell path with exactly one orthogonal neighbour blocked.

    Examples
    --------
    >>> occ = np.zeros((3, 3), dtype=bool); occ[0, 1] = True
    >>> vertex_grazes(occ, np.array([[0, 0], [1, 1], [2, 2]]))
    1
    """
    count = 0
    c = np.asarray(cells, dtype=np.int64)
    for (x0, y0), (x1, y1) in itertools.pairwise(c):
        if x0 != x1 and y0 != y1:
            a, b = _blocked(occ, x1, y0), _blocked(occ, x0, y1)
            count += int(a != b)
    return count


def one_cell_gaps(occ: np.ndarray, cells: np.ndarray) -> int:
    """Path cells with both left/right or both up/down neighbours blocked (border included).

    Examples
    --------
    >>> occ = np.zeros((3, 3), dtype=bool); occ[1, 0] = occ[1, 2] = True
    >>> one_cell_gaps(occ, np.array([[1, 0], [1, 1], [1, 2]]))
    1
    """
    count = 0
    for x, y in np.asarray(cells, dtype=np.int64):
        lr = _blocked(occ, x - 1, y) and _blocked(occ, x + 1, y)
        ud = _blocked(occ, x, y - 1) and _blocked(occ, x, y + 1)
        count += int(lr or ud)
    return count


def _is_cell_path(result: PlanResult, grid: GridMap) -> bool:
    """Whether the path is a chain of 8-neighbour moves through ``cells``' centres."""
    if result.cells is None or len(result.cells) != len(result.path) or len(result.path) < 2:
        return False
    steps = np.abs(np.diff(np.asarray(result.cells), axis=0)).max()
    return bool(steps <= 1 and np.allclose(grid.cell_to_world(result.cells), result.path))


def measure(result: PlanResult, grid: GridMap) -> dict[str, Any]:
    """Metrics of one planner result (SPEC section 6), for the tables."""
    curve = result.info.get("curve")
    smoothed = bool(result.info.get("smoother"))  # the hybrid stages that ran a smoother
    if curve is not None:
        max_k = float(curve.max_curvature())
        continuity = continuity_class(curve)
    else:
        max_k = max_abs_curvature(points=result.path)
        continuity = continuity_class(result.path)
    if smoothed:
        clearance = float(result.info["clearance"])
    else:
        clearance = polyline_clearance(result.path, grid)
    cell_path = _is_cell_path(result, grid)
    return {
        "status": str(result.status),
        "turning_points": int(result.turning_points),
        "length": float(result.length),
        "max_curvature": max_k,
        "heading_change_deg": total_heading_change_deg(result.path),
        "continuity": continuity,
        "clearance": clearance,
        "vertex_grazes": vertex_grazes(grid.occupancy, result.cells) if cell_path else None,
        "one_cell_gaps": one_cell_gaps(grid.occupancy, result.cells) if cell_path else None,
    }


def _fmt(value: Any, digits: int = 2) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "smooth" if value else "unsmooth"
    if isinstance(value, float):
        if math.isinf(value):
            return "∞"
        return f"{value:.{digits}f}"
    return str(value)


def _markdown(title: str, rows: list[dict[str, Any]], runs: int, quick: bool) -> str:
    note = (
        f"Timing: median and mean of {runs} runs after a warm-up"
        + (" (QUICK MODE: too few runs for a real measurement)" if quick else "")
        + "; paper times are MATLAB 2024a on an i5-10300H."
    )
    head = (
        "| algorithm | turning points (paper) | length (paper) | time median / mean ms "
        "(paper s) | max curvature 1/m | heading change deg | continuity | clearance m | "
        "vertex grazes | one-cell gaps |"
    )
    lines = [f"## {title}", "", note, "", head, "|" + "---|" * 10]
    for r in rows:
        lines.append(
            f"| {r['label']} | {r['turning_points']} ({_fmt(r['paper_turning_points'])}) | "
            f"{_fmt(r['length'])} ({_fmt(r['paper_length'])}) | "
            f"{_fmt(r['time_median_ms'], 3)} / {_fmt(r['time_mean_ms'], 3)} "
            f"({_fmt(r['paper_time_s'], 3)}) | {_fmt(r['max_curvature'], 3)} | "
            f"{_fmt(r['heading_change_deg'], 1)} | {r['continuity']} | "
            f"{_fmt(r['clearance'], 3)} | {_fmt(r['vertex_grazes'])} | "
            f"{_fmt(r['one_cell_gaps'])} |"
        )
    lines += [
        "",
        "Paper smoothness column: "
        + ", ".join(f"{r['label']}: {_fmt(r['paper_smooth'])}" for r in rows),
        "",
    ]
    return "\n".join(lines)


def _csv(rows: list[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(COLUMNS), lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: _cell(r[k]) for k in COLUMNS})
    return buffer.getvalue()


def _cell(value: Any) -> str:
    """CSV text of a value: floats round-trip exactly (``repr``), None is empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _json_ready(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(v) for v in value]
    return value


def _nodes(result: PlanResult, grid: GridMap) -> np.ndarray:
    if "pruned" in result.info:
        return np.asarray(result.info["pruned"])
    return np.asarray(result.path)


def run(out: Path, *, quick: bool = False, progress: bool = True) -> list[Path]:
    """Run every table and figure; return the files written (see the module doc)."""
    from tqdm import tqdm

    from usvplan.maps.io import load_map
    from usvplan.viz.global_plots import Panel, plot_panels

    cfg = load_config()
    out = Path(out)
    runs, warmup = (5, 1) if quick else (50, 3)
    grids = {name: load_map(path) for name, path in cfg["maps"].items()}
    tables = cfg["tables"]
    figures = cfg.get("figures") or {}
    total = sum(len(t["rows"]) for t in tables.values()) + len(figures)
    bar = tqdm(total=total, desc="reproduce global", disable=not progress, unit="step")
    written: list[Path] = []
    summary: dict[str, Any] = {"quick": quick, "runs": runs, "warmup": warmup, "tables": {}}
    try:
        for tid, table in tables.items():
            grid = grids[table["map"]]
            start, goal = tuple(table["start"]), tuple(table["goal"])
            rows = []
            for row in table["rows"]:
                bar.set_postfix_str(f"{tid}: {row['label']}")
                planner = PLANNERS.make(row["planner"], where=f"{tid}.{row['label']}")
                result = planner.plan(grid, start, goal)
                stats = timing_stats(
                    lambda p=planner, g=grid, s=start, t=goal: p.plan(g, s, t), runs, warmup
                )
                paper = row.get("paper") or {}
                rows.append(
                    {
                        "label": row["label"],
                        "planner": json.dumps(row["planner"], sort_keys=True),
                        **measure(result, grid),
                        "time_median_ms": stats["median_s"] * 1e3,
                        "time_mean_ms": stats["mean_s"] * 1e3,
                        "runs": runs,
                        "paper_turning_points": paper.get("turning_points"),
                        "paper_length": paper.get("length"),
                        "paper_time_s": paper.get("time_s"),
                        "paper_smooth": paper.get("smooth"),
                    }
                )
                bar.update()
            md, cs = out / f"{tid}.md", out / f"{tid}.csv"
            atomic_write_text(md, _markdown(table["title"], rows, runs, quick))
            atomic_write_text(cs, _csv(rows))
            written += [md, cs]
            summary["tables"][tid] = {
                "title": table["title"],
                "map": table["map"],
                "start": list(start),
                "goal": list(goal),
                "rows": rows,
            }
        for fid, fig in figures.items():
            bar.set_postfix_str(fid)
            grid = grids[fig["map"]]
            start, goal = tuple(fig["start"]), tuple(fig["goal"])
            panels = []
            for panel in fig["panels"]:
                result = PLANNERS.make(panel["planner"]).plan(grid, start, goal)
                label = f"{panel['label']}: {result.turning_points} turns, {result.length:.2f} m"
                panels.append(Panel(label, result.path, _nodes(result, grid)))
            ncols = 4 if len(panels) > 4 else len(panels)
            written.append(
                plot_panels(grid, start, goal, panels, out / f"{fid}.png", title=fig["title"],
                            ncols=ncols)
            )  # fmt: skip
            bar.update()
    finally:
        bar.close()
    summary["files"] = [p.name for p in written]
    summary_path = out / "summary.json"
    atomic_write_text(summary_path, json.dumps(_json_ready(summary), indent=2) + "\n")
    written.append(summary_path)
    return written
