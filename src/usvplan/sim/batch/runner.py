"""Run a batch: resume from the results, pick an engine, store rows, stop cleanly.

:func:`run` looks every job up in the results (``out``: a Parquet dataset folder
or a ``.csv`` file) by ``(run_id, hash, params, code_version)``; the jobs found are
not run again (``rerun=True`` runs them all), the others run on the chosen engine
and each row is stored as it comes. On Ctrl-C the engine is stopped, the rows
finished so far are written and :class:`BatchInterrupted` (a
:class:`KeyboardInterrupt`) says how many are saved.
"""

from __future__ import annotations

import collections
import gc
import os
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

from usvplan.errors import ParameterError
from usvplan.sim.batch import dask_engine, engines
from usvplan.sim.batch.jobs import BatchJob
from usvplan.sim.batch.store import open_store, resume_key, write_csv

__all__ = ["ENGINES", "MAX_JOBS", "MAX_SCENARIOS", "BatchInterrupted", "Resume", "run", "run_jobs"]

MAX_JOBS = 64
"""Most worker processes of one batch on this machine (``processes`` or a LocalCluster)."""
MAX_SCENARIOS = 100_000
"""Most runs of one batch."""
ENGINES = ("processes", "dask")
"""The engines: ``processes`` (a local pool, the light default) and ``dask``."""


class BatchInterrupted(KeyboardInterrupt):
    """A batch stopped by Ctrl-C after saving its finished rows.

    ``saved``: rows of this batch's jobs now in the results (from before and new);
    ``total``: the batch's jobs; ``out``: the results path (or ``None``).
    """

    def __init__(self, saved: int, total: int, out: Path | None) -> None:
        super().__init__(f"interrupted: {saved} of {total} runs saved")
        self.saved, self.total, self.out = saved, total, out


class Resume(collections.namedtuple("Resume", "done total stale")):
    """What a batch found in its results before it started: ``done`` of ``total`` runs
    finished by this code with these parameters, ``stale`` runs that have rows only
    from another code version (run again)."""


def _check_jobs(jobs: Sequence[BatchJob], workers: int) -> None:
    if not isinstance(workers, int) or not 1 <= workers <= MAX_JOBS:
        raise ParameterError(f"--jobs: must be an integer in [1, {MAX_JOBS}], got {workers!r}")
    if len(jobs) > MAX_SCENARIOS:
        raise ParameterError(f"scenarios: at most {MAX_SCENARIOS} per batch, got {len(jobs)}")
    keys = collections.Counter((j.run_id, j.digest, j.params_json, j.seed) for j in jobs)
    twice = [k for k, n in keys.items() if n > 1]
    if twice:
        raise ParameterError(f"scenarios: {twice[0][0]} is given twice")


def _lookup(
    jobs: Sequence[BatchJob], done: dict[tuple, dict[str, Any]], version: str
) -> tuple[list[dict[str, Any] | None], int]:
    """Each job's finished row (or ``None``) and how many have rows of other code only."""
    rows: list[dict[str, Any] | None] = []
    older = {k[:3] for k in done if k[3] != version}
    stale = 0
    for job in jobs:
        key = resume_key(
            {"run_id": job.run_id, "hash": job.digest, "params": job.params_json,
             "code_version": version}
        )  # fmt: skip
        row = done.get(key)
        if row is not None and job.seed is not None and row.get("seed") != job.seed:
            row = None
        rows.append(row)
        stale += row is None and key[:3] in older
    return rows, stale


def run(
    jobs: Sequence[BatchJob],
    workers: int = 1,
    out: str | os.PathLike[str] | None = None,
    *,
    engine: str = "processes",
    client: Any = None,
    scheduler: str | None = None,
    rerun: bool = False,
    progress: bool = False,
    csv: str | os.PathLike[str] | None = None,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple[Any, ...] = (),
    retries: int = 2,
    memory_limit: str | float = "auto",
    chunk_rows: int = 64,
    on_start: Callable[[Resume], None] | None = None,
) -> list[dict[str, Any]]:
    """Run ``jobs``; one row per job (:data:`~usvplan.sim.batch.BATCH_COLUMNS`), in order.

    Parameters
    ----------
    jobs : sequence of BatchJob
        At most :data:`MAX_SCENARIOS`, none twice.
    workers : int
        Worker processes of the pool or of a new LocalCluster (1 with ``processes``:
        run here), at most :data:`MAX_JOBS`.
    out : path, optional
        The results: a folder (a Parquet dataset, one part file per ``chunk_rows``
        rows) or a ``.csv`` file (a line per row). Its rows for the same run id,
        scenario hash, parameters and code version are reused instead of running
        again (resume), unless ``rerun``.
    engine : {"processes", "dask"}
        A local ``spawn`` process pool, or Dask: ``client``, else a client on
        ``scheduler`` (``tcp://HOST:PORT`` or a scheduler file), else a new
        LocalCluster (``workers`` processes, ``memory_limit`` each, a job whose
        worker died run again ``retries`` times).
    progress : bool
        A tqdm bar (rate, ETA) on stderr; off when stderr is not a terminal.
    csv : path, optional
        Also write this batch's rows as CSV (atomically) when it ends.
    initializer, initargs : callable, tuple, optional
        ``initializer(*initargs)`` once in every worker before its first job (here,
        with one process): e.g. registering a plug-in component. Both must pickle.
    on_start : callable, optional
        Called with a :class:`Resume` before the first run.

    Raises
    ------
    ParameterError
        Bad ``workers`` or ``engine``, too many or repeated jobs, or ``out`` holds
        something else.
    BatchInterrupted
        Ctrl-C: the finished rows are saved first.
    """
    from tqdm import tqdm

    from usvplan.sim.batch.version import code_version

    _check_jobs(jobs, workers)
    if engine not in ENGINES:
        raise ParameterError(f"--engine: expected one of {', '.join(ENGINES)}, got {engine!r}")
    out_path = Path(out) if out is not None else None
    store = open_store(out_path, chunk_rows) if out_path is not None else None
    done = store.done() if store is not None and not rerun else {}
    rows, stale = _lookup(jobs, done, code_version())
    todo = [i for i, r in enumerate(rows) if r is None]
    if store is not None and todo:
        store.warm()
    if on_start is not None:
        on_start(Resume(len(jobs) - len(todo), len(jobs), stale))
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc="runs", unit="run",
               disable=None if progress else True, dynamic_ncols=True)  # fmt: skip

    def finish(i: int, row: dict[str, Any]) -> None:
        rows[i] = row
        if store is not None:
            store.add(row)
        bar.update(1)

    dask = _DaskTarget(client, scheduler, workers, retries, memory_limit)
    try:
        _execute(engine, jobs, todo, finish, (initializer, initargs), dask)
    except KeyboardInterrupt as stop:
        with engines.sigint_ignored():  # save first; a second Ctrl-C waits for it
            bar.close()
            if store is not None:
                store.close()
            _release(stop)
        saved = sum(r is not None for r in rows)
        raise BatchInterrupted(saved, len(jobs), out_path) from None
    finally:
        bar.close()
        if store is not None:
            store.close()
    result = [r for r in rows if r is not None]
    if csv is not None:
        write_csv(result, csv)
    return result


def _release(stop: BaseException) -> None:
    """Free what the interrupted engine held (a pool's or a LocalCluster's queues), now.

    The interrupt's traceback keeps the engine's frames, and with them its
    :mod:`multiprocessing` queues, alive; the CLI then ends the process without the
    interpreter's clean-up, and the resource tracker warned of "leaked semaphore
    objects" on stderr. Clearing the frames and collecting runs their finalizers.
    """
    traceback.clear_frames(stop.__traceback__)
    gc.collect()


class _DaskTarget(NamedTuple):
    """Where Dask runs the jobs: ``client``, else a client on ``scheduler``, else a new
    LocalCluster of ``workers`` (``memory_limit`` each); ``retries`` after a worker died."""

    client: Any
    scheduler: str | None
    workers: int
    retries: int
    memory_limit: str | float


def _execute(engine: str, jobs: Sequence[BatchJob], todo: list[int], finish: engines.Finish,
             init: engines.Init, dask: _DaskTarget) -> None:  # fmt: skip
    """Run the jobs ``todo`` on ``engine`` (here when one process is enough)."""
    if engine == "dask" and todo:
        if dask.client is not None:
            dask_engine.run_dask(jobs, todo, finish, dask.client, init, dask.retries)
            return
        with dask_engine.dask_client(dask.workers, dask.scheduler, dask.memory_limit,
                                 dask.retries) as own:  # fmt: skip
            dask_engine.run_dask(jobs, todo, finish, own, init, dask.retries)
    elif dask.workers == 1 or len(todo) <= 1:
        engines.run_serial(jobs, todo, finish, init)
    else:
        engines.run_pool(jobs, todo, dask.workers, finish, init)


def run_jobs(
    jobs: Sequence[BatchJob],
    workers: int = 1,
    out: str | os.PathLike[str] | None = None,
    progress: bool = False,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple[Any, ...] = (),
) -> list[dict[str, Any]]:
    """:func:`run` on the process pool (the signature of earlier versions)."""
    return run(jobs, workers, out, progress=progress, initializer=initializer, initargs=initargs)
