"""``usvplan reproduce imazu``: the 22 Imazu encounters with the DWA, COLREGs critic on and off.

Every case of :data:`usvplan.colregs.imazu.IMAZU_CASES` is simulated twice with the
same scenario (:func:`vessel_scenario`: the targets as ``kind: vessel`` obstacles
with their hulls, own hull 4 m x 1.5 m): ``colregs: false`` (the DWA with discs) and
``colregs: true`` (the DWA plus the COLREGs critic). Each run is judged by the
independent judge (:mod:`usvplan.colregs.judge`). Written to ``out``:

* ``imazu_table.md`` / ``imazu_table.csv`` — per case and mode: outcome, least
  centre distance to a target [m], deepest ship-domain intrusion [m], the judge's
  rule and verdict per target, largest course change [deg, + = starboard], time
  lost against the straight run [s];
* ``imazu_tracks.png`` — 22 panels of tracks (own ship on/off, the targets);
* ``imazu_runs.json`` — the rows plus each run's ``encounters`` (``summary.json``'s).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan.colregs.imazu import (
    IMAZU_CASES,
    ImazuScale,
    imazu_scenario,
    imazu_targets,
    scale_named,
)
from usvplan.colregs.judge import JudgeParams, TargetTrack, Verdict, judge

__all__ = ["judge_case", "judge_run", "markdown_table", "run", "run_case", "vessel_scenario"]

QUICK_CASES = (1, 2, 3, 4)
COLUMNS = (
    "case", "colregs", "outcome", "min_distance_m", "domain_intrusion_m", "compliant",
    "verdicts", "course_change_deg", "time_lost_s",
)  # fmt: skip


def vessel_scenario(case: int, colregs: bool, scale: ImazuScale | None = None) -> dict[str, Any]:
    """Imazu ``case`` as a scenario dict with vessels (``kind: vessel``) and own hull.

    >>> sc = vessel_scenario(1, True)
    >>> sc["colregs"], sc["obstacles"][0]["kind"], sc["obstacles"][0]["length"]
    (True, 'vessel', 10.0)
    """
    sc = scale or ImazuScale()
    out = imazu_scenario(case, sc)
    out["obstacles"] = [
        {**ob, "kind": "vessel", "length": t["length"], "beam": t["beam"]}
        for ob, t in zip(out["obstacles"], imazu_targets(case, sc), strict=True)
    ]
    out["vehicle"] = {**out["vehicle"], "length": sc.own_length, "beam": sc.own_beam}
    out["colregs"] = bool(colregs)
    return out


def judge_run(
    result: Any, targets: list[dict[str, Any]], scale: ImazuScale | None = None
) -> list[Verdict]:
    """Judge a run (a :class:`~usvplan.sim.simulator.SimResult`) among constant-velocity
    ``targets`` (dicts as :func:`~usvplan.colregs.imazu.imazu_targets` gives).

    The targets' tracks are sampled at the trace's times from their constant
    velocities; the judge (:func:`usvplan.colregs.judge.judge`) gets own hull and
    service speed of ``scale`` (its thresholds derived from them).
    """
    sc = scale or ImazuScale()
    tr = result.trace
    t = np.asarray(tr["t"], dtype=float)
    tracks = []
    for target in targets:
        xy = target["start"][None] + t[:, None] * target["velocity"][None]
        tracks.append(TargetTrack(target["name"], t, xy[:, 0], xy[:, 1], target["length"],
                                  target["beam"]))  # fmt: skip
    params = JudgeParams(own_length=sc.own_length, own_beam=sc.own_beam, own_speed=sc.own_speed)
    return judge(t, tr["x"], tr["y"], tr["psi"], tracks, params)


def judge_case(case: int, result: Any, scale: ImazuScale | None = None) -> list[Verdict]:
    """Judge a simulated Imazu run (:func:`judge_run` with the case's targets)."""
    return judge_run(result, imazu_targets(case, scale), scale)


def run_case(
    case: int, colregs: bool, scale: ImazuScale | None = None, **overrides: Any
) -> dict[str, Any]:
    """Simulate and judge one case; the table row plus ``track`` and ``encounters``.

    Scenario keys in ``overrides`` replace the generated ones.
    """
    import usvplan

    sc = scale or ImazuScale()
    result = usvplan.simulate({**vessel_scenario(case, colregs, sc), **overrides})
    verdicts = judge_case(case, result, sc)
    summary = result.summary()
    straight = 2 * sc.tcpa  # the straight run at own speed [s]
    change = max((v.course_change_deg for v in verdicts), key=abs)
    return {
        "case": case,
        "colregs": bool(colregs),
        "outcome": result.outcome,
        "min_distance_m": round(min(v.min_distance for v in verdicts), 1),
        "domain_intrusion_m": round(max(v.domain_intrusion for v in verdicts), 1),
        "compliant": all(v.compliant for v in verdicts),
        "verdicts": "; ".join(
            f"{v.target} {v.rule}: " + ("ok" if v.compliant else ", ".join(v.reasons))
            for v in verdicts
        ),
        "course_change_deg": round(change, 1),
        "time_lost_s": round(summary["time_s"] - straight, 1),
        "encounters": summary["encounters"],
        "track": np.column_stack([result.trace["x"], result.trace["y"]]),
        "targets": result.obstacle_tracks,
    }


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The rows as a Markdown table (one line per case and mode)."""
    head = "| case | COLREGs | outcome | min dist [m] | domain in [m] | judge | verdicts " \
           "| course change [deg] | time lost [s] |"  # fmt: skip
    lines = [head, "|" + "---|" * 9]
    for r in rows:
        lines.append(
            f"| {r['case']} | {'on' if r['colregs'] else 'off'} | {r['outcome']} | "
            f"{r['min_distance_m']:.1f} | {r['domain_intrusion_m']:.1f} | "
            f"{'compliant' if r['compliant'] else 'NOT compliant'} | {r['verdicts']} | "
            f"{r['course_change_deg']:+.1f} | {r['time_lost_s']:.1f} |"
        )
    return "\n".join(lines) + "\n"


def _totals(rows: list[dict[str, Any]]) -> str:
    out = []
    for mode in (False, True):
        sel = [r for r in rows if r["colregs"] is mode]
        out.append(
            f"COLREGs {'on' if mode else 'off'}: {len(sel)} cases, "
            f"{sum(r['outcome'] == 'collision' for r in sel)} collisions, "
            f"{sum(r['outcome'] == 'reached' for r in sel)} reached, "
            f"{sum(r['domain_intrusion_m'] > 0 for r in sel)} with a domain intrusion, "
            f"{sum(r['compliant'] for r in sel)} compliant for every target"
        )
    return "\n".join(out) + "\n"


def run(
    out: Path, *, quick: bool = False, progress: bool = True, scale: str | ImazuScale = "usv"
) -> list[Path]:
    """Run the cases (only 1-4 with ``quick``) at ``scale`` (a name of
    :data:`~usvplan.colregs.imazu.SCALES`); write the table, the figure, the runs."""
    from tqdm import tqdm

    from usvplan.viz.imazu_plots import plot_imazu

    out = Path(out)
    sc = scale_named(scale)
    cases = QUICK_CASES if quick else tuple(IMAZU_CASES)
    rows = []
    with tqdm(total=2 * len(cases), desc="reproduce imazu", disable=not progress) as bar:
        for case in cases:
            for colregs in (False, True):
                rows.append(run_case(case, colregs, sc))
                bar.update()
    md = out / "imazu_table.md"
    atomic_write_text(md, _totals(rows) + "\n" + markdown_table(rows))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    table_csv = out / "imazu_table.csv"
    atomic_write_text(table_csv, buf.getvalue())
    runs = out / "imazu_runs.json"
    plain = [{k: v for k, v in r.items() if k not in ("track", "targets")} for r in rows]
    atomic_write_text(runs, json.dumps(plain, indent=1) + "\n")
    fig = plot_imazu(rows, out / "imazu_tracks.png")
    return [md, table_csv, runs, fig]
