"""Where batch rows go: a Parquet dataset (one part file per chunk) or a CSV file.

:class:`ParquetStore` keeps the rows of a folder as a Parquet dataset: rows are
buffered and written as one part file per chunk (``part-<UTC time>-<pid>-<n>.parquet``,
written to a hidden temporary file, synced and renamed: a reader never sees half a
part), every ``chunk_rows`` rows, every ``flush_s`` seconds and when the batch ends
or is interrupted. New batches add part files, so the dataset only grows; any
Parquet reader reads the folder (``pandas.read_parquet(DIR)``,
``duckdb.sql("SELECT * FROM 'DIR/*.parquet'")``, ``polars.scan_parquet``).
:class:`CsvStore` appends one whole line per row to a CSV file (flushed and
synced), and drops a torn last line when it opens.

Both answer :meth:`done`: the rows already there by their resume key
``(run_id, hash, params, code_version)`` (the newest row wins; ``error`` rows are
not done, so they run again).

Examples
--------
>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp()) / "results"
>>> store = ParquetStore(d)
>>> store.add({"run_id": "a", "hash": "h", "params": "{}", "code_version": "v",
...            "outcome": "reached", "replans": 0})
>>> store.close()
>>> [p.suffix for p in d.iterdir()]
['.parquet']
>>> list(ParquetStore(d).done())
[('a', 'h', '{}', 'v')]
"""

from __future__ import annotations

import csv
import datetime
import io
import itertools
import os
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from usvplan.errors import ParameterError
from usvplan.sim.batch.jobs import BATCH_COLUMNS

__all__ = [
    "CsvStore",
    "ParquetStore",
    "open_store",
    "read_results",
    "resume_key",
    "write_csv",
]

_FLOATS = ("time_to_goal_s", "time_s", "path_length_m", "min_clearance_map_m")
_FLOATS += ("min_clearance_moving_m", "wall_time_s", "elapsed_s")
_INTS = ("seed", "replans", "colregs_encounters", "colregs_warnings")
_BOOLS = ("colregs_compliant",)  # empty (None) where no vessel was judged


def resume_key(row: Mapping[str, Any]) -> tuple[str, str, str, str]:
    """What a finished run is looked up by: ``(run_id, hash, params, code_version)``."""
    return (
        str(row["run_id"]),
        str(row["hash"]),
        str(row.get("params") or "{}"),
        str(row.get("code_version") or ""),
    )


def _schema() -> Any:
    import pyarrow as pa

    kinds = {**dict.fromkeys(_FLOATS, pa.float64()), **dict.fromkeys(_INTS, pa.int64()),
             **dict.fromkeys(_BOOLS, pa.bool_())}  # fmt: skip
    return pa.schema([(name, kinds.get(name, pa.string())) for name in BATCH_COLUMNS])


def _done_rows(rows: Iterable[Mapping[str, Any]]) -> dict[tuple, dict[str, Any]]:
    done: dict[tuple, dict[str, Any]] = {}
    for row in rows:
        key = resume_key(row)
        if row.get("outcome") and row["outcome"] != "error":  # errors are run again
            done[key] = dict(row)
        else:
            done.pop(key, None)  # a later error: that run is not done
    return done


class ParquetStore:
    """A folder of Parquet part files, one per chunk of rows (see the module docs).

    Raises
    ------
    ParameterError
        ``path`` is a file, or a part file in it has other columns.
    """

    def __init__(
        self, path: str | os.PathLike[str], chunk_rows: int = 64, flush_s: float = 30.0
    ) -> None:
        import pyarrow.parquet  # noqa: F401  (now: missing, it fails before any run)

        self.path = Path(path)
        if self.path.exists() and not self.path.is_dir():
            raise ParameterError(
                f"--out: {self.path} is a file; give a folder (a Parquet dataset) or a .csv name"
            )
        self.chunk_rows = chunk_rows
        self.flush_s = flush_s
        self.buffer: list[dict[str, Any]] = []
        self.saved = 0
        self._count = itertools.count()
        self._last = time.monotonic()

    def parts(self) -> list[Path]:
        """The part files, oldest first (their names start with the UTC time)."""
        return sorted(self.path.glob("part-*.parquet")) if self.path.is_dir() else []

    def rows(self) -> list[dict[str, Any]]:
        """Every row of the dataset, oldest part first."""
        import pyarrow.parquet as pq

        rows: list[dict[str, Any]] = []
        for part in self.parts():
            table = pq.read_table(part)
            if table.schema.names != list(BATCH_COLUMNS):
                raise ParameterError(
                    f"--out: {part} is not a usvplan results part (its columns differ from "
                    "this version's); give another folder"
                )
            rows += table.to_pylist()
        return rows

    def done(self) -> dict[tuple, dict[str, Any]]:
        """Finished rows by :func:`resume_key`."""
        return _done_rows(self.rows())

    def add(self, row: Mapping[str, Any]) -> None:
        """Buffer a row; write a part when the chunk is full or ``flush_s`` has passed."""
        self.buffer.append({k: row.get(k) for k in BATCH_COLUMNS})
        if len(self.buffer) >= self.chunk_rows or time.monotonic() - self._last >= self.flush_s:
            self.flush()

    def warm(self) -> None:
        """Pay pyarrow's one-off set-up of a first Parquet write (about a second) now,
        into memory, before any run is in flight."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist([dict.fromkeys(BATCH_COLUMNS)], schema=_schema())
        pq.write_table(table, pa.BufferOutputStream(), compression="zstd")

    def flush(self) -> None:
        """Write the buffered rows as one part file (atomically), if there are any."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        from usvplan._atomic import atomic_write

        self._last = time.monotonic()
        if not self.buffer:
            return
        table = pa.Table.from_pylist(self.buffer, schema=_schema())
        stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%S%f")
        name = f"part-{stamp}-{os.getpid()}-{next(self._count):05d}.parquet"
        with atomic_write(self.path / name, "wb") as handle:
            pq.write_table(table, handle, compression="zstd")
        self.saved += len(self.buffer)
        self.buffer.clear()

    def close(self) -> None:
        """Write what is buffered."""
        self.flush()


def _parse_row(raw: Mapping[str, str]) -> dict[str, Any]:
    row: dict[str, Any] = {k: (raw.get(k) or None) for k in BATCH_COLUMNS}
    for key in _FLOATS:
        row[key] = None if row[key] is None else float(row[key])
    for key in _INTS:
        row[key] = None if row[key] is None else int(row[key])
    for key in ("events", "detail", "source"):
        row[key] = row[key] or ""
    row["params"] = row["params"] or "{}"
    return row


def _csv_line(row: Mapping[str, Any]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=BATCH_COLUMNS, lineterminator="\n")
    writer.writerow({k: ("" if row.get(k) is None else row[k]) for k in BATCH_COLUMNS})
    return buf.getvalue()


class CsvStore:
    """A CSV file of rows, one whole line appended (flushed, synced) per row.

    Raises
    ------
    ParameterError
        The file has other columns (another CSV, or a batch file of an older usvplan).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.handle: Any = None
        self.saved = 0

    def rows(self) -> list[dict[str, Any]]:
        """Every whole row of the file; a torn last line (an interrupted write) is cut off."""
        if not self.path.exists():
            return []
        text = self.path.read_text(encoding="utf-8")
        if text and not text.endswith("\n"):  # interrupted mid-write: keep whole lines only
            text = text[: text.rfind("\n") + 1]
            with open(self.path, "r+", encoding="utf-8") as handle:
                handle.truncate(len(text.encode("utf-8")))
        reader = csv.DictReader(io.StringIO(text))
        if text and tuple(reader.fieldnames or ()) != BATCH_COLUMNS:
            raise ParameterError(
                f"--out: {self.path} is not a usvplan batch file of this version (its "
                f"columns differ from {','.join(BATCH_COLUMNS)}); give another file"
            )
        return [_parse_row(raw) for raw in reader]

    def done(self) -> dict[tuple, dict[str, Any]]:
        """Finished rows by :func:`resume_key`."""
        return _done_rows(self.rows())

    def add(self, row: Mapping[str, Any]) -> None:
        """Append the row's line (the header first into a new file)."""
        if self.handle is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            new = not self.path.exists() or self.path.stat().st_size == 0
            self.handle = open(self.path, "a", encoding="utf-8", newline="")
            if new:
                self._write(",".join(BATCH_COLUMNS) + "\n")
        self._write(_csv_line(row))
        self.saved += 1

    def _write(self, line: str) -> None:
        self.handle.write(line)
        self.handle.flush()
        os.fsync(self.handle.fileno())

    def warm(self) -> None:
        """Nothing to set up."""

    def flush(self) -> None:
        """Nothing is buffered: every line is synced as it is added."""

    def close(self) -> None:
        """Close the file."""
        if self.handle is not None:
            self.handle.close()
            self.handle = None


def open_store(path: str | os.PathLike[str], chunk_rows: int = 64) -> ParquetStore | CsvStore:
    """A :class:`CsvStore` for a ``.csv`` name, else a :class:`ParquetStore` (a folder)."""
    p = Path(path)
    return CsvStore(p) if p.suffix.lower() == ".csv" else ParquetStore(p, chunk_rows)


def read_results(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """Every row of a results dataset (folder) or CSV file, oldest first.

    Raises
    ------
    FileNotFoundError
        ``path`` does not exist.
    ParameterError
        It is not a usvplan results dataset or batch CSV, or not a regular file.
    """
    from usvplan._atomic import check_source

    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(2, "No such file or directory", str(p))
    if not p.is_dir():
        check_source(p)  # a FIFO would block, /dev/zero never ends
    return open_store(p).rows()


def write_csv(rows: Iterable[Mapping[str, Any]], path: str | os.PathLike[str]) -> None:
    """Write ``rows`` as a batch CSV (header + one line each), atomically."""
    from usvplan._atomic import atomic_write_text

    text = ",".join(BATCH_COLUMNS) + "\n" + "".join(_csv_line(r) for r in rows)
    atomic_write_text(path, text)
