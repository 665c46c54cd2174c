"""Batch runs: many scenarios through :func:`usvplan.simulate`, in parallel, resumable.

:func:`run` runs a list of :class:`BatchJob` (built from scenario files with
:func:`job_from_path`, from scenario dicts with :func:`job_from_mapping`, or from a
sweep spec: :mod:`usvplan.experiments.sweep`) on an engine (``processes``: a local
``spawn`` pool, the light default; ``dask``: a LocalCluster, an existing scheduler
or a given ``client``) and returns one row per job (:data:`BATCH_COLUMNS`) in the
order of the jobs. With ``out`` (a folder: a Parquet dataset; a ``.csv`` name: one
line per row) every row is stored as its run ends, so an interrupted batch keeps
what is finished; run again, a job whose run id, scenario hash, parameters and code
version all match a row is not run again. :func:`summarize` gives the outcome
rates, overall and by ``difficulty``; :func:`read_results` reads a results folder
or CSV back.

Modules: ``jobs`` (jobs, hashes, the run in the worker), ``store`` (Parquet and
CSV), ``engines`` (serial, pool, Dask), ``runner`` (resume and interruption),
``summary``, ``version`` (the code version).

Examples
--------
>>> job = job_from_mapping("open", {
...     "map": {"rows": ["......", "......", "......"]}, "planner": "astar",
...     "start": [0.5, 1.5, 0], "goal": [5.5, 1.5], "vehicle": {"v_max": 0.5},
...     "time_limit": 60, "control_dt": 0.2, "meta": {"difficulty": "easy"}})
>>> (row,) = run([job])
>>> row["outcome"], row["difficulty"], row["replans"], row["params"]
('reached', 'easy', 0, '{}')
>>> summarize([row])["rates"]["reached"]
1.0
"""

from __future__ import annotations

from usvplan.sim.batch.jobs import (
    BATCH_COLUMNS,
    OUTCOMES,
    BatchJob,
    job_from_mapping,
    job_from_path,
)
from usvplan.sim.batch.runner import (
    ENGINES,
    MAX_JOBS,
    MAX_SCENARIOS,
    BatchInterrupted,
    Resume,
    run,
    run_jobs,
)
from usvplan.sim.batch.store import read_results, write_csv
from usvplan.sim.batch.summary import format_summary, summarize
from usvplan.sim.batch.version import code_version

__all__ = [
    "BATCH_COLUMNS",
    "ENGINES",
    "MAX_JOBS",
    "MAX_SCENARIOS",
    "OUTCOMES",
    "BatchInterrupted",
    "BatchJob",
    "Resume",
    "code_version",
    "format_summary",
    "job_from_mapping",
    "job_from_path",
    "read_results",
    "run",
    "run_jobs",
    "summarize",
    "write_csv",
]
