"""Time to refuse or accept inputs of 1, 10 and 50 MB of every kind, before vs. after.

Each case writes one file (a scenario YAML, an AIS CSV, an NMEA log of position
reports only and one half of whose sentences are of types usvplan skips, a GeoJSON
chart, a PGM, PNG, Moving AI ``.map``, text or ``.npy`` map) and times the library
call that reads it (``Scenario.from_yaml``, ``read_marinecadastre``, ``read_nmea``,
``read_chart``, ``load_map``) in a fresh process, imports excluded, once with the
tree of ``--before`` (e.g. an unpacked ``git archive aa6c519 src``) and once with
this tree, alternately, so that both see the same machine load. The figure is the
process CPU time of the call (on a shared machine the wall time, printed beside it,
grows with the load); a call still running after ``--timeout`` CPU seconds is
stopped (``ITIMER_PROF``) and reported as ``> T s CPU`` (a compiled kernel that
never returns to Python is stopped by a wall-clock guard). Also timed: the
issue's 200 000-obstacle scenario and a hybrid plan with ``safe_radius: 1e9``.

    nice python benchmarks/input_bounds.py --before /tmp/before/src --sizes 1,10,50
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parents[1] / "src"
MB = 1_000_000

RUNNER = """
import json, signal, sys, time
{imports}
path = sys.argv[1]


class OverBudget(Exception):
    pass


def over(*_):
    raise OverBudget


signal.signal(signal.SIGPROF, over)
signal.setitimer(signal.ITIMER_PROF, {budget})  # process CPU time, whatever the load
cpu, wall = time.process_time(), time.perf_counter()
try:
    {call}
    outcome = "accepted"
except ValueError as exc:
    outcome = "refused: " + str(exc)[-70:]
except OverBudget:
    outcome = "> {budget:g} s CPU"
signal.setitimer(signal.ITIMER_PROF, 0)
print(json.dumps({{"cpu": time.process_time() - cpu, "wall": time.perf_counter() - wall,
                   "outcome": outcome}}))
"""

READERS = {
    "scenario": ("from usvplan.sim.scenario import Scenario", "Scenario.from_yaml(path)"),
    "ais csv": ("from usvplan.traffic.ais import read_marinecadastre", "read_marinecadastre(path)"),
    "nmea": ("from usvplan.traffic.nmea import read_nmea", "read_nmea(path)"),
    "chart": ("from usvplan.maps.chart import read_chart", "read_chart(path)"),
    "map": ("from usvplan.maps.io import load_map", "load_map(path)"),
    "plan": (
        "from usvplan.maps.io import load_map\nfrom usvplan.planning.api import plan",
        "plan(load_map(path), (0, 0), (39, 39), planner={'type': 'hybrid', 'safe_radius': 1e9})",
    ),
}


def _scenario(path: Path, size: int) -> None:
    """10 000 obstacles with trajectories long enough to fill ``size`` bytes."""
    samples = max(2, size // (10_000 * 26))
    head = 'map: {rows: ["......", "......", "......"]}\nstart: [0.5, 1.5, 0]\n'
    head += "goal: [5.5, 1.5]\ntime_limit: 20\nplanner: astar\nobstacles:\n"
    track = ", ".join(f"[{t}.0, 3.25, 0.75]" for t in range(samples))
    with open(path, "w") as out:
        out.write(head)
        for _ in range(10_000):
            out.write(f"  - {{radius: 0.1, trajectory: [{track}]}}\n")


def _obstacles_200k(path: Path, size: int) -> None:
    head = 'map: {rows: ["......", "......", "......"]}\nstart: [0.5, 1.5, 0]\n'
    head += "goal: [5.5, 1.5]\ntime_limit: 20\nobstacles:\n"
    item = "  - {radius: 0.1, velocity: [0.01, 0.0], start: [3.5, 0.5]}\n"
    path.write_text(head + item * 200_000)


def _ais(path: Path, size: int) -> None:
    header = "MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,VesselName,Length,Width\n"
    rows, total, i = [header], len(header), 0
    while total < size:
        mmsi = 366_000_000 + i % 500
        stamp = f"2022-01-03T{(i // 500) // 3600 % 24:02d}:{(i // 500) // 60 % 60:02d}:"
        row = f"{mmsi},{stamp}{(i // 500) % 60:02d},37.{i % 97:05d},-122.{i % 89:05d},"
        row += f"{5 + i % 7}.0,{i * 7 % 360}.0,511,VESSEL {mmsi},{100 + i % 50},20\n"
        rows.append(row)
        total += len(row)
        i += 1
    path.write_text("".join(rows))


def _nmea(path: Path, size: int) -> None:
    from pyais import encode_dict

    sentences = [
        encode_dict(
            {"msg_type": 1, "mmsi": 211_000_000 + k % 50, "lat": 54.0 + k * 1e-4, "lon": 10.0,
             "speed": 10.0, "course": 90.0},
            sentence_type="VDM",
        )[0]
        for k in range(200)
    ]  # fmt: skip
    _timed_log(path, size, sentences)


def _timed_log(path: Path, size: int, sentences: list[str]) -> None:
    """``sentences`` over and over behind a POSIX-seconds time column (one a second)
    until the file holds ``size`` bytes."""
    lines, total, i = [], 0, 0
    while total < size:
        line = f"{1_700_000_000 + i}.0 {sentences[i % len(sentences)]}\n"
        lines.append(line)
        total += len(line)
        i += 1
    path.write_text("".join(lines))


def _nmea_mixed(path: Path, size: int) -> None:
    """A receiver's mix: half position reports (type 1), half message types usvplan
    does not read (base stations 4, aids to navigation 21, long-range 27, binary 8),
    with a two-part static report (type 5) after every 100 lines."""
    from pyais import encode_dict

    def one(kind: int, k: int, **extra: object) -> list[str]:
        fields = {"msg_type": kind, "mmsi": 211_000_000 + k % 50, **extra}
        return encode_dict(fields, sentence_type="VDM")

    position = {"lat": 54.0, "lon": 10.0}
    cycle: list[str] = []
    for k in range(50):
        cycle += one(1, k, lat=54.0 + k * 1e-4, lon=10.0, speed=10.0, course=90.0)
        cycle += one((4, 21, 27, 8)[k % 4], k, **({} if k % 4 in (0, 3) else position))
    cycle += one(5, 0, shipname="TEST", to_bow=60, to_stern=20, to_port=8, to_starboard=8)
    _timed_log(path, size, cycle)


def _geojson(path: Path, size: int) -> None:
    feature = (
        '{{"type": "Feature", "properties": {{}}, "geometry": {{"type": "Polygon", '
        '"coordinates": [[[{x:.5f}, {y:.5f}], [{x2:.5f}, {y:.5f}], [{x2:.5f}, {y2:.5f}], '
        "[{x:.5f}, {y:.5f}]]]}}}}"
    )
    count = max(1, size // 190)
    side = int(np.ceil(np.sqrt(count)))
    parts = []
    for k in range(count):
        x, y = 10 + (k % side) * 1e-3, 54 + (k // side) * 1e-3
        parts.append(feature.format(x=x, y=y, x2=x + 5e-4, y2=y + 5e-4))
    path.write_text('{"type": "FeatureCollection", "features": [' + ", ".join(parts) + "]}")


def _square(size: int, bytes_per_cell: float = 1.0) -> int:
    return max(2, int(np.sqrt(size / bytes_per_cell)))


def _pixels(side: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    return np.where(rng.random((side, side)) < 0.2, 0, 255).astype(np.uint8)


def _pgm(path: Path, size: int) -> None:
    side = _square(size)
    path.write_bytes(f"P5\n{side} {side}\n255\n".encode() + _pixels(side).tobytes())


def _png(path: Path, size: int) -> None:
    from PIL import Image

    Image.fromarray(_pixels(_square(size, 0.16))).save(path)  # noise: ~0.16 bytes a pixel


def _movingai(path: Path, size: int) -> None:
    side = _square(size)
    rows = np.where(_pixels(side) == 0, ord("@"), ord("."))
    body = "\n".join(r.astype(np.uint8).tobytes().decode() for r in rows)
    path.write_text(f"type octile\nheight {side}\nwidth {side}\nmap\n{body}\n")


def _text_column(path: Path, size: int) -> None:
    """One cell per line: the most rows a text map of this size can have."""
    path.write_text(".\n" * (size // 2))


def _npy(path: Path, size: int) -> None:
    np.save(path, _pixels(_square(size)) == 0)


KINDS: dict[str, tuple[str, str, Callable[[Path, int], None]]] = {
    "scenario 10 000 obstacles": ("scenario", ".yaml", _scenario),
    "AIS CSV": ("ais csv", ".csv", _ais),
    "NMEA log": ("nmea", ".nmea", _nmea),
    "NMEA log, half unused types": ("nmea", ".nmea", _nmea_mixed),
    "GeoJSON chart": ("chart", ".geojson", _geojson),
    "PGM map": ("map", ".pgm", _pgm),
    "PNG map": ("map", ".png", _png),
    "Moving AI .map": ("map", ".map", _movingai),
    "text map, 1 cell a row": ("map", ".txt", _text_column),
    ".npy map": ("map", ".npy", _npy),
}


def _time(src: Path, reader: str, path: Path, timeout: float) -> dict:
    imports, call = READERS[reader]
    code = RUNNER.format(imports=imports, call=call, budget=timeout)
    env = {**os.environ, "PYTHONPATH": str(src)}
    try:
        proc = subprocess.run(
            [sys.executable, "-c", code, str(path)],
            capture_output=True,
            text=True,
            timeout=5 * timeout + 30,  # a guard: the budget is CPU time, in the child
            env=env,
            check=False,
        )
    except subprocess.TimeoutExpired:
        return {"cpu": None, "wall": None, "outcome": f"> {5 * timeout + 30:g} s wall"}
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        return {"cpu": None, "wall": None, "outcome": f"error: {proc.stderr.strip()[-80:]}"}
    return json.loads(lines[-1])


def _shown(result: dict) -> str:
    if result["wall"] is None or result["outcome"].startswith(">"):
        return result["outcome"][:16]
    return f"{result['cpu']:.2f} ({result['wall']:.2f})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--before", type=Path, required=True, help="src folder of the old tree")
    ap.add_argument("--sizes", default="1,10,50", help="file sizes [MB]")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60.0, help="CPU seconds per call")
    ap.add_argument("--kinds", default="", help="comma-separated subset of the kinds")
    args = ap.parse_args()
    sizes = [float(s) for s in args.sizes.split(",")]
    wanted = [k for k in KINDS if not args.kinds or any(w in k for w in args.kinds.split(","))]
    work = Path(tempfile.mkdtemp(prefix="input_bounds."))
    cases = [(k, s) for k in wanted for s in sizes]
    cases += [("200 000 obstacles (issue 23)", 0.0), ("hybrid safe_radius 1e9 (40x40)", 0.0)]
    print("| input | MB | before: CPU s (wall s) | after: CPU s (wall s) | after: outcome |")
    print("|---|---|---|---|---|")
    for kind, size in cases:
        if kind.startswith("200 000"):
            reader, path = "scenario", work / "obstacles.yaml"
            _obstacles_200k(path, 0)
        elif kind.startswith("hybrid"):
            reader = "plan"
            path = Path(__file__).resolve().parents[1] / "scenarios/maps/paper_40x40.txt"
        else:
            reader, suffix, write = KINDS[kind]
            path = work / f"input{suffix}"
            write(path, int(size * MB))
        mb = path.stat().st_size / MB
        runs: dict[str, list[dict]] = {"before": [], "after": []}
        for _ in range(args.repeats):  # interleaved: before, after, before, after, ...
            runs["before"].append(_time(args.before, reader, path, args.timeout))
            runs["after"].append(_time(HERE, reader, path, args.timeout))
        medians = {}
        for name, results in runs.items():
            done = [r for r in results if r["wall"] is not None]
            medians[name] = (
                {
                    "wall": statistics.median(r["wall"] for r in done),
                    "cpu": statistics.median(r["cpu"] for r in done),
                    "outcome": done[0]["outcome"],
                }
                if len(done) == len(results)
                else results[-1]
            )
        after = medians["after"]
        print(
            f"| {kind} | {mb:.1f} | {_shown(medians['before'])} | {_shown(after)} "
            f"| {after['outcome'][:60]} |",
            flush=True,
        )
        if path.parent == work:
            path.unlink()
    work.rmdir()


if __name__ == "__main__":
    main()
