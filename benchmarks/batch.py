"""Batch engines on one machine: Dask (1 and 2 workers) vs the process pool, Parquet cost.

The runs are the closed-loop Monte Carlo of ``tests/sim/test_simulator.py``
(``_random_scenario``: 14 x 10 maps with random blocks, 1-5 moving discs aimed at the
start-goal line; seeds from ``--first``), the same jobs for every configuration:

* ``pool 1`` / ``pool 2``: ``usvplan.sim.batch.run(jobs, n)`` (the spawn pool, its
  start-up included): ``pool 2 / pool 1`` is what the machine itself gives a second
  process, the ceiling of any engine's scaling here;
* ``dask 1`` / ``dask 2``: a new LocalCluster of 1 / 2 single-threaded worker processes,
  its start-up and the workers' warm-up timed apart (``start``), then
  ``run(jobs, engine="dask", client=...)`` (``runs``); throughput both with and
  without the start-up.

Every configuration writes its rows to a fresh Parquet dataset; the time spent
writing the part files (``ParquetStore.flush``, timed around each call) is the Parquet
cost, given as a share of the configuration's wall time; ``driver CPU`` is the CPU time
of this process (the client, and for Dask the LocalCluster's scheduler, which runs in it)
as a share of the wall time. The configurations are
interleaved (``--repeats`` rounds, in a rotating order); medians are printed.

Run::

    nice python benchmarks/batch.py --runs 200 --repeats 3
"""

from __future__ import annotations

import argparse
import resource
import statistics
import tempfile
import time
from pathlib import Path

import usvplan.sim.batch.store as store
from monte_carlo import scenario_generator  # the same runs as benchmarks/monte_carlo.py
from usvplan.sim.batch import job_from_mapping, run
from usvplan.sim.batch.dask_engine import dask_client, prepare_workers

FLUSH = {"s": 0.0}
_real_flush = store.ParquetStore.flush


def _timed_flush(self):
    t0 = time.perf_counter()
    _real_flush(self)
    FLUSH["s"] += time.perf_counter() - t0


store.ParquetStore.flush = _timed_flush


def measure(name: str, jobs: list, out: Path) -> dict:
    FLUSH["s"] = 0.0
    t0 = time.perf_counter()
    cpu0 = _own_cpu()
    start = 0.0
    if name.startswith("pool"):
        rows = run(jobs, int(name.split()[1]), out)
    else:
        workers = int(name.split()[1])
        with dask_client(workers) as client:
            prepare_workers(client, (None, ()))
            start = time.perf_counter() - t0
            rows = run(jobs, out=out, engine="dask", client=client)
    wall = time.perf_counter() - t0
    errors = sum(r["outcome"] == "error" for r in rows)
    cpu = _own_cpu() - cpu0
    return {"wall": wall, "start": start, "parquet": FLUSH["s"], "cpu": cpu, "errors": errors}


def _own_cpu() -> float:
    """CPU seconds of this process (user + system), its threads included."""
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--first", type=int, default=0, help="first seed")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--engines", default="pool 1,pool 2,dask 1,dask 2", help="comma-separated")
    args = ap.parse_args()
    make = scenario_generator()
    jobs = [
        job_from_mapping(f"seed {s}", make(s)) for s in range(args.first, args.first + args.runs)
    ]
    names = [n.strip() for n in args.engines.split(",")]
    results: dict[str, list[dict]] = {n: [] for n in names}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            order = names[r % len(names) :] + names[: r % len(names)]
            for name in order:
                res = measure(name, jobs, Path(tmp) / f"{name.replace(' ', '')}-{r}")
                results[name].append(res)
                print(f"round {r} {name}: {res}", flush=True)
    print(f"\n{args.runs} Monte Carlo runs, {args.repeats} rounds, medians:\n")
    print("| engine | wall [s] | start-up [s] | runs/s (all) | runs/s (after start-up) "
          "| Parquet [% of wall] | driver CPU [% of wall] |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---:|")
    med = {}
    for name in names:
        wall = statistics.median(x["wall"] for x in results[name])
        start = statistics.median(x["start"] for x in results[name])
        parquet = statistics.median(x["parquet"] / x["wall"] for x in results[name])
        cpu = statistics.median(x["cpu"] / x["wall"] for x in results[name])
        med[name] = (args.runs / wall, args.runs / (wall - start))
        print(f"| {name} | {wall:.1f} | {start:.1f} | {med[name][0]:.2f} | {med[name][1]:.2f} "
              f"| {100 * parquet:.2f} | {100 * cpu:.1f} |")  # fmt: skip
    d1, d2, pool, p1 = (med.get(n) for n in ("dask 1", "dask 2", "pool 2", "pool 1"))
    if pool and p1:
        print(f"\npool 2 / pool 1 (the machine's own scaling): {pool[0] / p1[0]:.2f}x")
    if d1 and d2:
        print(f"dask 2 / dask 1: {d2[0] / d1[0]:.2f}x (after start-up {d2[1] / d1[1]:.2f}x)")
    if d2 and pool:
        print(f"dask 2 / pool 2: {d2[0] / pool[0]:.2f} (after start-up {d2[1] / pool[0]:.2f})")


if __name__ == "__main__":
    main()
