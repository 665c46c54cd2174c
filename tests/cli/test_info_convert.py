"""`usvplan info` and `usvplan convert`: figures against an independent count, errors."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from usvplan.cli.main import main
from usvplan.maps import GridMap
from usvplan.maps.io import load_map, save_map


def run_cli(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def four_connected_region_sizes(blocked):
    """Sizes of the 4-connected free regions, as components of the cell graph.

    scipy.sparse.csgraph on an explicit edge list: independent of the
    ``ndimage.label`` that ``GridMap.free_regions`` uses.
    """
    free = ~blocked
    index = np.arange(free.size).reshape(free.shape)
    right = free[:, :-1] & free[:, 1:]
    up = free[:-1, :] & free[1:, :]
    rows = np.r_[index[:, :-1][right], index[:-1, :][up]]
    cols = np.r_[index[:, 1:][right], index[1:, :][up]]
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(free.size, free.size))
    _, labels = connected_components(graph, directed=False)
    return np.unique(labels[free.ravel()], return_counts=True)[1]


def test_region_oracle_on_a_hand_drawn_grid():
    blocked = np.array([[0, 1, 0, 0], [1, 1, 0, 1], [0, 1, 1, 0]], bool)  # 4 regions
    assert sorted(four_connected_region_sizes(blocked).tolist()) == [1, 1, 1, 3]


def expected_figures(blocked_topdown):
    sizes = four_connected_region_sizes(blocked_topdown)
    regions = len(sizes)
    return {
        "height": blocked_topdown.shape[0],
        "width": blocked_topdown.shape[1],
        "free_cells": int((~blocked_topdown).sum()),
        "blocked_cells": int(blocked_topdown.sum()),
        "regions": int(regions),
        "largest_region_cells": int(sizes.max()) if regions else 0,
    }


def test_info_json_on_every_shared_map(capsys, shared_data, independent_blocked, shared_map_name):
    path = shared_data / shared_map_name
    status, out, err = run_cli(capsys, "info", path, "--json")
    assert status == 0 and err == ""
    info = json.loads(out)
    for key, value in expected_figures(independent_blocked(path)).items():
        assert info[key] == value, key
    assert info["cells"] == info["width"] * info["height"]
    assert info["free_fraction"] == pytest.approx(info["free_cells"] / info["cells"], abs=1e-15)
    assert info["region_connectivity"] == 4
    ext = info["extent_m"]
    assert ext["x_max"] - ext["x_min"] == pytest.approx(info["width"] * info["resolution_m"])


def test_info_text_on_every_shared_map(capsys, shared_data, independent_blocked, shared_map_name):
    path = shared_data / shared_map_name
    status, out, _ = run_cli(capsys, "info", path)
    assert status == 0
    fig = expected_figures(independent_blocked(path))
    lines = dict(line.split(":", 1) for line in out.splitlines())
    assert lines["size"].strip() == f"{fig['width']} x {fig['height']} cells (W x H)"
    share = 100 * fig["free_cells"] / (fig["width"] * fig["height"])
    assert lines["free"].strip() == f"{fig['free_cells']} cells ({share:.2f} %)"
    assert lines["blocked"].strip() == f"{fig['blocked_cells']} cells"
    assert lines["regions"].strip().startswith(f"{fig['regions']} connected water regions")
    assert "4-connected" in lines["regions"]
    assert lines["largest"].strip().startswith(f"{fig['largest_region_cells']} cells")


def test_info_figures_of_a_known_map(capsys, tmp_path):
    (tmp_path / "g.txt").write_text("..#.\n..#.\n####\n...#\n")
    status, out, _ = run_cli(
        capsys, "info", tmp_path / "g.txt", "--resolution", "0.5", "--origin", "2,3"
    )
    assert status == 0
    assert out.splitlines() == [
        f"file:        {tmp_path / 'g.txt'} (text: text grid, '#'/'.' or '1'/'0')",
        "size:        4 x 4 cells (W x H)",
        "resolution:  0.5 m/cell",
        "origin:      (2, 3) m (lower-left corner of cell (0, 0))",
        "extent:      x 2 .. 4 m, y 3 .. 5 m (2 m x 2 m)",
        "free:        9 cells (56.25 %)",
        "blocked:     7 cells",
        "regions:     3 connected water regions (4-connected: moves without corner cutting)",
        "largest:     4 cells (44.44 % of the free cells)",
    ]


def test_info_diagonal_water_is_two_regions(capsys, tmp_path):
    (tmp_path / "d.txt").write_text(".#\n#.\n")
    _, out, _ = run_cli(capsys, "info", tmp_path / "d.txt", "--json")
    assert json.loads(out)["regions"] == 2


SOURCES = [".map", ".yaml", ".png", ".txt", ".npy"]
TARGETS = [".map", ".yaml", ".png", ".pgm", ".txt", ".npy", ".bmp"]


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("target", TARGETS)
def test_convert_between_all_formats(capsys, tmp_path, source, target):
    occ = np.random.default_rng(3).random((7, 11)) < 0.3
    save_map(GridMap(occ), tmp_path / f"in{source}")
    out = tmp_path / f"out{target}"
    status, stdout, err = run_cli(capsys, "convert", tmp_path / f"in{source}", out)
    assert status == 0 and err == ""
    assert stdout.startswith(f"wrote {out} (") and "11 x 7 cells" in stdout
    np.testing.assert_array_equal(load_map(out).occupancy, occ)
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temporary files


def test_convert_keeps_or_sets_geometry(capsys, tmp_path):
    save_map(GridMap([[True, False]], 0.05, (-10.0, 2.0)), tmp_path / "a.yaml")
    status, out, _ = run_cli(capsys, "convert", tmp_path / "a.yaml", tmp_path / "b.yaml")
    assert status == 0 and load_map(tmp_path / "b.yaml") == load_map(tmp_path / "a.yaml")
    _, out, _ = run_cli(capsys, "convert", tmp_path / "a.yaml", tmp_path / "b.map")
    assert "are not stored in this format" in out
    argv = ["convert", tmp_path / "b.map", tmp_path / "c.yaml", "--resolution", "25"]
    status, _, _ = run_cli(capsys, *argv, "--origin=-100.5,7")
    assert status == 0
    assert load_map(tmp_path / "c.yaml") == GridMap([[True, False]], 25.0, (-100.5, 7.0))


def test_convert_unknown_free(capsys, tmp_path):
    Image.fromarray(np.array([[0, 205, 254]], dtype=np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\n")
    run_cli(capsys, "convert", tmp_path / "m.yaml", tmp_path / "b.txt")
    run_cli(capsys, "convert", tmp_path / "m.yaml", tmp_path / "f.txt", "--unknown", "free")
    assert (tmp_path / "b.txt").read_text() == "##.\n"
    assert (tmp_path / "f.txt").read_text() == "#..\n"


def malformed_inputs(folder: Path) -> dict[str, list]:
    """argv (after the command) of inputs that must fail with one line and status 2."""
    (folder / "trunc.map").write_text("type octile\nheight 3\nwidth 2\nmap\n..\n")
    (folder / "header.map").write_text("type hex\nheight 1\nwidth 1\nmap\n.\n")
    (folder / "width.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n...\n")
    (folder / "empty.txt").write_text("")
    (folder / "chars.txt").write_text("..\n.q\n")
    (folder / "bad.yaml").write_text("image: [m.pgm\n")
    (folder / "noimg.yaml").write_text("image: gone.pgm\nresolution: 1\norigin: [0, 0, 0]\n")
    Image.fromarray(np.zeros((2, 2), dtype=np.uint8)).save(folder / "m.pgm")
    for name, res in (("nan", ".nan"), ("neg", "-0.1"), ("zero", "0")):
        (folder / f"{name}.yaml").write_text(
            f"image: m.pgm\nresolution: {res}\norigin: [0, 0, 0]\n"
        )
    (folder / "yaw.yaml").write_text("image: m.pgm\nresolution: 1\norigin: [0, 0, 1.5]\n")
    (folder / "thresh.yaml").write_text(
        "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nfree_thresh: 1.2\n"
    )
    (folder / "twice.yaml").write_text(
        "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nresolution: 2\n"
    )
    (folder / "trunc.pgm").write_bytes(b"P5\n# c\n5 5\n255\n" + bytes(3))
    (folder / "trunc.yaml").write_text("image: trunc.pgm\nresolution: 1\norigin: [0, 0, 0]\n")
    np.save(folder / "three.npy", np.zeros((2, 2, 2)))
    (folder / "notes.md").write_text("hello\n")
    ok = folder / "ok.txt"
    ok.write_text("..\n")
    return {
        "truncated map": [folder / "trunc.map"],
        "wrong header": [folder / "header.map"],
        "wrong width": [folder / "width.map"],
        "empty map": [folder / "empty.txt"],
        "bad character": [folder / "chars.txt"],
        "bad yaml": [folder / "bad.yaml"],
        "missing image": [folder / "noimg.yaml"],
        "nan resolution": [folder / "nan.yaml"],
        "negative resolution": [folder / "neg.yaml"],
        "zero resolution": [folder / "zero.yaml"],
        "rotated map": [folder / "yaw.yaml"],
        "threshold out of range": [folder / "thresh.yaml"],
        "key given twice": [folder / "twice.yaml"],
        "truncated image": [folder / "trunc.yaml"],
        "3-D npy": [folder / "three.npy"],
        "unknown extension": [folder / "notes.md"],
        "missing file": [folder / "absent.map"],
        "option of another format": [ok, "--unknown", "free"],
        "image threshold": [ok, "--format", "image", "--threshold", "2"],
        "bad origin": [ok, "--origin", "1;2"],
        "bad resolution option": [ok, "--resolution", "nan"],
    }


def test_malformed_inputs_give_one_line_and_status_2(capsys, tmp_path):
    cases = malformed_inputs(tmp_path)
    for name, argv in cases.items():
        for command in (["info"], ["convert"]):
            extra = [tmp_path / "out.map"] if command == ["convert"] else []
            args = [*command, argv[0], *extra, *argv[1:]]
            try:
                status = main([str(a) for a in args])
            except SystemExit as exc:  # argparse rejects some options itself
                status = exc.code
            out, err = capsys.readouterr()
            assert status == 2, (name, command)
            assert out == "", (name, command)
            assert err.count("\n") == 1 and err.endswith("\n"), (name, err)
            assert err.startswith("usvplan"), (name, err)
            assert "Traceback" not in err
    assert not (tmp_path / "out.map").exists()


def test_error_line_names_file_and_line(capsys, tmp_path):
    malformed_inputs(tmp_path)
    status, _, err = run_cli(capsys, "info", tmp_path / "width.map")
    assert status == 2
    where = tmp_path / "width.map"
    assert err == f"usvplan: error: {where}:6: row 1 has 3 characters, the header says width 2\n"
    status, _, err = run_cli(capsys, "info", tmp_path / "twice.yaml")
    assert status == 2 and err.startswith(f"usvplan: error: {tmp_path / 'twice.yaml'}:4: ")
    assert "duplicate key 'resolution'" in err


def usvplan_script():
    script = Path(sys.executable).with_name("usvplan")
    found = str(script) if script.exists() else shutil.which("usvplan")
    if found is None:
        pytest.skip("the usvplan console script is not installed (pip install -e .)")
    return found


def test_console_script_in_a_subprocess(tmp_path):
    script = usvplan_script()
    save_map(GridMap([[True, False, False]], 2.0, (1.0, 1.0)), tmp_path / "m.yaml")
    done = subprocess.run(
        [script, "info", str(tmp_path / "m.yaml"), "--json"], capture_output=True, text=True
    )
    assert done.returncode == 0 and done.stderr == ""
    assert json.loads(done.stdout)["free_cells"] == 2
    (tmp_path / "bad.map").write_text("type octile\nheight 9\n")
    done = subprocess.run(
        [script, "convert", str(tmp_path / "bad.map"), str(tmp_path / "o.txt")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.splitlines() == [
        f"usvplan: error: {tmp_path / 'bad.map'}:3: truncated header: no 'map' line "
        "(expected type/height/width/map)"
    ]


@pytest.mark.parametrize(("source", "out"), [("m.pgm", "m.yaml"), ("m.pgm", "m.pgm")])
def test_convert_never_overwrites_its_input(capsys, tmp_path, source, out):
    original = tmp_path / source
    Image.fromarray(np.array([[0, 120, 255]], dtype=np.uint8)).save(original)
    before = original.read_bytes()
    status, _, err = run_cli(capsys, "convert", original, tmp_path / out)
    assert status == 2 and "would overwrite the input" in err and err.count("\n") == 1
    assert original.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [source]
