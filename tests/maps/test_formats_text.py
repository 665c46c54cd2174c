"""Text grids: round trips, accepted characters, malformed files."""

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from usvplan.errors import MapFormatError
from usvplan.maps import GridMap
from usvplan.maps.formats.text import (
    BLOCKED_CHARS,
    FREE_CHARS,
    read_text_grid,
    rows_to_occupancy,
    write_text_grid,
)

grids = arrays(bool, st.tuples(st.integers(1, 12), st.integers(1, 12)))


@settings(max_examples=60, deadline=None)
@given(grids, st.sampled_from(BLOCKED_CHARS), st.sampled_from(FREE_CHARS))
def test_round_trip(occ, blocked, free):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "g.txt"
        write_text_grid(GridMap(occ), path, blocked=blocked, free=free)
        lines = path.read_text().splitlines()
        assert lines[0] == "".join(blocked if b else free for b in occ[-1])  # top row first
        assert len(lines) == occ.shape[0]
        assert read_text_grid(path) == GridMap(occ)


def test_every_documented_character(tmp_path):
    path = tmp_path / "chars.txt"
    path.write_text(".0#@1TX\n")
    assert read_text_grid(path).occupancy.astype(int).tolist() == [[0, 0, 1, 1, 1, 1, 1]]


def test_whitespace_separated_cells_and_surrounding_blank_lines(tmp_path):
    path = tmp_path / "spaced.txt"
    path.write_text("\n\n0 1 1\r\n0\t0 0  \n\n")
    grid = read_text_grid(path)
    assert grid.occupancy.astype(int).tolist() == [[0, 0, 0], [0, 1, 1]]
    assert grid.resolution == 1.0 and grid.origin == (0.0, 0.0)


def test_known_cell_and_y_flip(tmp_path):
    path = tmp_path / "g.txt"
    path.write_text("#...\n....\n...#\n")  # top-left and bottom-right blocked
    grid = read_text_grid(path)
    assert not grid.is_free((0, 2)) and not grid.is_free((3, 0))
    assert grid.occupancy.sum() == 2


MALFORMED = {
    "empty file": ("", 1, "empty map"),
    "blank file": ("\n  \n", 1, "empty map"),
    "bad character": ("....\n.a..\n", 2, "column 2: bad character 'a'"),
    "space-free art": ("#..\n# .\n", 2, "row has 2 cells, the first row has 3"),
    "unequal width": ("...\n....\n", 2, "row has 4 cells"),
    "blank line inside": ("\n...\n\n...\n", 3, "empty row inside"),
    "unicode": ("..\n.\u00e9\n", 2, "column 2: bad character"),
}


@pytest.mark.parametrize("case", MALFORMED)
def test_malformed_names_file_and_line(tmp_path, case):
    text, line, words = MALFORMED[case]
    path = tmp_path / "bad.txt"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(MapFormatError, match=words) as info:
        read_text_grid(path)
    assert info.value.line == line and str(info.value).startswith(f"{path}:{line}: ")


def test_rows_to_occupancy_rejects_non_strings():
    with pytest.raises(ValueError, match="must be a string"):
        rows_to_occupancy(["..", 3])


def test_writer_rejects_unknown_characters(tmp_path):
    with pytest.raises(MapFormatError):
        write_text_grid(GridMap([[True]]), tmp_path / "g.txt", blocked="x")
    with pytest.raises(MapFormatError):
        write_text_grid(GridMap([[True]]), tmp_path / "g.txt", free=" ")


def test_utf8_bom_and_crlf_are_accepted(tmp_path):
    path = tmp_path / "win.txt"
    path.write_bytes(b"\xef\xbb\xbf#.\r\n..\r\n")
    assert read_text_grid(path).occupancy.astype(int).tolist() == [[0, 0], [1, 0]]


def test_large_grid_matches_a_character_count(tmp_path):
    import numpy as np

    rng = np.random.default_rng(5)
    occ = rng.random((300, 401)) < 0.4
    rows = ["".join("#" if b else "." for b in row) for row in occ]
    path = tmp_path / "big.txt"
    path.write_text("\n".join(rows) + "\n")
    grid = read_text_grid(path)
    assert grid.occupancy.sum() == sum(r.count("#") for r in rows)
    np.testing.assert_array_equal(grid.occupancy, occ[::-1])


def _row_by_row(path):
    """The reader as it was before the whole-array path: str.splitlines and one row at a time."""
    from usvplan.maps.formats._common import read_lines
    from usvplan.maps.formats.text import RowError, rows_to_occupancy

    lines = read_lines(path)
    filled = [k for k, line in enumerate(lines) if line.strip()]
    if not filled:
        raise MapFormatError("empty map: no rows", path, line=1)
    try:
        return rows_to_occupancy(lines[filled[0] : filled[-1] + 1])
    except RowError as exc:
        where = f"column {exc.column}: " if exc.column is not None else ""
        raise MapFormatError(f"{where}{exc}", path, line=filled[0] + exc.row + 1) from None


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.text(alphabet=".#01@ \t\n\r", max_size=60), st.booleans())
def test_whole_array_reader_equals_the_row_by_row_one(tmp_path_factory, text, bom):
    """Any file of cell codes, blanks and line ends (CRLF, lone CR, blank lines, ragged
    rows): the same grid, or the same error on the same line, as the row-by-row reader."""
    path = tmp_path_factory.mktemp("plain") / "g.txt"
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode())
    try:
        expected = _row_by_row(path)
    except MapFormatError as exc:
        with pytest.raises(MapFormatError) as info:
            read_text_grid(path)
        assert str(info.value) == str(exc)
        return
    assert np.array_equal(read_text_grid(path).occupancy, expected)
