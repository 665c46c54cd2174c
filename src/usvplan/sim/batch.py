"""Batch runs: many scenarios through :func:`usvplan.simulate`, in parallel, resumable.

:func:`run_jobs` runs a list of :class:`BatchJob` (built from scenario files with
:func:`job_from_path` or from scenario dicts with :func:`job_from_mapping`) in
``jobs`` worker processes (``spawn`` start method: safe with numba and threads), and
returns one row per job (columns :data:`BATCH_COLUMNS`) in the order of the jobs.
With ``out``, each row is appended to that CSV file as soon as its run ends (one
``write`` of the whole line, flushed and synced), so an interrupted batch keeps
every finished run; run again, the jobs whose ``(scenario, hash)`` already have a
row are not run again (their rows are read back), and a torn last line is dropped.
:func:`summarize` gives the outcome rates, overall and by ``difficulty``.

The ``difficulty`` column is the ``difficulty`` entry of the scenario's ``meta:``
mapping (written by :mod:`usvplan.worlds`); the whole mapping is kept as JSON in the
``meta`` column.

Examples
--------
>>> job = job_from_mapping("open", {
...     "map": {"rows": ["......", "......", "......"]}, "planner": "astar",
...     "start": [0.5, 1.5, 0], "goal": [5.5, 1.5], "vehicle": {"v_max": 0.5},
...     "time_limit": 60, "control_dt": 0.2, "meta": {"difficulty": "easy"}})
>>> (row,) = run_jobs([job])
>>> row["outcome"], row["difficulty"], row["replans"]
('reached', 'easy', 0)
>>> summarize([row])["rates"]["reached"]
1.0
"""

from __future__ import annotations

import collections
import concurrent.futures
import csv
import dataclasses
import hashlib
import io
import json
import math
import multiprocessing
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from usvplan.colregs.log import COLREGS_COLUMNS, verdict_columns
from usvplan.errors import ParameterError, ScenarioError

__all__ = [
    "BATCH_COLUMNS",
    "MAX_JOBS",
    "MAX_SCENARIOS",
    "BatchJob",
    "format_summary",
    "job_from_mapping",
    "job_from_path",
    "run_jobs",
    "summarize",
]

BATCH_COLUMNS: tuple[str, ...] = (
    "scenario",
    "hash",
    "outcome",
    "time_to_goal_s",
    "time_s",
    "path_length_m",
    "min_clearance_map_m",
    "min_clearance_moving_m",
    "replans",
    "events",
    "detail",
    "difficulty",
    "meta",
    "wall_time_s",
    *COLREGS_COLUMNS,  # the judge's verdicts (usvplan.colregs.log.verdict_columns)
)
"""Columns of a batch row: the scenario (path or name) and a SHA-256 of its content;
``outcome`` (the final event: reached, collision, gave_up, no_path, timeout, or
``error`` when the run raised); ``time_to_goal_s`` [s] (empty unless reached) and
``time_s`` (simulated time [s]); ``path_length_m`` (driven [m]); least gaps between
the hull and the map / a moving disc [m] (empty without discs); ``replans``;
``events`` (``kind@t`` joined by ``;``); ``detail`` (the final event's);
``difficulty`` and ``meta`` (JSON) from the scenario's ``meta:``; ``wall_time_s``;
the COLREGs judge's verdicts (:data:`usvplan.colregs.log.COLREGS_COLUMNS`: compliant,
``ok``/``violated`` per rule, encounter and warning counts; empty without vessels)."""

MAX_JOBS = 64
"""Most worker processes of one batch."""
MAX_SCENARIOS = 100_000
"""Most scenarios of one batch."""

OUTCOMES = ("reached", "collision", "timeout", "no_path", "gave_up", "error")
_FLOATS = ("time_to_goal_s", "time_s", "path_length_m", "min_clearance_map_m")
_FLOATS += ("min_clearance_moving_m", "wall_time_s")


@dataclasses.dataclass(frozen=True)
class BatchJob:
    """One run of a batch: ``scenario`` (a YAML path or a scenario mapping) named by
    ``key``, with the SHA-256 ``digest`` of its content and its ``meta`` mapping."""

    key: str
    digest: str
    scenario: Any
    meta: Mapping[str, Any]


def _meta_of(data: Mapping[str, Any], where: str) -> dict[str, Any]:
    meta = data.get("meta") or {}
    if not isinstance(meta, Mapping):
        raise ScenarioError(f"{where}: meta: expected a mapping, got {meta!r}")
    return dict(meta)


def job_from_path(path: str | os.PathLike[str], data: Mapping[str, Any] | None = None) -> BatchJob:
    """A job for a scenario YAML file, validated now (a bad file fails before any run).

    The digest covers the YAML bytes and, when ``map`` names a file, that file's bytes.
    ``data`` is the file's parsed content when the caller has read it already.

    Raises
    ------
    ScenarioError, ParameterError, OSError
        The scenario is invalid (the message names the file and the key) or unreadable.
    """
    from usvplan._yaml import read_yaml_file
    from usvplan.sim.scenario import Scenario

    p = Path(path)
    data = read_yaml_file(p) if data is None else data
    if not isinstance(data, Mapping):
        raise ScenarioError(f"{p}: a scenario must be a mapping of keys")
    try:
        Scenario.from_dict(data, base_dir=p.parent, source=str(p))
        meta = _meta_of(data, str(p))
    except ScenarioError as exc:
        raise ScenarioError(f"{p}: {exc}") from None
    digest = hashlib.sha256(p.read_bytes())
    spec = data.get("map")
    map_file = spec.get("file") if isinstance(spec, Mapping) else spec
    if isinstance(map_file, str) and (p.parent / map_file).is_file():
        digest.update((p.parent / map_file).read_bytes())
    return BatchJob(str(p), digest.hexdigest(), str(p), meta)


def _canonical(value: Any) -> Any:
    """JSON-ready form of a scenario mapping for hashing (a GridMap by its content)."""
    from usvplan.maps.grid import GridMap

    if isinstance(value, GridMap):
        occ = hashlib.sha256(value.occupancy.tobytes()).hexdigest()
        return {"grid": occ, "shape": value.shape, "res": value.resolution, "o": value.origin}
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if hasattr(value, "tolist"):
        return value.tolist()
    return value


def job_from_mapping(key: str, scenario: Mapping[str, Any]) -> BatchJob:
    """A job for a scenario given as a mapping (validated when it runs)."""
    if not isinstance(scenario, Mapping):
        raise ScenarioError(f"{key}: a scenario must be a mapping of keys")
    text = json.dumps(_canonical(scenario), sort_keys=True, default=repr)
    return BatchJob(
        key, hashlib.sha256(text.encode()).hexdigest(), scenario, _meta_of(scenario, key)
    )


def _run_job(job: BatchJob) -> dict[str, Any]:
    """Simulate one job; a run that raises gives an ``error`` row (the batch goes on)."""
    from usvplan.sim.api import simulate

    meta = dict(job.meta)
    row: dict[str, Any] = dict.fromkeys(BATCH_COLUMNS)
    row.update(scenario=job.key, hash=job.digest, replans=0, events="", detail="")
    row.update(difficulty=meta.get("difficulty"), meta=json.dumps(meta, sort_keys=True))
    try:
        res = simulate(job.scenario)
    except Exception as exc:
        row.update(outcome="error", detail=f"{type(exc).__name__}: {exc}")
        return row
    s = res.summary()
    reached = [e.t for e in res.events if e.kind == "reached"]
    row.update(
        outcome=res.outcome,
        time_to_goal_s=reached[0] if reached else None,
        time_s=s["time_s"],
        path_length_m=s["driven_length_m"],
        min_clearance_map_m=s["min_dist_static_m"],
        min_clearance_moving_m=s["min_dist_moving_m"],
        replans=s["replans"],
        events=";".join(f"{e.kind}@{e.t:.2f}" for e in res.events),
        detail=res.events[-1].detail if res.events else "",
        wall_time_s=s["wall_time_s"],
    )
    row.update(verdict_columns({"judge": s["colregs"], **s}))
    return row


def _csv_line(row: Mapping[str, Any]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=BATCH_COLUMNS, lineterminator="\n")
    writer.writerow({k: ("" if row.get(k) is None else row[k]) for k in BATCH_COLUMNS})
    return buf.getvalue()


def _parse_row(raw: Mapping[str, str]) -> dict[str, Any]:
    row: dict[str, Any] = {k: (raw.get(k) or None) for k in BATCH_COLUMNS}
    for key in _FLOATS:
        row[key] = None if row[key] is None else float(row[key])
    row["replans"] = int(row["replans"] or 0)
    row["events"] = row["events"] or ""
    row["detail"] = row["detail"] or ""
    return row


def _read_done(out: Path) -> dict[tuple[str, str], dict[str, Any]]:
    """Rows already in ``out`` by ``(scenario, hash)``; drops a torn last line."""
    if not out.exists():
        return {}
    text = out.read_text(encoding="utf-8")
    if text and not text.endswith("\n"):  # interrupted mid-write: keep whole lines only
        text = text[: text.rfind("\n") + 1]
        with open(out, "r+", encoding="utf-8") as handle:
            handle.truncate(len(text.encode("utf-8")))
    reader = csv.DictReader(io.StringIO(text))
    if text and tuple(reader.fieldnames or ()) != BATCH_COLUMNS:
        raise ParameterError(
            f"--out: {out} is not a usvplan batch file (its columns differ from "
            f"{','.join(BATCH_COLUMNS)}); give another file"
        )
    done = {}
    for raw in reader:
        if raw.get("outcome") and raw["outcome"] != "error":  # errors are run again
            done[(raw["scenario"], raw["hash"])] = _parse_row(raw)
    return done


class _Appender:
    """Appends whole CSV lines to ``out`` (header first if new), each flushed and synced."""

    def __init__(self, out: Path) -> None:
        out.parent.mkdir(parents=True, exist_ok=True)
        new = not out.exists() or out.stat().st_size == 0
        self.handle = open(out, "a", encoding="utf-8", newline="")
        if new:
            self.write(",".join(BATCH_COLUMNS) + "\n")

    def write(self, line: str) -> None:
        self.handle.write(line)
        self.handle.flush()
        os.fsync(self.handle.fileno())

    def close(self) -> None:
        self.handle.close()


def _light(job: BatchJob) -> BatchJob:
    """The job without a GridMap's cached fields (less to pickle to a worker)."""
    from usvplan.maps.grid import GridMap

    sc = job.scenario
    if isinstance(sc, Mapping) and isinstance(sc.get("map"), GridMap):
        g = sc["map"]
        sc = {**sc, "map": GridMap(g.occupancy, g.resolution, g.origin)}
    return dataclasses.replace(job, scenario=sc)


def _check_jobs(jobs: Sequence[BatchJob], workers: int) -> None:
    if not isinstance(workers, int) or not 1 <= workers <= MAX_JOBS:
        raise ParameterError(f"--jobs: must be an integer in [1, {MAX_JOBS}], got {workers!r}")
    if len(jobs) > MAX_SCENARIOS:
        raise ParameterError(f"scenarios: at most {MAX_SCENARIOS} per batch, got {len(jobs)}")
    keys = collections.Counter((j.key, j.digest) for j in jobs)
    twice = [k for k, n in keys.items() if n > 1]
    if twice:
        raise ParameterError(f"scenarios: {twice[0][0]} is given twice")


def run_jobs(
    jobs: Sequence[BatchJob],
    workers: int = 1,
    out: str | os.PathLike[str] | None = None,
    progress: bool = False,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple[Any, ...] = (),
) -> list[dict[str, Any]]:
    """Run ``jobs`` in ``workers`` processes; one row per job, in the jobs' order.

    Parameters
    ----------
    jobs : sequence of BatchJob
        At most :data:`MAX_SCENARIOS`, no ``(key, digest)`` twice.
    workers : int
        Worker processes (1 = run here, no pool), at most :data:`MAX_JOBS`.
    out : path, optional
        CSV file the rows are appended to as runs end; its rows for the same
        ``(scenario, hash)`` are reused instead of running again (resume).
    progress : bool
        A tqdm progress bar on stderr.
    initializer, initargs : callable, tuple, optional
        ``initializer(*initargs)`` runs once in every worker before its first job
        (here, with ``workers == 1``): e.g. registering a plug-in component, since
        ``spawn`` workers start from a fresh interpreter. Both must pickle.

    Raises
    ------
    ParameterError
        Bad ``workers``, too many or repeated jobs, or ``out`` is another kind of CSV.
    """
    from tqdm import tqdm

    _check_jobs(jobs, workers)
    out_path = Path(out) if out is not None else None
    done = _read_done(out_path) if out_path is not None else {}
    rows: list[dict[str, Any] | None] = [done.get((j.key, j.digest)) for j in jobs]
    todo = [i for i, r in enumerate(rows) if r is None]
    appender = _Appender(out_path) if out_path is not None else None
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc="batch", unit="run",
               disable=not progress)  # fmt: skip

    def finish(i: int, row: dict[str, Any]) -> None:
        rows[i] = row
        if appender is not None:
            appender.write(_csv_line(row))
        bar.update(1)

    try:
        if workers == 1 or len(todo) <= 1:
            if initializer is not None and todo:
                initializer(*initargs)
            for i in todo:
                finish(i, _run_job(jobs[i]))
        else:
            _run_pool(jobs, todo, workers, finish, (initializer, initargs))
    finally:
        bar.close()
        if appender is not None:
            appender.close()
    return [r for r in rows if r is not None]


def _run_pool(
    jobs: Sequence[BatchJob], todo: list[int], workers: int, finish: Any, init: tuple = (None, ())
) -> None:
    """Keep at most ``2 * workers`` jobs in flight (memory stays bounded)."""
    context = multiprocessing.get_context("spawn")
    pending: dict[concurrent.futures.Future, int] = {}
    queue = iter(todo)
    with concurrent.futures.ProcessPoolExecutor(
        workers, mp_context=context, initializer=init[0], initargs=init[1]
    ) as pool:
        try:
            for i in queue:
                pending[pool.submit(_run_job, _light(jobs[i]))] = i
                if len(pending) >= 2 * workers:
                    break
            while pending:
                ready, _ = concurrent.futures.wait(
                    pending, return_when=concurrent.futures.FIRST_COMPLETED
                )
                for fut in ready:
                    finish(pending.pop(fut), fut.result())
                    nxt = next(queue, None)
                    if nxt is not None:
                        pending[pool.submit(_run_job, _light(jobs[nxt]))] = nxt
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise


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
