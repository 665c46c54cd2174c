"""ROS map_server YAML + PGM/PNG: semantics as map_server, round trips, malformed files."""

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

from usvplan.errors import MapFormatError, ParameterError
from usvplan.maps import GridMap
from usvplan.maps.formats.rosmap import read_ros_map, write_ros_map

grids = arrays(bool, st.tuples(st.integers(1, 10), st.integers(1, 10)))
coords = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@settings(max_examples=50, deadline=None)
@given(
    grids,
    st.floats(1e-4, 1e4, allow_nan=False, allow_infinity=False),
    st.tuples(coords, coords),
    st.sampled_from(["pgm", "png"]),
)
def test_round_trip_keeps_grid_resolution_and_origin(occ, resolution, origin, image_format):
    grid = GridMap(occ, resolution, origin)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "m.yaml"
        write_ros_map(grid, path, image_format=image_format)
        assert read_ros_map(path) == grid
        pixels = np.asarray(Image.open(path.with_suffix(f".{image_format}")))
        np.testing.assert_array_equal(pixels, np.where(occ[::-1], 0, 254))
        meta = yaml.safe_load(path.read_text())
        assert meta["image"] == f"m.{image_format}" and meta["mode"] == "trinary"


def write_map(folder, pixels, **keys):
    """A YAML + image pair with the given pixel array (top row first) and YAML keys."""
    meta = {"image": "m.pgm", "resolution": 0.5, "origin": [1.0, -2.0, 0.0], **keys}
    image = folder / meta["image"]
    Image.fromarray(np.asarray(pixels)).save(image)
    path = folder / "m.yaml"
    path.write_text(yaml.safe_dump(meta))
    return path


def test_trinary_thresholds_like_map_server(tmp_path):
    # p = (255 - v)/255: v=0 -> 1.0 occupied; 89 -> 0.651 occupied (> 0.65); 90 -> 0.647 unknown;
    # 205 -> 0.196 unknown (not < 0.196); 206 -> 0.192 free; 254 -> free
    pixels = np.array([[0, 89, 90, 205, 206, 254]], dtype=np.uint8)
    path = write_map(tmp_path, pixels, occupied_thresh=0.65, free_thresh=0.196)
    assert read_ros_map(path).occupancy.astype(int).tolist() == [[1, 1, 1, 1, 0, 0]]
    free = read_ros_map(path, unknown="free")
    assert free.occupancy.astype(int).tolist() == [[1, 1, 0, 0, 0, 0]]
    assert free.resolution == 0.5 and free.origin == (1.0, -2.0)


def test_negate_inverts_the_shade(tmp_path):
    path = write_map(tmp_path, np.array([[0, 128, 255]], dtype=np.uint8), negate=1)
    assert read_ros_map(path).occupancy.astype(int).tolist() == [[0, 1, 1]]
    assert read_ros_map(path, unknown="free").occupancy.astype(int).tolist() == [[0, 0, 1]]


def test_defaults_when_keys_are_absent(tmp_path):
    # default free_thresh 0.196 and occupied_thresh 0.65
    path = write_map(tmp_path, np.array([[205, 206, 89]], dtype=np.uint8))
    assert read_ros_map(path, unknown="free").occupancy.astype(int).tolist() == [[0, 0, 1]]
    assert read_ros_map(path).occupancy.astype(int).tolist() == [[1, 0, 1]]


def test_rows_are_top_down(tmp_path):
    pixels = np.full((3, 2), 254, dtype=np.uint8)
    pixels[0, 1] = 0  # image row 0 (top), column 1
    grid = read_ros_map(write_map(tmp_path, pixels))
    assert not grid.is_free((1, 2)) and grid.occupancy.sum() == 1


def test_scale_mode_and_transparent_pixels(tmp_path):
    rgba = np.zeros((1, 3, 4), dtype=np.uint8)
    rgba[0, :, :3] = [[254, 254, 254], [0, 0, 0], [254, 254, 254]]
    rgba[0, :, 3] = [255, 255, 0]  # the last pixel is fully transparent
    path = write_map(tmp_path, rgba, image="m.png", mode="scale")
    assert read_ros_map(path).occupancy.astype(int).tolist() == [[0, 1, 1]]
    assert read_ros_map(path, unknown="free").occupancy.astype(int).tolist() == [[0, 1, 0]]


def test_colour_pixels_use_luminance(tmp_path):
    rgb = np.array([[[255, 0, 0], [0, 255, 0], [255, 255, 255]]], dtype=np.uint8)
    # luminance: red 76 -> p 0.70 occupied; green 150 -> p 0.41 unknown; white free
    path = write_map(tmp_path, rgb, image="m.png")
    assert read_ros_map(path, unknown="free").occupancy.astype(int).tolist() == [[1, 0, 0]]
    assert read_ros_map(path).occupancy.astype(int).tolist() == [[1, 1, 0]]


def test_raw_mode_reads_percent_values(tmp_path):
    pixels = np.array([[0, 19, 50, 66, 100, 101, 255]], dtype=np.uint8)
    path = write_map(tmp_path, pixels, mode="raw", free_thresh=0.2, occupied_thresh=0.65)
    assert read_ros_map(path, unknown="free").occupancy.astype(int).tolist() == [
        [0, 0, 0, 1, 1, 0, 0]
    ]
    assert read_ros_map(path).occupancy.astype(int).tolist() == [[0, 0, 1, 1, 1, 1, 1]]


def test_pgm_with_comment_lines_and_16_bit(tmp_path):
    (tmp_path / "c.pgm").write_bytes(
        b"P5\n# CREATOR: test\n3 1\n# more\n255\n" + bytes([0, 205, 254])
    )
    (tmp_path / "w.pgm").write_bytes(
        b"P5\n3 1\n65535\n" + np.array([0, 52685, 65278], dtype=">u2").tobytes()
    )
    for image in ("c.pgm", "w.pgm"):
        (tmp_path / "m.yaml").write_text(f"image: {image}\nresolution: 1\norigin: [0, 0, 0]\n")
        assert read_ros_map(tmp_path / "m.yaml").occupancy.astype(int).tolist() == [[1, 1, 0]]


def test_image_path_is_relative_to_the_yaml(tmp_path):
    sub = tmp_path / "maps"
    sub.mkdir()
    write_map(sub, np.array([[0, 254]], dtype=np.uint8))
    assert read_ros_map(sub / "m.yaml").occupancy.sum() == 1


GOOD = "image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"
MALFORMED = {
    "bad yaml": ("image: m.pgm\nresolution: [0.5\norigin: [0, 0, 0]\n", 3, "bad YAML"),
    "not a mapping": ("- image\n- m.pgm\n", 1, "expected a YAML mapping"),
    "missing image key": ("resolution: 0.5\norigin: [0, 0, 0]\n", None, "missing key 'image'"),
    "missing image file": ("image: nope.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n", 1, "not found"),
    "nan resolution": (GOOD.replace("0.5", ".nan"), 2, "resolution must be a number in"),
    "negative resolution": (GOOD.replace("0.5", "-0.5"), 2, "resolution must be a number in"),
    "zero resolution": (GOOD.replace("0.5", "0"), 2, "resolution must be a number in"),
    "text resolution": (GOOD.replace("0.5", "fine"), 2, "resolution must be a number in"),
    "short origin": (GOOD.replace("[0, 0, 0]", "[0]"), 3, "origin must be"),
    "nan origin": (GOOD.replace("[0, 0, 0]", "[.nan, 0, 0]"), 3, "finite numbers"),
    "rotated": (GOOD.replace("[0, 0, 0]", "[0, 0, 0.3]"), 3, "yaw 0.3 rad is not supported"),
    "threshold above 1": (
        GOOD + "occupied_thresh: 1.5\n",
        4,
        r"occupied_thresh must be .* \[0, 1\]",
    ),
    "negative threshold": (GOOD + "free_thresh: -0.1\n", 4, "free_thresh must be"),
    "crossed thresholds": (GOOD + "free_thresh: 0.7\n", 4, "above occupied_thresh"),
    "bad negate": (GOOD + "negate: 2\n", 4, "negate must be 0 or 1"),
    "bad mode": (GOOD + "mode: binary\n", 4, "mode must be one of"),
}


@pytest.mark.parametrize("case", MALFORMED)
def test_malformed_yaml_names_file_and_line(tmp_path, case):
    text, line, words = MALFORMED[case]
    Image.fromarray(np.zeros((2, 2), dtype=np.uint8)).save(tmp_path / "m.pgm")
    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(MapFormatError, match=words) as info:
        read_ros_map(path)
    assert info.value.line == line
    assert str(info.value).startswith(f"{path}:{line}: " if line else f"{path}: ")


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (b"P5\n4 4\n255\n" + bytes(5), "truncated or corrupt image"),
        (b"this is not a picture", "not an image"),
        (b"", "not an image"),
    ],
)
def test_broken_image_names_the_image(tmp_path, content, words):
    (tmp_path / "m.pgm").write_bytes(content)
    (tmp_path / "m.yaml").write_text(GOOD)
    with pytest.raises(MapFormatError, match=words) as info:
        read_ros_map(tmp_path / "m.yaml")
    assert str(tmp_path / "m.pgm") in str(info.value)


def test_bad_unknown_option(tmp_path):
    path = write_map(tmp_path, np.zeros((1, 1), dtype=np.uint8))
    with pytest.raises(ParameterError, match="unknown must be one of"):
        read_ros_map(path, unknown="maybe")


def test_written_yaml_is_map_server_yaml(tmp_path):
    write_ros_map(GridMap([[True, False]], 0.05, (-10.0, 2.5)), tmp_path / "out.yaml")
    meta = yaml.safe_load((tmp_path / "out.yaml").read_text())
    assert meta == {
        "image": "out.pgm",
        "mode": "trinary",
        "resolution": 0.05,
        "origin": [-10.0, 2.5, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.25,
    }
    assert (tmp_path / "out.pgm").read_bytes().startswith(b"P5")
    assert math.isclose(meta["resolution"], 0.05)


def test_exponents_without_a_dot_are_numbers(tmp_path):
    # YAML 1.1 (PyYAML) reads 5e-2 as a string; map_server (yaml-cpp) as a number
    Image.fromarray(np.zeros((1, 2), dtype=np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 5e-2\norigin: [1e3, -2e1, 0]\n")
    grid = read_ros_map(tmp_path / "m.yaml")
    assert grid.resolution == 0.05 and grid.origin == (1000.0, -20.0)


def test_empty_yaml(tmp_path):
    (tmp_path / "m.yaml").write_text("")
    with pytest.raises(MapFormatError, match="empty YAML file") as info:
        read_ros_map(tmp_path / "m.yaml")
    assert info.value.line == 1


def test_deeply_nested_yaml_is_a_map_format_error(tmp_path):
    path = tmp_path / "deep.yaml"
    path.write_text("image: " + "[" * 20000)
    with pytest.raises(MapFormatError, match="nested too deeply"):
        read_ros_map(path)


def test_no_image_is_left_when_the_yaml_cannot_be_written(tmp_path):
    (tmp_path / "m.yaml").mkdir()
    with pytest.raises(IsADirectoryError):
        write_ros_map(GridMap([[True, False]]), tmp_path / "m.yaml")
    assert not (tmp_path / "m.pgm").exists()
    (tmp_path / "n.pgm").write_bytes(b"old")
    (tmp_path / "n.yaml").mkdir()
    with pytest.raises(IsADirectoryError):
        write_ros_map(GridMap([[True, False]]), tmp_path / "n.yaml")
    assert (tmp_path / "n.pgm").read_bytes() == b"old"  # checked before anything is written
