"""A report of batch and sweep results: rate tables with Wilson intervals, plots.

:func:`rate_table` groups rows by a key (``difficulty``, ``outcome`` columns, or a
swept parameter ``params.dwa.predict_time``) and gives, per group, the runs and
the success (``reached``), collision and timeout counts and rates, each with its
Wilson score interval (:func:`wilson_interval`, by
``scipy.stats.binomtest(...).proportion_ci(method="wilson")``), and the mean and
median time to goal over the reached runs. :func:`swept_keys` finds the
parameters that take more than one value (and ``code_version`` when the results
hold several). :func:`write_report` writes ``report.md`` (every table) and the
figures (``success_by_KEY.png``: success with its interval against each swept
key; ``time_to_goal.png``: the distribution of the time to goal by difficulty and
by the first swept key) into a folder, as a set.

Rows measured more than once (``--rerun``) count once: the newest row of each
``(run_id, hash, params, code_version)``.

Examples
--------
>>> rows = [{"outcome": o, "difficulty": "easy", "params": "{}", "time_to_goal_s": t}
...         for o, t in (("reached", 10.0), ("reached", 20.0), ("collision", None))]
>>> (g,) = rate_table(rows, "difficulty")
>>> g["value"], g["runs"], g["reached"], round(g["reached_rate"], 4), g["mean_time_s"]
('easy', 3, 2, 0.6667, 15.0)
>>> [round(v, 4) for v in (g["reached_lo"], g["reached_hi"])]
[0.2077, 0.9385]
"""

from __future__ import annotations

import collections
import json
import math
import os
import statistics
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["latest", "rate_table", "swept_keys", "wilson_interval", "write_report"]

RATES = ("reached", "collision", "timeout")
"""The outcomes the tables give rates of (success is ``reached``)."""


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a proportion ``k / n`` (``nan`` for ``n = 0``).

    >>> [round(v, 4) for v in wilson_interval(0, 10)]
    [0.0, 0.2775]
    """
    if n == 0:
        return (math.nan, math.nan)
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def latest(rows: Iterable[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The newest row of each run (by ``run_id``, ``hash``, ``params``,
    ``code_version``; rows without those keys are all kept), in order."""
    keyed: dict[Any, Mapping[str, Any]] = {}
    for i, row in enumerate(rows):
        key = tuple(row.get(k) for k in ("run_id", "hash", "params", "code_version"))
        keyed[key if row.get("run_id") is not None else i] = row
    return list(keyed.values())


def _params(row: Mapping[str, Any]) -> dict[str, Any]:
    text = row.get("params") or "{}"
    return json.loads(text) if isinstance(text, str) else dict(text)


def value_of(row: Mapping[str, Any], key: str) -> Any:
    """A row's value of ``key``: a column, or ``params.NAME`` for a swept parameter."""
    if key.startswith("params."):
        return _params(row).get(key[len("params.") :])
    return row.get(key)


def swept_keys(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """``params.NAME`` of every parameter with more than one value (JSON-compared), in
    first-seen order, then ``code_version`` if there are several."""
    seen: dict[str, set[str]] = {}
    for row in rows:
        for name, value in _params(row).items():
            seen.setdefault(name, set()).add(json.dumps(value, sort_keys=True))
    keys = [f"params.{k}" for k, v in seen.items() if len(v) > 1]
    if len({r.get("code_version") for r in rows}) > 1:
        keys.append("code_version")
    return keys


def _sort_key(value: Any) -> tuple:
    if isinstance(value, bool) or value is None:
        return (1, str(value))
    if isinstance(value, int | float):
        return (0, float(value))
    return (1, json.dumps(value, sort_keys=True) if not isinstance(value, str) else value)


def _label(value: Any) -> str:
    return "-" if value is None else value if isinstance(value, str) else json.dumps(value)


def rate_table(rows: Iterable[Mapping[str, Any]], key: str) -> list[dict[str, Any]]:
    """Per value of ``key`` (sorted; numbers by value): ``value``, ``runs``, and for each
    of :data:`RATES` the count, ``_rate``, ``_lo`` and ``_hi`` (95 % Wilson), then
    ``mean_time_s`` / ``median_time_s`` over the reached runs (``None`` if none)."""
    groups: dict[str, list[Mapping[str, Any]]] = collections.defaultdict(list)
    values: dict[str, Any] = {}
    for row in rows:
        v = value_of(row, key)
        label = json.dumps(v, sort_keys=True)
        groups[label].append(row)
        values[label] = v
    table = []
    for label in sorted(groups, key=lambda s: _sort_key(values[s])):
        group = groups[label]
        n = len(group)
        entry: dict[str, Any] = {"value": values[label], "runs": n}
        counts = collections.Counter(r["outcome"] for r in group)
        for outcome in RATES:
            k = counts.get(outcome, 0)
            lo, hi = wilson_interval(k, n)
            entry.update({outcome: k, f"{outcome}_rate": k / n, f"{outcome}_lo": lo,
                          f"{outcome}_hi": hi})  # fmt: skip
        times = [float(r["time_to_goal_s"]) for r in group if r["outcome"] == "reached"]
        entry["mean_time_s"] = statistics.fmean(times) if times else None
        entry["median_time_s"] = statistics.median(times) if times else None
        table.append(entry)
    return table


def markdown_table(table: Sequence[Mapping[str, Any]], key: str) -> str:
    """One rate table as Markdown (rates with their 95 % Wilson interval)."""
    head = f"| {key} | runs | success | collision | timeout | mean t_goal [s] | median [s] |"
    lines = [head, "|---|---:|---|---|---|---:|---:|"]
    for g in table:
        cells = [f"{g[f'{o}_rate']:.3f} [{g[f'{o}_lo']:.3f}, {g[f'{o}_hi']:.3f}]" for o in RATES]
        mean = "-" if g["mean_time_s"] is None else f"{g['mean_time_s']:.1f}"
        median = "-" if g["median_time_s"] is None else f"{g['median_time_s']:.1f}"
        lines.append(f"| {_label(g['value'])} | {g['runs']} | " + " | ".join(cells)
                     + f" | {mean} | {median} |")  # fmt: skip
    return "\n".join(lines)


def _times_by(rows: Sequence[Mapping[str, Any]], key: str) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {_label(g["value"]): [] for g in rate_table(rows, key)}
    for row in rows:
        if row["outcome"] == "reached":
            out[_label(value_of(row, key))].append(float(row["time_to_goal_s"]))
    return out


def write_report(
    results: str | os.PathLike[str] | Iterable[Mapping[str, Any]], out: str | os.PathLike[str]
) -> list[Path]:
    """Write ``report.md`` and the figures for ``results`` (a results folder or CSV, or
    rows) into folder ``out`` (as a set); return the files written.

    Raises
    ------
    ParameterError, FileNotFoundError
        ``results`` is not a usvplan results dataset, or has no rows.
    """
    from usvplan._atomic import atomic_write_text, output_folder
    from usvplan.errors import ParameterError
    from usvplan.viz.batch_plots import plot_success, plot_times

    source = None
    if isinstance(results, str | os.PathLike):
        from usvplan.sim.batch.store import read_results

        source = Path(results)
        results = read_results(source)
    rows = latest(results)
    if not rows:
        raise ParameterError(f"{source or 'results'}: no rows to report")
    keys = ["difficulty", *swept_keys(rows)]
    names = ["report.md", "time_to_goal.png", *(f"success_by_{_file(k)}.png" for k in keys[1:])]
    out_path = Path(out)
    text = [f"# Results{f' of {source}' if source else ''}", "",
            f"{len(rows)} runs. Rates with 95 % Wilson score intervals; times over the "
            "reached runs.", ""]  # fmt: skip
    with output_folder(out_path, inputs=[source] if source else [], names=names) as tmp:
        for key in keys:
            table = rate_table(rows, key)
            name = key.removeprefix("params.")
            text += [f"## By {name}", "", markdown_table(table, name), ""]
            if key != "difficulty":
                figure = f"success_by_{_file(key)}.png"
                plot_success(table, key.removeprefix("params."), tmp / figure)
                text += [f"![success by {name}]({figure})", ""]
        panels = {f"by {k.removeprefix('params.')}": _times_by(rows, k) for k in keys[:2]}
        plot_times(panels, tmp / "time_to_goal.png")
        text += ["## Time to goal", "", "![time to goal](time_to_goal.png)", ""]
        atomic_write_text(tmp / "report.md", "\n".join(text))
    return [out_path / n for n in names]


def _file(key: str) -> str:
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in key.removeprefix("params."))
