"""Moving AI .map and .scen: round trips, conventions, every malformed case."""

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from usvplan.errors import MapFormatError
from usvplan.maps import GridMap
from usvplan.maps.formats.movingai import (
    MovingAIScenario,
    read_movingai_map,
    read_scen,
    write_movingai_map,
    write_scen,
)

grids = arrays(bool, st.tuples(st.integers(1, 12), st.integers(1, 12)))


@settings(max_examples=60, deadline=None)
@given(grids, st.sampled_from("@TOW"))
def test_map_round_trip(occ, blocked):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "g.map"
        write_movingai_map(GridMap(occ), path, blocked=blocked)
        text = path.read_text().splitlines()
        assert text[:4] == ["type octile", f"height {occ.shape[0]}", f"width {occ.shape[1]}", "map"]
        # first file row = top = y H-1
        assert text[4] == "".join(blocked if b else "." for b in occ[-1])
        assert read_movingai_map(path) == GridMap(occ)


def test_passable_and_blocked_characters(tmp_path):
    path = tmp_path / "chars.map"
    path.write_text("type octile\nheight 1\nwidth 8\nmap\n.GS@OTW?\n")
    assert read_movingai_map(path).occupancy.astype(int).tolist() == [[0, 0, 0, 1, 1, 1, 1, 1]]


def test_crlf_and_header_order(tmp_path):
    path = tmp_path / "crlf.map"
    path.write_bytes(b"type octile\r\nwidth 2\r\nheight 2\r\nmap\r\n.@\r\n..\r\n\r\n")
    assert read_movingai_map(path).occupancy.astype(int).tolist() == [[0, 0], [0, 1]]


MALFORMED_MAPS = {
    "empty": ("", 1, "truncated header"),
    "truncated header": ("type octile\nheight 3\n", 3, "truncated header"),
    "wrong type": ("type hex\nheight 1\nwidth 1\nmap\n.\n", 1, "octile"),
    "wrong header line": ("type octile\nrows 1\nwidth 1\nmap\n.\n", 2, "header line"),
    "height not a number": ("type octile\nheight x\nwidth 1\nmap\n.\n", 2, "positive integer"),
    "zero width": ("type octile\nheight 1\nwidth 0\nmap\n\n", 3, "positive integer"),
    "missing width": ("type octile\nheight 1\nmap\n.\n", 3, "lacks width"),
    "duplicate key": ("type octile\nheight 1\nheight 1\nwidth 1\nmap\n.\n", 3, "twice"),
    "too few rows": ("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", 7, "2 of 3 rows"),
    "wrong row width": ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", 6, "row 1 has 2"),
    "extra rows": ("type octile\nheight 1\nwidth 1\nmap\n.\n.\n", 6, "after the 1 map rows"),
}


@pytest.mark.parametrize("case", MALFORMED_MAPS)
def test_malformed_map_names_file_and_line(tmp_path, case):
    text, line, words = MALFORMED_MAPS[case]
    path = tmp_path / "bad.map"
    path.write_text(text)
    with pytest.raises(MapFormatError, match=words) as info:
        read_movingai_map(path)
    assert info.value.line == line
    assert str(info.value).startswith(f"{path}:{line}: ")


def test_write_rejects_passable_blocked_char(tmp_path):
    with pytest.raises(MapFormatError, match="blocked character"):
        write_movingai_map(GridMap([[True]]), tmp_path / "x.map", blocked="G")


scenarios = st.integers(1, 40).flatmap(
    lambda h: st.integers(1, 40).flatmap(
        lambda w: st.builds(
            MovingAIScenario,
            index=st.just(0),
            bucket=st.integers(0, 99),
            map_name=st.just("m.map"),
            width=st.just(w),
            height=st.just(h),
            start=st.tuples(st.integers(0, w - 1), st.integers(0, h - 1)),
            goal=st.tuples(st.integers(0, w - 1), st.integers(0, h - 1)),
            optimal=st.floats(0, 1e4, allow_nan=False),
        )
    )
)


@settings(max_examples=60, deadline=None)
@given(st.lists(scenarios, min_size=1, max_size=6))
def test_scen_round_trip(items):
    items = [
        MovingAIScenario(k, s.bucket, s.map_name, s.width, s.height, s.start, s.goal, s.optimal)
        for k, s in enumerate(items)
    ]
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "q.scen"
        write_scen(items, path)
        assert read_scen(path) == items


def test_scen_y_is_flipped_with_the_height_column(tmp_path):
    path = tmp_path / "q.scen"
    path.write_text("version 1\n3\tm.map\t10\t5\t2\t0\t9\t4\t8.5\n\n")
    (s,) = read_scen(path)
    assert (s.index, s.bucket, s.map_name, s.width, s.height) == (0, 3, "m.map", 10, 5)
    assert s.start == (2, 4) and s.goal == (9, 0) and s.optimal == 8.5
    assert math.isclose(s.optimal, 8.5)


GOOD = "0\tm.map\t4\t3\t0\t0\t3\t2\t3.5"
MALFORMED_SCENS = {
    "empty": ("", 1, "version"),
    "no version": (f"{GOOD}\n", 1, "version"),
    "version not a number": ("version x\n", 1, "version"),
    "too few fields": ("version 1\n0\tm.map\t4\t3\t0\t0\t3\t2\n", 2, "9 tab-separated"),
    "spaces not tabs": ("version 1\n" + GOOD.replace("\t", " ") + "\n", 2, "9 tab-separated"),
    "bucket not a number": ("version 1\n" + "b" + GOOD[1:] + "\n", 2, "bucket must be an integer"),
    "coordinate outside": (
        "version 1\n" + GOOD + "\n0\tm.map\t4\t3\t4\t0\t3\t2\t1\n",
        3,
        "start_x 4 is outside",
    ),
    "y outside": ("version 1\n0\tm.map\t4\t3\t0\t3\t3\t2\t1\n", 2, "start_y 3 is outside"),
    "negative": ("version 1\n0\tm.map\t4\t3\t0\t-1\t3\t2\t1\n", 2, "start_y must be >= 0"),
    "zero height": ("version 1\n0\tm.map\t4\t0\t0\t0\t3\t0\t1\n", 2, "height must be >= 1"),
    "nan optimal": ("version 1\n0\tm.map\t4\t3\t0\t0\t3\t2\tnan\n", 2, "optimal_length"),
    "bad optimal": ("version 1\n0\tm.map\t4\t3\t0\t0\t3\t2\tfar\n", 2, "optimal_length"),
}


@pytest.mark.parametrize("case", MALFORMED_SCENS)
def test_malformed_scen_names_file_and_line(tmp_path, case):
    text, line, words = MALFORMED_SCENS[case]
    path = tmp_path / "bad.scen"
    path.write_text(text)
    with pytest.raises(MapFormatError, match=words) as info:
        read_scen(path)
    assert info.value.line == line and str(path) in str(info.value)


def test_scen_height_cross_check(tmp_path):
    path = tmp_path / "q.scen"
    path.write_text(f"version 1\n{GOOD}\n")
    assert len(read_scen(path, height=3, width=4)) == 1
    with pytest.raises(MapFormatError, match="height 3 differs from the map's 5") as info:
        read_scen(path, height=5)
    assert info.value.line == 2
    with pytest.raises(MapFormatError, match="width 4 differs"):
        read_scen(path, width=7)


def test_blocked_cells_match_a_character_count(tmp_path):
    rng = np.random.default_rng(7)
    rows = ["".join(rng.choice(list(".GS@TOW"), 23)) for _ in range(17)]
    path = tmp_path / "r.map"
    path.write_text("type octile\nheight 17\nwidth 23\nmap\n" + "\n".join(rows) + "\n")
    grid = read_movingai_map(path)
    assert grid.occupancy.sum() == sum(ch in "@TOW" for row in rows for ch in row)
    assert all(
        grid.is_free((x, 16 - y)) == (ch in ".GS")
        for y, r in enumerate(rows)
        for x, ch in enumerate(r)
    )


def test_non_ascii_digits_in_the_header_are_refused(tmp_path):
    path = tmp_path / "sup.map"
    path.write_text("type octile\nheight \u00b2\nwidth 1\nmap\n.\n", encoding="utf-8")
    with pytest.raises(MapFormatError, match="height must be a positive integer") as info:
        read_movingai_map(path)
    assert info.value.line == 2
