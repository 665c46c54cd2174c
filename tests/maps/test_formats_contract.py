"""Conformance suite over every registered map format (``usvplan.maps.io.FORMATS``).

A format registered later runs here without editing this file: its extensions are
found on demand, and a grid written with it reads back with the same cells (and the
same resolution and origin when it stores them).
"""

from __future__ import annotations

import numpy as np
import pytest

from usvplan.errors import MapFormatError
from usvplan.maps.grid import GridMap
from usvplan.maps.io import FORMATS, MapFormat, detect_format, formats, load_map, save_map

NAMES = FORMATS.names()


def _lossless_suffix(fmt: MapFormat) -> str:
    """The first extension the format writes without loss (JPEG is read-only)."""
    return next(s for s in fmt.suffixes if s not in (".jpg", ".jpeg"))


@pytest.mark.parametrize("name", NAMES)
def test_extensions_are_dotted_lowercase_and_detected(name):
    fmt = FORMATS.get(name)
    assert fmt.name == name and fmt.suffixes
    for suffix in fmt.suffixes:
        assert suffix.startswith(".") and suffix == suffix.lower()
        found = detect_format(f"m{suffix.upper()}")
        # the format itself, or one that claims the extension with a higher priority
        assert found is fmt or (suffix in found.suffixes and found.priority > fmt.priority)
    assert detect_format("any.bin", format=name) is fmt


@pytest.mark.parametrize("name", NAMES)
def test_a_grid_round_trips_through_the_format(name, tmp_path):
    fmt = FORMATS.get(name)
    rng = np.random.default_rng(len(name))
    occ = rng.random((7, 5)) < 0.3
    grid = GridMap(occ, 0.5, (2.0, -3.0))
    path = tmp_path / f"m{_lossless_suffix(fmt)}"
    save_map(grid, path, format=name)
    back = load_map(path, format=name)
    np.testing.assert_array_equal(back.occupancy, occ)
    if fmt.stores_geometry:
        assert (back.resolution, back.origin) == (0.5, (2.0, -3.0))
    else:
        assert load_map(path, format=name, resolution=0.5, origin=(2.0, -3.0)) == grid


def test_a_format_registered_later_is_found_by_its_extension(tmp_path):
    def read_csv(path):
        rows = np.loadtxt(path, delimiter=",", dtype=int, ndmin=2)
        return GridMap(rows[::-1].astype(bool))

    def write_csv(grid, path):
        np.savetxt(path, grid.occupancy[::-1].astype(int), fmt="%d", delimiter=",")

    path = tmp_path / "g.csv"
    with pytest.raises(MapFormatError, match=r"unknown map format '\.csv'"):
        load_map(path)
    FORMATS.register("csv", MapFormat("csv", (".csv",), read_csv, write_csv, False, "CSV 0/1"))
    try:
        assert any(f.name == "csv" for f in formats())
        grid = GridMap(np.array([[True, False, False], [False, False, True]]))
        save_map(grid, path)
        assert load_map(path) == grid
    finally:
        FORMATS.unregister("csv")
