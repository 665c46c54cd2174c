"""Outcome rates of batch rows, overall and by difficulty, and a text table of them.

Examples
--------
>>> s = summarize([{"outcome": "reached", "difficulty": "easy", "time_to_goal_s": 12.0},
...                {"outcome": "timeout", "difficulty": "easy", "time_to_goal_s": None}])
>>> s["rates"]["reached"], s["by_difficulty"]["easy"]["mean_time_to_goal_s"]
(0.5, 12.0)
"""

from __future__ import annotations

import collections
import math
from collections.abc import Iterable, Mapping
from typing import Any

from usvplan.sim.batch.jobs import OUTCOMES

__all__ = ["format_summary", "summarize"]


def summarize(rows: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """Outcome counts and rates, overall and by difficulty (``None`` = not graded).

    ``mean_time_to_goal_s`` is over the reached runs (``None`` if none).
    """

    def block(group: list[Mapping[str, Any]]) -> dict[str, Any]:
        counts = collections.Counter(r["outcome"] for r in group)
        n = len(group)
        times = [float(r["time_to_goal_s"]) for r in group if r["outcome"] == "reached"]
        return {
            "runs": n,
            "counts": {k: counts.get(k, 0) for k in OUTCOMES},
            "rates": {k: (counts.get(k, 0) / n if n else math.nan) for k in OUTCOMES},
            "mean_time_to_goal_s": sum(times) / len(times) if times else None,
        }

    rows = list(rows)
    groups: dict[str, list[Mapping[str, Any]]] = collections.defaultdict(list)
    for r in rows:
        groups[str(r.get("difficulty") or "-")].append(r)
    out = block(rows)
    out["by_difficulty"] = {k: block(v) for k, v in sorted(groups.items())}
    return out


def format_summary(summary: Mapping[str, Any]) -> str:
    """A small text table: runs and rates of success/collision/timeout/no_path."""
    head = f"{'difficulty':12s} {'runs':>5s} {'success':>8s} {'collision':>9s} "
    head += f"{'timeout':>8s} {'no_path':>8s} {'mean t_goal':>11s}"
    lines = [head]

    def line(name: str, b: Mapping[str, Any]) -> str:
        r = b["rates"]
        t = b["mean_time_to_goal_s"]
        return (
            f"{name:12s} {b['runs']:5d} {r['reached']:8.3f} {r['collision']:9.3f} "
            f"{r['timeout']:8.3f} {r['no_path']:8.3f} {'-' if t is None else f'{t:.1f} s':>11s}"
        )

    for name, b in summary["by_difficulty"].items():
        lines.append(line(name, b))
    lines.append(line("all", summary))
    return "\n".join(lines)
