"""load_map / save_map dispatch, options, and the scenario `map:` entry."""

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import usvplan
from usvplan.errors import MapFormatError, ParameterError, ScenarioError
from usvplan.maps import GridMap
from usvplan.maps.io import FORMATS, detect_format, load_map, map_from_spec, save_map

grids = arrays(bool, st.tuples(st.integers(1, 9), st.integers(1, 9)))
WRITABLE = [".map", ".yaml", ".png", ".pgm", ".bmp", ".txt", ".npy"]


@settings(max_examples=40, deadline=None)
@given(
    grids,
    st.sampled_from(WRITABLE),
    st.floats(0.01, 100, allow_nan=False),
    st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4)),
)
def test_every_format_round_trips_through_save_and_load(occ, suffix, resolution, origin):
    grid = GridMap(occ, resolution, origin)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"m{suffix}"
        usvplan.save_map(grid, path)
        back = usvplan.load_map(path)
        np.testing.assert_array_equal(back.occupancy, occ)
        if detect_format(path).stores_geometry:
            assert back == grid
        else:
            assert (back.resolution, back.origin) == (1.0, (0.0, 0.0))
            assert load_map(path, resolution=resolution, origin=origin) == grid


def test_format_options_are_read_from_the_readers_signatures():
    assert FORMATS.get("ros").read_options() == ("unknown",)
    assert FORMATS.get("image").read_options() == ("threshold", "unknown")
    assert FORMATS.get("movingai").read_options() == ()


def test_format_override_and_unknown_extension(tmp_path):
    path = tmp_path / "grid.dat"
    path.write_text("#.\n..\n")
    assert load_map(path, format="text").occupancy.sum() == 1
    with pytest.raises(MapFormatError, match=r"unknown map format '\.dat'"):
        load_map(path)
    with pytest.raises(ParameterError, match="unknown map format 'bmpx'"):
        load_map(path, format="bmpx")


def test_options_are_checked_per_format(tmp_path):
    path = tmp_path / "g.txt"
    path.write_text("#.\n")
    with pytest.raises(ParameterError, match="option 'unknown' does not apply to the text"):
        load_map(path, unknown="free")
    with pytest.raises(ParameterError, match=r"resolution must be a number in \[1e-06, 1e\+07\]"):
        load_map(path, resolution=-1.0)
    with pytest.raises(ParameterError, match="origin must be"):
        load_map(path, origin=(0.0,))
    with pytest.raises(ParameterError, match="option 'threshold' does not apply"):
        save_map(GridMap([[True]]), tmp_path / "x.png", threshold=0.5)


def test_geometry_options_replace_those_of_a_ros_file(tmp_path):
    save_map(GridMap([[True, False]], 0.05, (1.0, 2.0)), tmp_path / "m.yaml")
    assert load_map(tmp_path / "m.yaml", resolution=2.0).origin == (1.0, 2.0)
    assert load_map(tmp_path / "m.yaml", resolution=2.0).resolution == 2.0
    assert load_map(tmp_path / "m.yaml", origin=(0, 0)).resolution == 0.05


def test_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_map(tmp_path / "none.map")


def test_failed_write_leaves_no_file(tmp_path):
    with pytest.raises(MapFormatError):
        save_map(GridMap([[True]]), tmp_path / "m.jpg")
    assert list(tmp_path.iterdir()) == []


# -- the scenario `map:` entry ----------------------------------------------------------
def test_spec_path_relative_to_base_dir(tmp_path):
    (tmp_path / "maps").mkdir()
    save_map(GridMap([[True, False]], 0.5, (3.0, 4.0)), tmp_path / "maps" / "m.yaml")
    assert map_from_spec("maps/m.yaml", tmp_path) == GridMap([[True, False]], 0.5, (3.0, 4.0))


def test_spec_mapping_with_file_geometry_and_options(tmp_path):
    save_map(GridMap([[True, False, False]]), tmp_path / "m.txt")
    grid = map_from_spec({"file": "m.txt", "resolution": 2, "origin": [1, -1]}, tmp_path)
    assert grid == GridMap([[True, False, False]], 2.0, (1.0, -1.0))
    from PIL import Image

    Image.fromarray(np.array([[0, 100, 255]], dtype=np.uint8)).save(tmp_path / "i.png")
    spec = {"file": "i.png", "threshold": 0.3}
    assert map_from_spec(spec, tmp_path).occupancy.astype(int).tolist() == [[1, 0, 0]]
    spec = {"file": "m.dat", "format": "text"}
    (tmp_path / "m.dat").write_text("#\n")
    assert map_from_spec(spec, tmp_path).occupancy.tolist() == [[True]]


def test_spec_inline_rows_match_the_text_format(tmp_path):
    rows = ["..#..", "#....", "....#"]
    (tmp_path / "g.txt").write_text("\n".join(rows) + "\n")
    inline = map_from_spec({"rows": rows, "resolution": 0.5, "origin": [10, 20]}, tmp_path)
    assert inline == load_map(tmp_path / "g.txt", resolution=0.5, origin=(10, 20))
    assert not inline.is_free((2, 2)) and not inline.is_free((0, 1)) and not inline.is_free((4, 0))
    assert map_from_spec({"rows": ["1 0", "0 0"]}, tmp_path).occupancy.tolist() == [
        [False, False],
        [True, False],
    ]


BAD_SPECS = {
    "number": (3, "map: expected a file path or a mapping"),
    "no source": ({"resolution": 1}, "exactly one of 'file' or 'rows'"),
    "both sources": ({"file": "a.txt", "rows": ["."]}, "exactly one of 'file' or 'rows'"),
    "rows not a list": ({"rows": "..#"}, "map.rows: expected a non-empty list"),
    "empty rows": ({"rows": []}, "map.rows: expected a non-empty list"),
    "bad char": ({"rows": ["...", "...", "...", ".?."]}, r"map.rows\[3\]: column 2: bad character"),
    "ragged": ({"rows": ["...", ".."]}, r"map.rows\[1\]: row has 2 cells"),
    "row not a string": ({"rows": ["..", 7]}, r"map.rows\[1\]: row must be a string"),
    "unknown key": ({"rows": [".."], "colour": "red"}, "map.colour: unknown key"),
    "bad resolution": ({"rows": [".."], "resolution": 0}, "map.resolution: resolution must be"),
    "bool resolution": ({"rows": [".."], "resolution": True}, "map.resolution"),
    "bad origin": ({"rows": [".."], "origin": [1]}, "map.origin: origin must be"),
    "missing file": ({"file": "nope.txt"}, "map.file: cannot read"),
    "missing path": ("nope.map", "map: cannot read"),
    "file not a string": ({"file": 4}, "map.file: expected a file path"),
    "option of another format": ({"file": "g.txt", "threshold": 0.2}, "map.threshold: unknown key"),
    "bad format": ({"file": "g.txt", "format": "gif"}, "map.format: unknown map format"),
    "bad option value": ({"file": "g.png", "threshold": 3}, "map.file: threshold must be"),
}


@pytest.mark.parametrize("case", BAD_SPECS)
def test_bad_spec_names_the_field(tmp_path, case):
    from PIL import Image

    (tmp_path / "g.txt").write_text("..\n")
    Image.fromarray(np.zeros((1, 1), dtype=np.uint8)).save(tmp_path / "g.png")
    spec, words = BAD_SPECS[case]
    with pytest.raises(ScenarioError, match=words):
        map_from_spec(spec, tmp_path)


def test_spec_field_name_is_configurable(tmp_path):
    with pytest.raises(ScenarioError, match=r"scenarios\[2\].map.rows\[0\]"):
        map_from_spec({"rows": ["a"]}, tmp_path, where="scenarios[2].map")


def test_spec_file_errors_name_the_file_and_line(tmp_path):
    (tmp_path / "bad.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n")
    with pytest.raises(MapFormatError, match=r"bad\.map:6: truncated map"):
        map_from_spec({"file": "bad.map"}, tmp_path)


def test_spec_passes_the_unknown_option_to_ros_maps(tmp_path):
    from PIL import Image

    Image.fromarray(np.array([[0, 205, 254]], dtype=np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n")
    blocked = map_from_spec({"file": "m.yaml"}, tmp_path)
    free = map_from_spec({"file": "m.yaml", "unknown": "free", "origin": [5, 5]}, tmp_path)
    assert blocked.occupancy.tolist() == [[True, True, False]]
    assert free == GridMap([[True, False, False]], 0.5, (5.0, 5.0))
