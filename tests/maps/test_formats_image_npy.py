"""Plain images and .npy arrays: round trips, thresholds, transparency, malformed files."""

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

from usvplan.errors import MapFormatError, ParameterError
from usvplan.maps import GridMap
from usvplan.maps.formats.image import read_image, write_image
from usvplan.maps.formats.npy import read_npy, write_npy

grids = arrays(bool, st.tuples(st.integers(1, 10), st.integers(1, 10)))


@settings(max_examples=40, deadline=None)
@given(grids, st.sampled_from([".png", ".pgm", ".bmp", ".tif", ".gif"]))
def test_image_round_trip(occ, suffix):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"m{suffix}"
        write_image(GridMap(occ), path)
        np.testing.assert_array_equal(
            np.asarray(Image.open(path).convert("L")), np.where(occ[::-1], 0, 255)
        )
        assert read_image(path) == GridMap(occ)


@settings(max_examples=40, deadline=None)
@given(grids)
def test_npy_round_trip_stores_the_array_as_is(occ):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "m.npy"
        write_npy(GridMap(occ), path)
        np.testing.assert_array_equal(np.load(path), occ)  # no flip: row index = y
        assert read_npy(path) == GridMap(occ)


def test_threshold_is_a_fraction_of_full_scale(tmp_path):
    path = tmp_path / "g.png"
    Image.fromarray(np.array([[0, 63, 64, 127, 128, 255]], dtype=np.uint8)).save(path)
    assert read_image(path).occupancy.astype(int).tolist() == [[1, 1, 1, 1, 0, 0]]
    assert read_image(path, threshold=0.25).occupancy.astype(int).tolist() == [[1, 1, 0, 0, 0, 0]]
    assert read_image(path, threshold=0.0).occupancy.sum() == 0
    assert read_image(path, threshold=1.0).occupancy.sum() == 5


def test_colour_luminance_palette_and_1bit(tmp_path):
    rgb = np.array([[[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]]], dtype=np.uint8)
    Image.fromarray(rgb).save(tmp_path / "c.png")  # luminance 76, 150, 29, 255
    assert read_image(tmp_path / "c.png").occupancy.astype(int).tolist() == [[1, 0, 1, 0]]
    Image.fromarray(rgb).convert("P").save(tmp_path / "p.png")
    assert read_image(tmp_path / "p.png").occupancy.astype(int).tolist() == [[1, 0, 1, 0]]
    Image.fromarray(np.array([[0, 255]], dtype=np.uint8)).convert("1").save(tmp_path / "b.png")
    assert read_image(tmp_path / "b.png").occupancy.astype(int).tolist() == [[1, 0]]


def test_transparent_pixels_are_unknown(tmp_path):
    rgba = np.zeros((2, 1, 4), dtype=np.uint8)
    rgba[:, 0, :3] = 255
    rgba[:, 0, 3] = [0, 255]  # top pixel transparent white, bottom opaque white
    Image.fromarray(rgba).save(tmp_path / "a.png")
    assert read_image(tmp_path / "a.png").occupancy.astype(int).tolist() == [[0], [1]]
    assert read_image(tmp_path / "a.png", unknown="free").occupancy.sum() == 0


def test_sixteen_bit_png(tmp_path):
    Image.fromarray(np.array([[0, 30000, 40000, 65535]], dtype=np.uint16)).save(tmp_path / "w.png")
    assert read_image(tmp_path / "w.png").occupancy.astype(int).tolist() == [[1, 1, 0, 0]]


def test_image_y_flip_on_a_known_pixel(tmp_path):
    pixels = np.full((4, 3), 255, dtype=np.uint8)
    pixels[0, 2] = 0  # image column 2, row 0 (top)
    Image.fromarray(pixels).save(tmp_path / "k.png")
    grid = read_image(tmp_path / "k.png")
    assert not grid.is_free((2, 3)) and grid.occupancy.sum() == 1


@pytest.mark.parametrize("threshold", [-0.1, 1.5, float("nan"), "dark"])
def test_threshold_out_of_range(tmp_path, threshold):
    Image.fromarray(np.zeros((1, 1), dtype=np.uint8)).save(tmp_path / "g.png")
    with pytest.raises(ParameterError, match=r"threshold must be a number in \[0, 1\]"):
        read_image(tmp_path / "g.png", threshold=threshold)


@pytest.mark.parametrize(
    ("content", "words"),
    [(b"\x89PNG\r\n\x1a\n" + bytes(30), "(corrupt|not an image)"), (b"text", "not an image")],
)
def test_broken_images(tmp_path, content, words):
    path = tmp_path / "bad.png"
    path.write_bytes(content)
    with pytest.raises(MapFormatError, match=words) as info:
        read_image(path)
    assert str(path) in str(info.value)


def test_truncated_png_names_the_file(tmp_path):
    good = tmp_path / "g.png"
    Image.fromarray(np.random.default_rng(1).integers(0, 255, (40, 40), dtype=np.uint8)).save(good)
    path = tmp_path / "t.png"
    path.write_bytes(good.read_bytes()[:-60])
    with pytest.raises(MapFormatError, match="truncated or corrupt") as info:
        read_image(path)
    assert str(path) in str(info.value)


def test_float_image_outside_full_scale_names_the_pixel(tmp_path):
    Image.fromarray(np.array([[0.0, 0.5], [2.0, 1.0]], dtype=np.float32)).save(tmp_path / "f.tif")
    with pytest.raises(MapFormatError, match="outside") as info:
        read_image(tmp_path / "f.tif")
    assert info.value.pixel == (0, 1) and "pixel (col 0, row 1)" in str(info.value)


def test_jpeg_is_never_written(tmp_path):
    with pytest.raises(MapFormatError, match="lossy"):
        write_image(GridMap([[True]]), tmp_path / "m.jpg")
    assert not (tmp_path / "m.jpg").exists()


NPY_BAD = {
    "3-D": (np.zeros((2, 2, 2), dtype=bool), "2-D"),
    "1-D": (np.zeros(3, dtype=bool), "2-D"),
    "empty": (np.zeros((0, 3), dtype=bool), "empty map"),
    "value 2": (np.array([[0, 1], [2, 0]]), r"element \[y=1, x=0\] is 2"),
    "nan": (np.array([[0.0, np.nan]]), r"element \[y=0, x=1\]"),
    "strings": (np.array([["a", "b"]]), "dtype"),
}


@pytest.mark.parametrize("case", NPY_BAD)
def test_malformed_npy(tmp_path, case):
    array, words = NPY_BAD[case]
    path = tmp_path / "bad.npy"
    np.save(path, array)
    with pytest.raises(MapFormatError, match=words) as info:
        read_npy(path)
    assert str(path) in str(info.value)


def test_npy_pickles_and_garbage_are_refused(tmp_path):
    np.save(tmp_path / "o.npy", np.array([[None, 1]], dtype=object), allow_pickle=True)
    (tmp_path / "g.npy").write_bytes(b"not numpy")
    for name in ("o.npy", "g.npy"):
        with pytest.raises(MapFormatError, match=r"not a readable \.npy"):
            read_npy(tmp_path / name)


def test_npy_accepts_0_1_numbers(tmp_path):
    np.save(tmp_path / "i.npy", np.array([[0, 1], [1, 0]], dtype=np.uint8))
    assert read_npy(tmp_path / "i.npy").occupancy.tolist() == [[False, True], [True, False]]


def test_png_cut_after_its_pixel_data_is_refused(tmp_path):
    """Pillow decodes a PNG without its IEND chunk; the loader verifies the chunks."""
    good = tmp_path / "g.png"
    Image.fromarray(np.zeros((30, 30), dtype=np.uint8)).save(good)
    data = good.read_bytes()
    assert data[-12:] == b"\x00\x00\x00\x00IEND\xaeB`\x82"
    (tmp_path / "t.png").write_bytes(data[:-12])
    with pytest.raises(MapFormatError, match="truncated or corrupt"):
        read_image(tmp_path / "t.png")


def test_image_beyond_pillows_bomb_limit_is_a_map_format_error(tmp_path):
    path = tmp_path / "huge.pgm"
    path.write_bytes(b"P5\n100000 100000\n255\n\x00\x00")  # 10^10 pixels claimed
    with pytest.raises(MapFormatError, match="too large") as info:
        read_image(path)
    assert str(path) in str(info.value)


def test_npy_with_a_damaged_header_is_a_map_format_error(tmp_path):
    """np.load's header parser raises tokenize.TokenError here (found by fuzzing)."""
    np.save(tmp_path / "g.npy", np.zeros((2, 2), dtype=bool))
    data = bytearray((tmp_path / "g.npy").read_bytes())
    data[18] = ord("(")  # inside the header dict: an unclosed bracket
    (tmp_path / "d.npy").write_bytes(bytes(data))
    with pytest.raises(MapFormatError, match=r"not a readable \.npy"):
        read_npy(tmp_path / "d.npy")
