"""Batch jobs (one closed-loop run each), their content hashes, and the run itself.

A :class:`BatchJob` names one run: the scenario (a YAML path or a mapping), the
SHA-256 ``digest`` of its content, the ``params`` (overrides) set on it, a
``seed`` and the stable ``run_id`` that a resumed batch looks it up by.
:func:`run_job` simulates it and returns its row (:data:`BATCH_COLUMNS`); it runs
in the worker (a process of the pool, or a Dask worker), which also stamps the
row with its host, its process and the code version it ran.
"""

from __future__ import annotations

import dataclasses
import datetime
import functools
import hashlib
import json
import os
import socket
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from usvplan.colregs.log import COLREGS_COLUMNS, verdict_columns
from usvplan.errors import ScenarioError

__all__ = [
    "BATCH_COLUMNS",
    "OUTCOMES",
    "BatchJob",
    "error_row",
    "job_from_mapping",
    "job_from_path",
    "run_job",
    "run_jobs",
]

BATCH_COLUMNS: tuple[str, ...] = (
    "run_id",
    "scenario",
    "source",
    "hash",
    "params",
    "seed",
    "code_version",
    "package_version",
    "git_commit",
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
    "elapsed_s",
    "started_utc",
    "host",
    "worker",
    *COLREGS_COLUMNS,  # the judge's verdicts (usvplan.colregs.log.verdict_columns)
)
"""Columns of a batch row. ``run_id`` (the stable id a resume looks a run up by:
the resolved path of a scenario file, the name of a mapping, or a sweep's id),
``scenario`` (the path as given, or the name), ``source`` (the resolved file, empty
for a mapping), ``hash`` (SHA-256 of the scenario's content, with the map file it
names), ``params`` (JSON of the overrides set on it; ``{}`` for none), ``seed`` (the
sensing-noise seed set on the run, empty for the scenario's own), ``code_version``
(:func:`usvplan.sim.batch.version.code_version`), ``package_version``,
``git_commit``; ``outcome`` (the final event: reached, collision, gave_up, no_path,
timeout, or ``error`` when the run raised or its worker died); ``time_to_goal_s``
[s] (empty unless reached) and ``time_s`` (simulated time [s]); ``path_length_m``
(driven [m]); least gaps between the hull and the map / a moving disc [m] (empty
without discs); ``replans``; ``events`` (``kind@t`` joined by ``;``); ``detail``
(the final event's, or the error); ``difficulty`` and ``meta`` (JSON) from the
scenario's ``meta:``; ``wall_time_s`` (the simulator's own [s]), ``elapsed_s``
(the whole job in the worker, loading included [s]), ``started_utc`` (ISO 8601),
``host`` and ``worker`` (the process id); the COLREGs judge's verdicts
(:data:`usvplan.colregs.log.COLREGS_COLUMNS`: compliant, ``ok``/``violated`` per rule,
encounter and warning counts; empty without vessels)."""

OUTCOMES = ("reached", "collision", "timeout", "no_path", "gave_up", "error")
"""Every outcome of a row, in the order of the summary tables."""


@dataclasses.dataclass(frozen=True)
class BatchJob:
    """One run of a batch.

    ``key`` names it in the rows (a path as given, or a name); ``digest`` is the
    SHA-256 of the scenario's content; ``scenario`` a YAML path or a scenario
    mapping (``base_dir``: the folder its relative map paths start from);
    ``meta`` its ``meta:`` mapping; ``run_id`` the stable id (default ``key``);
    ``source`` the resolved file (``""`` for a mapping); ``params`` the overrides
    applied to it (recorded, and part of the resume key); ``seed`` the sensing-noise
    seed (``None``: the scenario's own).
    """

    key: str
    digest: str
    scenario: Any
    meta: Mapping[str, Any]
    run_id: str = ""
    source: str = ""
    params: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    seed: int | None = None
    base_dir: str | None = None

    def __post_init__(self) -> None:
        if not self.run_id:
            object.__setattr__(self, "run_id", self.key)

    @property
    def params_json(self) -> str:
        """The overrides as canonical JSON (sorted keys): part of the resume key."""
        return json.dumps(_canonical(dict(self.params)), sort_keys=True, default=repr)


def _meta_of(data: Mapping[str, Any], where: str) -> dict[str, Any]:
    meta = data.get("meta") or {}
    if not isinstance(meta, Mapping):
        raise ScenarioError(f"{where}: meta: expected a mapping, got {meta!r}")
    return dict(meta)


def file_digest(path: Path, data: Mapping[str, Any]) -> str:
    """SHA-256 of a scenario file's bytes and, when ``map`` names a file, of its bytes."""
    digest = hashlib.sha256(path.read_bytes())
    spec = data.get("map")
    map_file = spec.get("file") if isinstance(spec, Mapping) else spec
    if isinstance(map_file, str) and (path.parent / map_file).is_file():
        digest.update((path.parent / map_file).read_bytes())
    return digest.hexdigest()


def job_from_path(path: str | os.PathLike[str], data: Mapping[str, Any] | None = None) -> BatchJob:
    """A job for a scenario YAML file, validated now (a bad file fails before any run).

    The digest covers the YAML bytes and, when ``map`` names a file, that file's
    bytes; the ``run_id`` is the resolved path, so the same file given from another
    folder (or through a symlink) is the same run. ``data`` is the file's parsed
    content when the caller has read it already.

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
    resolved = str(p.resolve())
    return BatchJob(str(p), file_digest(p, data), str(p), meta, resolved, resolved)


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


def mapping_digest(scenario: Mapping[str, Any]) -> str:
    """SHA-256 of a scenario mapping's canonical JSON (a GridMap by its cells)."""
    text = json.dumps(_canonical(scenario), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def job_from_mapping(key: str, scenario: Mapping[str, Any]) -> BatchJob:
    """A job for a scenario given as a mapping (validated when it runs)."""
    if not isinstance(scenario, Mapping):
        raise ScenarioError(f"{key}: a scenario must be a mapping of keys")
    return BatchJob(key, mapping_digest(scenario), scenario, _meta_of(scenario, key))


def _stamp(job: BatchJob) -> dict[str, Any]:
    """A row with the job's identity and the worker's code version, host and process."""
    from usvplan.sim.batch.version import git_commit, package_version

    meta = dict(job.meta)
    row: dict[str, Any] = dict.fromkeys(BATCH_COLUMNS)
    row.update(
        run_id=job.run_id,
        scenario=job.key,
        source=job.source,
        hash=job.digest,
        params=job.params_json,
        seed=job.seed,
        code_version=worker_code_version(),
        package_version=package_version(),
        git_commit=git_commit(),
        replans=0,
        events="",
        detail="",
        difficulty=None if meta.get("difficulty") is None else str(meta["difficulty"]),
        meta=json.dumps(meta, sort_keys=True, default=repr),
        host=socket.gethostname(),
        worker=str(os.getpid()),
        started_utc=datetime.datetime.now(datetime.UTC).isoformat(timespec="milliseconds"),
    )
    return row


@functools.cache
def worker_code_version() -> str:
    """This process's code version, computed once (the source digest reads every module)."""
    from usvplan.sim.batch.version import code_version

    return code_version()


def error_row(job: BatchJob, error: BaseException) -> dict[str, Any]:
    """The row of a job whose run raised, or whose worker died (``outcome: error``)."""
    row = _stamp(job)
    row.update(outcome="error", detail=f"{type(error).__name__}: {error}")
    return row


def run_job(job: BatchJob) -> dict[str, Any]:
    """Simulate one job; a run that raises gives an ``error`` row (the batch goes on)."""
    from usvplan.sim.api import simulate
    from usvplan.sim.scenario import Scenario

    t0 = time.perf_counter()
    row = _stamp(job)
    try:
        scenario = job.scenario
        if isinstance(scenario, Mapping) and job.base_dir is not None:
            scenario = Scenario.from_dict(scenario, base_dir=job.base_dir, source=job.source)
        res = simulate(scenario, seed=job.seed)
    except Exception as exc:
        row.update(outcome="error", detail=f"{type(exc).__name__}: {exc}")
        row["elapsed_s"] = time.perf_counter() - t0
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
        elapsed_s=time.perf_counter() - t0,
    )
    row.update(verdict_columns({"judge": s["colregs"], **s}))
    return row


def light(job: BatchJob) -> BatchJob:
    """The job without a GridMap's cached fields (less to pickle to a worker)."""
    from usvplan.maps.grid import GridMap

    sc = job.scenario
    if isinstance(sc, Mapping) and isinstance(sc.get("map"), GridMap):
        g = sc["map"]
        sc = {**sc, "map": GridMap(g.occupancy, g.resolution, g.origin)}
    return dataclasses.replace(job, scenario=sc)


def run_jobs(jobs: list[BatchJob]) -> list[dict[str, Any]]:
    """:func:`run_job` of each job, in order: one Dask task of several short runs."""
    return [run_job(job) for job in jobs]
