"""Files of a run: ``trace.csv``, ``summary.json``, ``run.npz``, ``fig14.png``, ``fig15.png``,
``run.gif``.

``run.npz`` holds what a replay needs beyond the trace (map, obstacle positions, paths,
names, geo frame: :func:`usvplan.view.rundata.run_arrays`); ``usvplan view`` reads it.

All written atomically; the CLI (``usvplan simulate``) and ``usvplan reproduce
dynamic`` share this module. It lives in ``viz`` because it draws the figures
(matplotlib is imported inside :func:`write_outputs` only).
"""

from __future__ import annotations

import io
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_bytes, atomic_write_text, ensure_dir
from usvplan.sim.simulator import TRACE_COLUMNS, SimResult

__all__ = ["trace_csv", "write_outputs"]


def trace_csv(result: SimResult) -> str:
    """The trace as CSV text: one header line (:data:`TRACE_COLUMNS`), one row per physics step.

    Angles in radians, as in the trace; ``inf`` (no moving obstacle) is written as ``inf``.
    """
    buf = io.StringIO()
    buf.write(",".join(TRACE_COLUMNS) + "\n")
    table = np.column_stack([result.trace[c] for c in TRACE_COLUMNS])
    np.savetxt(buf, table, delimiter=",", fmt="%.9g")
    return buf.getvalue()


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    return value


def write_outputs(
    result: SimResult,
    out: str | os.PathLike[str],
    *,
    animate: bool = False,
    extra: dict[str, Any] | None = None,
    frame: Any = None,
) -> list[Path]:
    """Write the run's files into folder ``out``; return their paths.

    ``frame``: the map's :class:`~usvplan.geo.GeoFrame`, kept in ``run.npz`` so that
    the viewer draws the run in latitude/longitude.
    """
    from usvplan.view.rundata import RUN_ARRAYS, run_arrays
    from usvplan.viz import sim_plots  # matplotlib: only when the files are written

    folder = ensure_dir(out)
    written = []
    path = folder / "trace.csv"
    atomic_write_text(path, trace_csv(result))
    written.append(path)
    summary = result.summary()
    summary["global_path"] = np.asarray(result.path).tolist()
    if extra:
        summary.update(extra)
    path = folder / "summary.json"
    atomic_write_text(path, json.dumps(_jsonable(summary), indent=2) + "\n")
    written.append(path)
    path = folder / RUN_ARRAYS
    atomic_write_bytes(path, run_arrays(result, frame))
    written.append(path)
    written.append(sim_plots.plot_fig14(result, folder / "fig14.png", frame=frame))
    written.append(sim_plots.plot_fig15(result, folder / "fig15.png"))
    if animate:
        written.append(sim_plots.write_animation(result, folder / "run.gif", frame=frame))
    return written
