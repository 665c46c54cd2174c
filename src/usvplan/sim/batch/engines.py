"""The engines that run batch jobs: here, a local process pool, or Dask.

Each engine calls ``finish(i, row)`` in this process as each job ``i`` ends, so the
runner stores rows as they come; at most a few jobs per worker are in flight at
once (memory stays bounded however many jobs there are).

* :func:`run_serial`: one after the other, here.
* :func:`run_pool`: a :class:`~concurrent.futures.ProcessPoolExecutor` of ``spawn``
  workers. They are spawned with SIGINT blocked (a child inherits the signal mask),
  so a terminal's Ctrl-C, sent to the whole process group, reaches this process
  only: it stops the workers and saves what is finished, and no worker prints a
  ``KeyboardInterrupt`` traceback (before, a worker interrupted while it imported
  or unpickled its first job printed one). A worker that dies (a crash, the OOM
  killer) breaks the pool: the jobs in flight get ``error`` rows and the rest go
  on in a new pool.
* Dask: :mod:`usvplan.sim.batch.dask_engine`.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import itertools
import multiprocessing
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from usvplan.sim.batch import jobs as jobs_module
from usvplan.sim.batch.jobs import BatchJob, error_row, light

__all__ = [
    "Finish",
    "Init",
    "run_pool",
    "run_serial",
    "sigint_blocked",
    "sigint_ignored",
]

Finish = Callable[[int, dict[str, Any]], None]
Init = tuple[Callable[..., Any] | None, tuple[Any, ...]]


@contextlib.contextmanager
def sigint_blocked() -> Iterator[None]:
    """Hold SIGINT back for the block (a Ctrl-C in it is raised when it ends).

    Processes spawned in the block inherit the blocked signal mask: they never see
    the terminal's Ctrl-C (which goes to the whole process group); this process
    stops them instead.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextlib.contextmanager
def sigint_ignored() -> Iterator[None]:
    """Ignore SIGINT for the block: processes spawned in it keep ignoring it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def run_serial(jobs: Sequence[BatchJob], todo: list[int], finish: Finish, init: Init) -> None:
    """Run the jobs here, in order."""
    if init[0] is not None and todo:
        init[0](*init[1])
    for i in todo:
        finish(i, jobs_module.run_job(jobs[i]))


def _terminate(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Stop the pool's workers now (Python 3.14 has ``terminate_workers()`` for this).

    The processes are taken before ``shutdown``, which forgets them: taken after
    it, none were stopped, and an interrupted batch left its idle workers behind,
    waiting for jobs for ever (holding the terminal's stderr). Its manager thread is
    waited for too: alive, it kept the pool's queues, whose semaphores the resource
    tracker then reported as leaked when the CLI ended the process."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(5.0)
    if manager is not None:
        manager.join(5.0)


def run_pool(
    jobs: Sequence[BatchJob], todo: list[int], workers: int, finish: Finish, init: Init
) -> None:
    """Run the jobs in ``workers`` spawned processes, at most ``2 * workers`` in flight."""
    queue = iter(todo)
    while True:
        rest = list(queue)
        if not rest:
            return
        queue = _pool_round(jobs, rest, workers, finish, init)


def _pool_round(
    jobs: Sequence[BatchJob], todo: list[int], workers: int, finish: Finish, init: Init
) -> Iterator[int]:
    """One pool until it ends or breaks; returns the jobs it did not start."""
    context = multiprocessing.get_context("spawn")
    pool = concurrent.futures.ProcessPoolExecutor(
        workers, mp_context=context, initializer=init[0], initargs=init[1]
    )
    pending: dict[concurrent.futures.Future, int] = {}
    queue = iter(todo)

    def submit(i: int) -> None:
        pending[pool.submit(jobs_module.run_job, light(jobs[i]))] = i

    try:
        with sigint_blocked():  # each submit spawns a worker until there are `workers`
            for i in itertools.islice(queue, 2 * workers):
                submit(i)
        while pending:
            ready, _ = concurrent.futures.wait(
                pending, return_when=concurrent.futures.FIRST_COMPLETED
            )
            for fut in ready:
                i = pending.pop(fut)
                try:
                    finish(i, fut.result())
                except concurrent.futures.process.BrokenProcessPool as exc:
                    finish(i, error_row(jobs[i], RuntimeError(f"worker process died ({exc})")))
                    for other, j in list(pending.items()):
                        pending.pop(other)
                        finish(j, error_row(jobs[j], RuntimeError("worker process died")))
                    return queue
                nxt = next(queue, None)
                if nxt is not None:
                    submit(nxt)
    except BaseException:
        _terminate(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return queue
