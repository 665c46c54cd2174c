"""Random encounters with the real DWA, COLREGs critic on and off, judged by type.

Writes the worlds of ``usvplan worlds encounters --count N --seed S`` twice (``--colregs``
and not: the same encounters, only the critic differs), simulates every one with
``usvplan.simulate`` (``--jobs`` processes), judges each run with the independent judge
(:func:`usvplan.colregs.judge.judge` through :func:`usvplan.experiments.imazu.judge_run`)
and prints per encounter type (crossings by own role): runs, collisions, domain
intrusions, goal reached, stalls (gave up or timed out), close quarters (the least
distance under the judge's passing distance for the rule, or under the scale's
``safe_dcpa / 2`` for a small own ship), median time lost against the straight run,
compliant. ``--scale`` (usv, coastal, ship) picks the ships' sizes and speeds.
``--out`` keeps the worlds and ``runs.csv``; run again with the same ``--out``,
``--count``, ``--seed`` and ``--scale`` it resumes (runs only the worlds not in
``runs.csv`` yet).

    python benchmarks/colregs_encounters.py --count 167 --seed 0 --jobs 2 --out enc
    python benchmarks/colregs_encounters.py --scale ship --count 20 --out enc_ship
"""

from __future__ import annotations

import argparse
import collections
import csv
import multiprocessing
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

import usvplan
from usvplan.colregs.encounters import write_vessel_worlds
from usvplan.colregs.imazu import SCALES
from usvplan.colregs.scaling import thresholds
from usvplan.experiments.imazu import judge_run


def run_world(job: tuple[str, str]) -> dict:
    """Simulate and judge one world file at a scale; one row of ``runs.csv``."""
    path, scale = job
    sc = SCALES[scale]
    scenario = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    targets = [
        {"name": ob["name"], "start": np.array(ob["start"], float),
         "velocity": np.array(ob["velocity"], float), "length": ob["length"],
         "beam": ob["beam"]}
        for ob in scenario["obstacles"]
    ]  # fmt: skip
    result = usvplan.simulate(path)
    verdict = judge_run(result, targets, sc)[0]
    th = thresholds(sc.own_length, sc.own_speed, [targets[0]["length"]],
                    [float(np.hypot(*targets[0]["velocity"]))])  # fmt: skip
    giving = verdict.rule in ("head-on", "crossing-give-way", "overtaking")
    near = (th.pass_give if giving else th.pass_stand) or 0.5 * float(th.safe_dcpa[0])
    return {
        "world": Path(path).stem,
        "colregs": bool(scenario["colregs"]),
        "outcome": result.outcome,
        "judge_rule": verdict.rule,
        "min_distance_m": round(verdict.min_distance, 2),
        "domain_intrusion_m": round(verdict.domain_intrusion, 2),
        "close_quarters": verdict.min_distance < near,
        "time_lost_s": round(float(result.trace["t"][-1]) - 2 * sc.tcpa, 1),
        "compliant": verdict.compliant,
        "reasons": "; ".join(verdict.reasons),
    }


def table(rows: list[dict]) -> str:
    """Markdown table per (type, own role) and COLREGs on/off."""
    groups: dict[tuple, collections.Counter] = collections.defaultdict(collections.Counter)
    lost: dict[tuple, list] = collections.defaultdict(list)
    for r in rows:
        for key in ((r["kind"], r["colregs"]), ("all", r["colregs"])):
            g = groups[key]
            g["runs"] += 1
            g["collisions"] += r["outcome"] == "collision"
            g["reached"] += r["outcome"] == "reached"
            g["intrusions"] += r["domain_intrusion_m"] > 0
            g["stalls"] += r["outcome"] in ("gave_up", "timeout")
            g["close"] += bool(r.get("close_quarters", False))
            g["compliant"] += bool(r["compliant"])
            if r["outcome"] == "reached":
                lost[key].append(float(r.get("time_lost_s", "nan")))
    lines = ["| type | COLREGs | runs | collisions | domain intrusions | close quarters | reached "
             "| stalls | time lost (median, reached) [s] | compliant |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
    for (kind, on), g in sorted(groups.items(), key=lambda kv: (kv[0][0] == "all", kv[0])):
        median = float(np.median(lost[kind, on])) if lost[kind, on] else float("nan")
        lines.append(f"| {kind} | {'on' if on else 'off'} | {g['runs']} | {g['collisions']} "
                     f"| {g['intrusions']} | {g['close']} | {g['reached']} | {g['stalls']} "
                     f"| {median:.0f} | {g['compliant']} "
                     f"({100 * g['compliant'] / g['runs']:.1f} %) |")  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=20, help="worlds per encounter type")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None, help="keep worlds and runs.csv here")
    ap.add_argument("--table", type=Path, default=None, help="only print the table of a runs.csv")
    ap.add_argument("--scale", choices=tuple(SCALES), default="usv", help="ships' sizes, speeds")
    args = ap.parse_args()
    if args.table is not None:
        rows = read_rows(args.table)
        print(table(rows))
        print(f"\n{len(rows)} runs (worlds run both ways) in {args.table}")
        return
    out = args.out or Path(tempfile.mkdtemp(prefix="colregs_enc_"))
    kinds = {}
    paths = []
    for on in (False, True):
        sub = out / ("colregs_on" if on else "colregs_off")
        paths += [str(p) for p in write_vessel_worlds(args.count, args.seed, sub, colregs=on,
                                                      scale=args.scale)]  # fmt: skip
        with (sub / "encounters.csv").open(encoding="utf-8") as fh:
            for r in csv.DictReader(fh):
                kinds[Path(r["file"]).stem] = (
                    "crossing " + r["role"].replace("_", "-") if r["kind"] == "crossing"
                    else r["kind"]
                )  # fmt: skip
    # world i of every type, on and off side by side: a run cut short still compares
    paths.sort(key=lambda p: (Path(p).stem.rsplit("_", 1)[-1], Path(p).stem, p))
    # Resumable: the rows of an earlier (interrupted) run in --out are kept and their
    # worlds not run again (the worlds are the same for the same --count and --seed).
    runs_csv = out / "runs.csv"
    rows = read_rows(runs_csv, both_ways=False) if runs_csv.exists() else []
    done = {(r["world"], r["colregs"]) for r in rows}
    todo = [p for p in paths if (Path(p).stem, "colregs_on" in Path(p).parent.name) not in done]
    print(f"{len(rows)} runs kept from {runs_csv}, {len(todo)} to run", flush=True)
    start = time.perf_counter()
    with (
        multiprocessing.Pool(args.jobs) as pool,
        runs_csv.open("a", newline="", encoding="utf-8") as fh,
    ):
        writer = None
        for row in pool.imap(run_world, [(p, args.scale) for p in todo], chunksize=1):
            row["kind"] = kinds[row["world"]]
            if writer is None:
                writer = csv.DictWriter(fh, fieldnames=list(row))
                if not rows:
                    writer.writeheader()
            writer.writerow(row)
            fh.flush()  # the rows so far survive an interrupted run (--table reads them)
            rows.append(row)
    wall = time.perf_counter() - start
    print(table(rows))
    print(f"\n{len(rows)} runs, {wall:.0f} s wall, {args.jobs} jobs: {out / 'runs.csv'}")


def read_rows(path: Path, both_ways: bool = True) -> list[dict]:
    """The rows of a ``runs.csv`` (with ``both_ways``: only worlds run both ways)."""
    with path.open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        r["colregs"] = r["colregs"] == "True"
        r["compliant"] = r["compliant"] == "True"
        r["domain_intrusion_m"] = float(r["domain_intrusion_m"])
        r["close_quarters"] = r.get("close_quarters") == "True"
    both = collections.Counter(r["world"] for r in rows)
    return [r for r in rows if both[r["world"]] == 2 or not both_ways]


if __name__ == "__main__":
    main()
