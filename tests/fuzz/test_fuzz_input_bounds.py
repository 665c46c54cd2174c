"""Inputs of any size are refused or accepted before they are read whole (issue 23).

Each kind runs ``python -m usvplan.cli.main`` under the memory limit of
:mod:`_promises` and checks every promise (exit 0/1/2, one line on 2, no traceback,
inputs unchanged, nothing left behind). Files beyond a byte limit are *sparse*
(``truncate``): they take no disk space, and a reader that read them whole would
take the time and memory the limit exists to spare. The hang guard is not a timing
assertion; the times are measured by ``benchmarks/input_bounds.py``.
"""

from __future__ import annotations

import concurrent.futures
from pathlib import Path

import numpy as np
import pytest
from _inputs import GOOD_CSV, GOOD_SCENARIO, make_inputs
from _promises import check_launch, launch

from usvplan import limits
from usvplan.maps.formats._common import MAX_TEXT_BYTES

WORKERS = 2
HANG_GUARD_S = 120.0
OBSTACLE = "  - {radius: 0.1, velocity: [0.01, 0.0], start: [3.5, 0.5]}\n"
SENTENCE = b"!AIVDM,1,1,,A,15M67FC000G?ufbE`FepT@3n00Sa,0*5C\n"
CHART_HEAD = b'{"type": "FeatureCollection"'


def _sparse(path: Path, size: int, head: bytes = b"") -> None:
    with open(path, "wb") as out:
        out.write(head)
        out.truncate(size)


def _npy_header(path: Path, shape: tuple[int, int]) -> None:
    """A ``.npy`` file of ``shape`` booleans, all False, sparse on disk."""
    with open(path, "wb") as out:
        np.lib.format.write_array_header_1_0(
            out, {"descr": "|b1", "fortran_order": False, "shape": shape}
        )
        out.truncate(out.tell() + shape[0] * shape[1])


def _png_header(path: Path, width: int, height: int) -> None:
    """A PNG whose IHDR claims ``width`` x ``height`` pixels (no pixel data)."""
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = struct.pack(">I", zlib.crc32(kind + data))
        return struct.pack(">I", len(data)) + kind + data + crc

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    body = chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b"")
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + body)


def _batch_of_large_maps(folder: Path) -> None:
    """50 scenarios naming one map of 49 M cells: 2.45 G cells to validate."""
    _npy_header(folder / "big.npy", (7_000, 7_000))
    runs = folder / "runs"
    runs.mkdir()
    for k in range(50):
        text = GOOD_SCENARIO.replace('{rows: ["......", "......", "......"]}', "../big.npy")
        (runs / f"s{k:02d}.yaml").write_text(text)


# (id, setup(folder), argv, needle): needle is the text a refusal (status 2) names;
# "" = the input is accepted (status 0 or 1)
KINDS = [
    ("scenario of 200 000 obstacles (12 MB)",
     lambda f: (f / "s.yaml").write_text(GOOD_SCENARIO + "obstacles:\n" + OBSTACLE * 200_000),
     ["simulate", "s.yaml", "--out", "run"], "obstacles: 10001 moving obstacles"),
    ("scenario above MAX_SCENARIO_BYTES",
     lambda f: _sparse(f / "s.yaml", limits.MAX_SCENARIO_BYTES + 1, GOOD_SCENARIO.encode()),
     ["simulate", "s.yaml", "--out", "run"], "bytes, at most"),
    ("AIS CSV above MAX_TRAFFIC_BYTES",
     lambda f: _sparse(f / "a.csv", limits.MAX_TRAFFIC_BYTES + 1, GOOD_CSV.encode()),
     ["traffic", "a.csv", "--origin", "40,-74", "--out", "o.yaml"], "bytes, at most"),
    ("NMEA log above MAX_NMEA_BYTES",
     lambda f: _sparse(f / "a.nmea", limits.MAX_NMEA_BYTES + 1, SENTENCE),
     ["traffic", "a.nmea", "--origin", "40,-74", "--out", "o.yaml"], "bytes, at most"),
    ("GeoJSON chart above MAX_CHART_BYTES",
     lambda f: _sparse(f / "c.geojson", limits.MAX_CHART_BYTES + 1, CHART_HEAD),
     ["chart", "c.geojson", "--out", "c.map"], "bytes, at most"),
    ("text map above MAX_TEXT_BYTES",
     lambda f: _sparse(f / "t.txt", MAX_TEXT_BYTES + 1, b"...\n"), ["info", "t.txt"],
     "MAX_TEXT_BYTES"),
    ("PNG header of 10^10 pixels", lambda f: _png_header(f / "h.png", 100_000, 100_000),
     ["info", "h.png"], "MAX_CELLS"),
    (".npy header of 10^10 cells", lambda f: _npy_header(f / "h.npy", (100_000, 100_000)),
     ["info", "h.npy"], "MAX_CELLS"),
    ("text map of 5 000 000 one-cell rows (10 MB)",
     lambda f: (f / "tall.txt").write_bytes(b".\n" * 5_000_000), ["info", "tall.txt"], ""),
    ("batch of 50 scenarios naming a map of 49 M cells", _batch_of_large_maps,
     ["batch", "runs", "--out", "r.csv", "--no-progress"], "cells over the scenarios so far"),
]  # fmt: skip


def _launch_one(root: Path, index: int) -> tuple:
    _, setup, argv, _ = KINDS[index]
    folder = make_inputs(root / f"kind{index}")
    setup(folder)
    return launch(argv, folder, timeout=HANG_GUARD_S)


@pytest.fixture(scope="module")
def launched(tmp_path_factory) -> list[tuple]:
    root = tmp_path_factory.mktemp("bounds")
    with concurrent.futures.ThreadPoolExecutor(WORKERS) as pool:
        futures = [pool.submit(_launch_one, root, i) for i in range(len(KINDS))]
        return [future.result() for future in futures]


@pytest.mark.parametrize("index", range(len(KINDS)), ids=[k[0] for k in KINDS])
def test_input_bounded_before_it_is_read(launched, index):
    needle = KINDS[index][3]
    proc = check_launch(launched[index], ("run", "o.yaml", "c.map", "r.csv"), "input bounds")
    if needle:
        assert proc.returncode == 2 and needle in proc.stderr, proc.stderr
    else:
        assert proc.returncode in (0, 1), proc.stderr


def test_chart_layer_features_counted_before_geometry(tmp_path, monkeypatch):
    """A layer above MAX_CHART_FEATURES is refused from GDAL's count, naming the layer."""
    from usvplan.errors import MapFormatError
    from usvplan.maps.chart import read_chart

    features = ", ".join(
        '{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": '
        f"[[[{x}, 0], [{x + 0.5}, 0], [{x + 0.5}, 1], [{x}, 0]]]}}}}"
        for x in range(3)
    )
    path = tmp_path / "land.geojson"
    path.write_text('{"type": "FeatureCollection", "features": [' + features + "]}")
    assert len(read_chart(path).land) == 3
    monkeypatch.setitem(limits.REASONS, "MAX_CHART_FEATURES", (2, "", "memory"))
    with pytest.raises(MapFormatError, match=r"layer land: 3 features, at most 2 \(memory"):
        read_chart(path)


def test_hybrid_safe_radius_work_is_bounded_by_the_map(inputs, capsys):
    """``safe_radius: 1e9`` m scanned 2e9 columns per segment; the scan stops one cell
    past the map's edge (outside squares are blocked), so the answer is exact and quick."""
    from _promises import run_in_process

    from usvplan.smoothing._geometry import segment_clear, segment_clearance

    occ = np.zeros((5, 7), dtype=np.bool_)
    # the nearest blocked squares are outside the map: 2.5 cells below and above
    assert segment_clearance(occ, 1.0, 2.5, 6.0, 2.5, 1e9) == pytest.approx(1.0)
    assert segment_clearance(occ, 3.5, 2.5, 3.5, 2.5, 1e300) == pytest.approx(2.5)
    assert not segment_clear(occ, 3.5, 2.5, 3.5, 2.5, 1e9)
    paper = Path(__file__).resolve().parents[2] / "scenarios" / "maps" / "paper_40x40.txt"
    argv = ["plan", paper, "--start", "0,0", "--goal", "39,39", "--planner", "hybrid",
            "--param", "safe_radius=1e9"]  # fmt: skip
    status, out, _ = run_in_process(argv, capsys, inputs, kind="input bounds")
    assert status == 0 and out.startswith("hybrid: found"), out
