"""Fuzzing the map loaders: any bytes give a valid GridMap or a MapFormatError.

Random bytes, random text from each format's alphabet, and valid files with
random damage (a byte changed, the file cut short) are fed to :func:`load_map`
in every format. Whatever it returns must be a consistent :class:`GridMap`;
whatever it raises must be a :class:`MapFormatError` naming the file. Sizes are
small, so a hang would show as a stuck test rather than a slow one.
"""

from __future__ import annotations

import io
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from PIL import Image

from usvplan.errors import MapFormatError
from usvplan.maps import GridMap
from usvplan.maps.io import load_map

FUZZ = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
SUFFIXES = (".map", ".txt", ".npy", ".png", ".pgm", ".yaml")


def _load(folder: Path, name: str, data: bytes) -> GridMap | None:
    path = folder / name
    path.write_bytes(data)
    try:
        grid = load_map(path)
    except MapFormatError as exc:
        assert str(path) in str(exc) or path.name in str(exc)
        return None
    assert isinstance(grid, GridMap)
    h, w = grid.shape
    assert h >= 1 and w >= 1 and grid.occupancy.dtype == bool
    assert np.isfinite(grid.resolution) and grid.resolution > 0
    assert np.isfinite(grid.origin).all()
    return grid


@pytest.fixture(scope="module")
def folder():
    with tempfile.TemporaryDirectory() as name:
        yield Path(name)


def _valid_files() -> dict[str, bytes]:
    occ = np.array([[0, 1, 0, 0], [1, 1, 0, 1], [0, 0, 0, 1]], dtype=bool)
    pixels = np.where(occ, 0, 254).astype(np.uint8)
    files = {}
    for fmt in ("PNG", "PPM"):
        buffer = io.BytesIO()
        Image.fromarray(pixels).save(buffer, format=fmt)
        files[".png" if fmt == "PNG" else ".pgm"] = buffer.getvalue()
    buffer = io.BytesIO()
    np.save(buffer, occ)
    files[".npy"] = buffer.getvalue()
    files[".map"] = b"type octile\nheight 3\nwidth 4\nmap\n.@..\n@@.@\n...@\n"
    files[".txt"] = b".#..\n##.#\n...#\n"
    files[".yaml"] = b"image: base.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
    return files


VALID = _valid_files()


@FUZZ
@given(st.sampled_from(SUFFIXES), st.binary(max_size=600))
def test_random_bytes(folder, suffix, data):
    _load(folder, f"bytes{suffix}", data)


@FUZZ
@given(st.sampled_from(SUFFIXES), st.data())
def test_damaged_valid_files(folder, suffix, data):
    (folder / "base.pgm").write_bytes(VALID[".pgm"])  # the image of the YAML case
    original = VALID[suffix]
    assert _load(folder, f"valid{suffix}", original) is not None
    damaged = bytearray(original)
    for _ in range(data.draw(st.integers(1, 3))):
        damaged[data.draw(st.integers(0, len(damaged) - 1))] = data.draw(st.integers(0, 255))
    cut = data.draw(st.integers(0, len(damaged)))
    _load(folder, f"damaged{suffix}", bytes(damaged[:cut]))


@FUZZ
@given(
    st.lists(st.text(alphabet=".@#GSTOW01 \t\r", max_size=9), max_size=8),
    st.integers(-1, 9),
    st.integers(-1, 9),
    st.sampled_from(["octile", "Octile", "", "octile extra"]),
)
@example(rows=["0\r"], height=1, width=1, kind="octile")  # a CRLF row (seed 31934)
def test_movingai_text(folder, rows, height, width, kind):
    header = f"type {kind}\nheight {height}\nwidth {width}\nmap\n"
    grid = _load(folder, "text.map", (header + "\n".join(rows)).encode())
    if grid is not None:  # accepted: the figures are those of the header and the rows
        assert grid.shape == (height, width)
        lines = "\n".join(rows).splitlines()  # a "\r" ends a line too (CRLF files)
        top_down = [r.rstrip(" \t") for r in lines[:height]]
        expected = np.array([[ch not in ".GS" for ch in r] for r in top_down], dtype=bool)
        assert np.array_equal(grid.occupancy[::-1], expected)


@FUZZ
@given(st.lists(st.text(alphabet=".#@01TX \tx\r", max_size=7), max_size=7))
def test_text_grid_text(folder, rows):
    text = "\n".join(rows)
    grid = _load(folder, "grid.txt", text.encode())
    if grid is not None:  # a lone "\r" ends a line too (str.splitlines)
        cells = [[c for c in r if c not in " \t"] for r in text.splitlines()]
        cells = [c for c in cells if c] or [[]]
        assert grid.width == len(cells[0]) and grid.height == len(cells)
        assert int(grid.occupancy.sum()) == sum(c in "#@1TX" for r in cells for c in r)


YAML_VALUES = st.sampled_from(
    ["0.5", "-1", "0", ".nan", ".inf", "1e-05", "abc", "[1, 2]", "[0, 0, 0]", "[0, 0, 1]",
     "[.nan, 0, 0]", "base.pgm", "missing.pgm", "null", "{a: 1}", "true", "1", "0.7", "raw",
     "scale", "trinary"]
)  # fmt: skip
YAML_KEYS = st.sampled_from(
    ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode", "x"]
)


@FUZZ
@given(st.dictionaries(YAML_KEYS, YAML_VALUES, max_size=8))
def test_ros_yaml_keys(folder, entries):
    (folder / "base.pgm").write_bytes(VALID[".pgm"])
    text = "".join(f"{key}: {value}\n" for key, value in entries.items())
    grid = _load(folder, "keys.yaml", text.encode())
    if grid is not None:
        assert grid.shape == (3, 4) and grid.resolution == float(entries["resolution"])
