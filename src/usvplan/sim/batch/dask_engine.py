"""Running batch jobs on Dask (the ``dask`` extra).

:func:`run_dask` runs them on a :class:`distributed.Client` (:func:`dask_client` makes
a LocalCluster or joins a scheduler), calling ``finish(i, row)`` in this process as
each job ends, like the engines of :mod:`usvplan.sim.batch.engines`.

* **numba's cache** is written once, never by several processes at the same time:
  for a LocalCluster the driver runs a small warm-up simulation while the workers
  start (they run no kernel before it ends, then only read the cache); on a
  scheduler's workers, which may have caches of their own, the first worker runs it
  alone and then the others.
* **A job whose worker dies** is run again by the scheduler on another worker
  (``distributed.scheduler.allowed-failures`` times: ``retries`` on a LocalCluster),
  then gets an ``error`` row naming the error (``KilledWorker``): never lost.
* **Ctrl-C**: the worker processes of a LocalCluster start with SIGINT ignored
  (:func:`spawned_ignoring_sigint`), so the terminal's Ctrl-C reaches this process
  only, even while they import; the cluster is built in a thread of its own, so that a
  Ctrl-C during its start-up lets it finish and closes it whole (:func:`_start_local`).
"""

from __future__ import annotations

import contextlib
import logging
import os
import shlex
import shutil
import signal
import tempfile
import threading
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from usvplan.sim.batch import jobs as jobs_module
from usvplan.sim.batch.engines import Finish, Init, sigint_ignored
from usvplan.sim.batch.jobs import BatchJob, error_row, light

__all__ = [
    "MAX_TASK_RUNS",
    "TASK_SECONDS",
    "dask_client",
    "prepare_workers",
    "run_dask",
    "spawned_ignoring_sigint",
    "warm_up",
]


_WARM_UP = {
    "map": {"rows": ["........", "........", "........"]},
    "start": [0.5, 1.5, 0.0],
    "goal": [7.5, 1.5],
    "vehicle": {"v_max": 0.5},
    "time_limit": 30.0,
    "control_dt": 0.2,
    "obstacles": [{"radius": 0.2, "velocity": [0.0, 0.1], "start": [6.0, 0.2]}],
}


_WARM: list[str] = []  # this process's warm-up outcome, once


def warm_up() -> str:
    """Compile (or load from numba's cache) the kernels of a small closed loop, once
    per process."""
    from usvplan.sim.api import simulate

    if not _WARM:
        _WARM.append(simulate(_WARM_UP).outcome)
    return _WARM[0]


def _ignore_sigint() -> None:
    """A LocalCluster worker ignores Ctrl-C: the client stops it (no tracebacks)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


class _Setup:
    """A worker plugin: ignore SIGINT (own cluster), run the initializer, warm up."""

    def __init__(self, init: Init, own: bool) -> None:
        self.init = init
        self.own = own

    def setup(self, worker: Any = None) -> None:
        if self.own:
            _ignore_sigint()
        if self.init[0] is not None:
            self.init[0](*self.init[1])


@contextlib.contextmanager
def spawned_ignoring_sigint() -> Iterator[None]:
    """Processes that :mod:`multiprocessing` spawns in the block start with SIGINT ignored.

    Dask's nanny spawns each worker process from a thread of its event loop, where
    SIGINT is not blocked (:mod:`multiprocessing`'s resource tracker, started there,
    unblocks it after it spawns), and the worker imports for seconds before it could
    ignore SIGINT itself; a terminal's Ctrl-C, sent to the whole process group, then
    raised ``KeyboardInterrupt`` in those imports and the worker printed its
    traceback. Python keeps SIGINT ignored
    when it starts with it ignored (it installs its own handler only over the
    default), and an ignored signal stays ignored across ``exec``: so the block's
    spawns run a two-line shell wrapper, ``trap '' INT`` and ``exec`` of this
    Python. POSIX only (elsewhere a no-op).
    """
    from multiprocessing import spawn

    if os.name != "posix" or not os.access("/bin/sh", os.X_OK):
        yield
        return
    python = os.fsdecode(spawn.get_executable())
    folder = Path(tempfile.mkdtemp(prefix="usvplan-spawn-"))
    wrapper = folder / "python"
    wrapper.write_text(f"#!/bin/sh\ntrap '' INT\nexec {shlex.quote(python)} \"$@\"\n")
    wrapper.chmod(0o700)
    spawn.set_executable(str(wrapper))
    try:
        yield
    finally:
        spawn.set_executable(python)
        shutil.rmtree(folder, ignore_errors=True)


@contextlib.contextmanager
def dask_client(
    workers: int = 2,
    scheduler: str | None = None,
    memory_limit: str | float = "auto",
    retries: int = 2,
) -> Iterator[Any]:
    """A :class:`distributed.Client`: on ``scheduler`` (``tcp://HOST:PORT`` or the path
    of a scheduler file), on Dask's configured ``scheduler-address``, or on a new
    LocalCluster of ``workers`` single-threaded worker processes with
    ``memory_limit`` each (bytes or ``"2GiB"``; ``"auto"``: the machine's memory
    shared out) that retries a job whose worker died ``retries`` times.
    """
    import dask
    from distributed import Client

    address = scheduler or dask.config.get("scheduler-address", None)
    if address:
        if Path(address).is_file():
            client = Client(scheduler_file=address, timeout="20s")
        else:
            client = Client(address, timeout="20s")
        with contextlib.closing(client):
            yield client
        return
    config = {
        "distributed.scheduler.allowed-failures": retries,
        "logging.distributed": "error",
        # no statistical profiler waking every 10 ms in each worker, and the system and
        # memory monitors at 1 s rather than 0.5 s / 0.1 s: a few per cent of the cores
        # the runs share with them (the memory limit is still checked every second)
        "distributed.worker.profile.enabled": False,
        "distributed.admin.system-monitor.interval": "1s",
        "distributed.worker.memory.monitor-interval": "1s",
        # Dask's MALLOC_TRIM_THRESHOLD_ of 64 KiB hands freed memory back to the system
        # at once: each run's numpy arrays then cost fresh pages (runs 4 % slower
        # than in the pool's processes, measured); the thread limits are kept
        "distributed.nanny.pre-spawn-environ": {
            "OMP_NUM_THREADS": 1,
            "MKL_NUM_THREADS": 1,
            "OPENBLAS_NUM_THREADS": 1,
        },
    }
    cluster = client = None
    with spawned_ignoring_sigint():  # the workers (restarted ones too) ignore Ctrl-C
        try:
            cluster, client = _start_local(workers, memory_limit, config)
            client._usvplan_own = True  # its workers may ignore SIGINT (see _Setup)
            yield client
        except KeyboardInterrupt:
            # stopping mid-flight makes the scheduler log lost connections: noise here
            logging.getLogger("distributed").setLevel(logging.CRITICAL)
            raise
        finally:
            _close(client, cluster)


def _close(client: Any, cluster: Any) -> None:
    with sigint_ignored():  # a second Ctrl-C must not interrupt the shutdown
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def _start_local(workers: int, memory_limit: str | float, config: dict) -> tuple[Any, Any]:
    """A new LocalCluster and its Client, built in a thread of their own.

    A ``KeyboardInterrupt`` raised in the middle of ``LocalCluster(...)`` left a
    half-built cluster that nothing could close (its nannies' queues then showed
    up as the resource tracker's "leaked semaphore" warning). Only the main thread
    gets ``KeyboardInterrupt``: it waits here, and on Ctrl-C lets the start-up end,
    closes what it built and raises.
    """
    import dask
    from distributed import Client, LocalCluster

    built: dict[str, Any] = {}
    done = threading.Event()  # not Thread.join: interrupted, it can take the thread for ended

    def build() -> None:
        try:
            with dask.config.set(config), warnings.catch_warnings():
                # the scheduler's HTTP routes (health, metrics) take port 8787 or, when
                # another cluster has it, a random one with a UserWarning: noise here
                warnings.filterwarnings("ignore", "Port .* is already in use", UserWarning)
                built["cluster"] = LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    memory_limit=memory_limit,
                    dashboard_address=None,
                    # a worker's errors reach the client as its jobs' error rows; its
                    # log lines would be noise (a heartbeat to a closing scheduler)
                    silence_logs=logging.CRITICAL,
                )
                built["client"] = Client(built["cluster"])
        except BaseException as exc:  # handed to the main thread
            built["error"] = exc
        finally:
            done.set()

    thread = threading.Thread(target=build, name="usvplan LocalCluster start", daemon=True)
    thread.start()
    try:
        # numba's cache written here, once, while the workers start: they run no kernel
        # before this returns, then only read it (same machine, same interpreter)
        warm_up()
        while not done.wait(0.05):
            pass
    except BaseException:  # Ctrl-C, or the warm-up failed: let the start-up end, close
        with sigint_ignored():
            done.wait()
        _close(built.get("client"), built.get("cluster"))
        raise
    if "error" in built:
        _close(built.get("client"), built.get("cluster"))
        raise built["error"]
    return built["cluster"], built["client"]


def _workers(client: Any) -> list[str]:
    return sorted(client.scheduler_info().get("workers", {}))


def prepare_workers(client: Any, init: Init) -> int:
    """Set up every worker and, on a cluster not built here, warm each up (the first
    alone); return the worker threads. A LocalCluster of ours needs no warm-up: the
    driver wrote numba's cache while it started (:func:`_start_local`), and its
    workers, like the pool's, load the kernels in their first runs, side by side."""
    from distributed.diagnostics.plugin import WorkerPlugin

    own = bool(getattr(client, "_usvplan_own", False))
    plugin = type("UsvplanSetup", (_Setup, WorkerPlugin), {})(init, own)
    client.register_plugin(plugin, name="usvplan-setup")
    addresses = _workers(client)
    if addresses and not own:  # one writer of numba's cache at a time: the first, then the rest
        client.run(warm_up, workers=addresses[:1])
        if addresses[1:]:
            client.run(warm_up, workers=addresses[1:])
    info = client.scheduler_info().get("workers", {})
    return max(1, sum(int(w.get("nthreads", 1)) for w in info.values()))


TASK_SECONDS = 2.0
"""Runs a Dask task holds, in seconds of their measured time: the client's and the
scheduler's work per task (about 8 ms on the 2-core reference machine, in the
driver's process, which shares the cores with the workers) then costs under 1 %."""

MAX_TASK_RUNS = 32
"""Most runs in one Dask task (what a killed worker's retry runs again)."""


class _TaskSizes:
    """How many runs go in the next Dask task: one each until a run has been timed,
    then as many as take :data:`TASK_SECONDS`, but never so many that the queue's end
    leaves a worker idle (at most ``remaining / (2 * threads)``)."""

    def __init__(self, threads: int) -> None:
        self.threads, self.timed, self.seconds = threads, 0, 0.0

    def record(self, rows: list[dict[str, Any]]) -> None:
        for row in rows:
            if row.get("elapsed_s"):
                self.timed += 1
                self.seconds += float(row["elapsed_s"])

    def next(self, remaining: int) -> int:
        if not self.timed:
            return 1
        want = int(TASK_SECONDS / max(self.seconds / self.timed, 1e-3))
        return max(1, min(MAX_TASK_RUNS, want, remaining // (2 * self.threads)))


def run_dask(
    jobs: Sequence[BatchJob],
    todo: list[int],
    finish: Finish,
    client: Any,
    init: Init,
    retries: int = 2,
) -> None:
    """Run the jobs on ``client``'s workers, at most two tasks per worker thread in
    flight, a task holding one run or, once runs are timed, as many short ones as take
    about :data:`TASK_SECONDS`; a task that raises outside the simulation (its runs'
    own errors are rows) is tried ``retries`` more times."""
    import uuid

    from distributed import as_completed

    threads = prepare_workers(client, init)
    batch = uuid.uuid4().hex[:8]
    queue, sizes = list(todo), _TaskSizes(threads)
    futures: dict[Any, list[int]] = {}
    done = as_completed()

    def submit() -> None:
        n = sizes.next(len(queue))
        chunk, queue[:n] = queue[:n], []
        key = f"usvplan-run-{batch}-{chunk[0]}-{len(chunk)}"
        payload = [light(jobs[i]) for i in chunk]
        fut = client.submit(jobs_module.run_jobs, payload, key=key, pure=False, retries=retries)
        futures[fut] = chunk
        done.add(fut)

    for _ in range(min(2 * threads, len(queue))):
        submit()
    try:
        for fut in done:
            chunk = futures.pop(fut)
            try:
                rows = fut.result()
            except Exception as exc:  # KilledWorker after the retries, a lost scheduler
                rows = [error_row(jobs[i], exc) for i in chunk]
            sizes.record(rows)
            for i, row in zip(chunk, rows, strict=True):
                finish(i, row)
            if queue:
                submit()
    except BaseException:
        with sigint_ignored(), contextlib.suppress(Exception):
            client.cancel(list(futures))
        raise
