"""A real S-57 ENC cell (GDAL's test cell 1B5X02NE.000) through ``usvplan chart``.

Ground truth: GDAL's own S-57 test (``autotest/ogr/ogr_s57.py``) for what the cell
holds; shapely areas of the polygons pyogrio reads, projected with the saved frame,
for which cells the map blocks.
"""

from pathlib import Path

import numpy as np
import pytest

pyogrio = pytest.importorskip("pyogrio", reason="optional dependency usvplan[geo] not installed")
shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")

from usvplan.cli.main import main  # noqa: E402
from usvplan.maps.chart import read_chart  # noqa: E402
from usvplan.maps.georef import load_frame  # noqa: E402
from usvplan.maps.io import load_map  # noqa: E402

CELL = Path(__file__).parent.parent / "data" / "s57" / "1B5X02NE.000"

# from GDAL's autotest/ogr/ogr_s57.py: (layer, features)
GDAL_LAYERS = [("DSID", 1), ("COALNE", 1), ("DEPARE", 4), ("DEPCNT", 4), ("LNDARE", 1),
               ("LNDELV", 2), ("SBDARE", 2), ("SLCONS", 1), ("SLOTOP", 1), ("SOUNDG", 2),
               ("M_COVR", 1), ("M_NSYS", 1), ("M_QUAL", 1)]  # fmt: skip
GDAL_M_QUAL = (
    "POLYGON ((60.976834 -32.49534,60.976834 -32.49762,60.976834 -32.498666,"
    "60.97869 -32.498666,60.979426 -32.498666,60.982152 -32.498666,60.983166 -32.498666,"
    "60.983166 -32.497558,60.983166 -32.49477,60.983166 -32.4935,60.981468 -32.4935,"
    "60.980298 -32.4935,60.979474 -32.4935,60.979016 -32.4935,60.976834 -32.4935,"
    "60.976834 -32.494426,60.976834 -32.494698,60.976834 -32.49534))"
)
GDAL_COALNE = (
    "LINESTRING (60.976834 -32.494426,60.977182 -32.494538,60.977424 -32.494774,"
    "60.977748 -32.49504,60.977916 -32.495472,60.97793 -32.495818,60.977944 -32.496178,"
    "60.978044 -32.496476,60.978002 -32.497038,60.978002 -32.497266,60.978058 -32.497494,"
    "60.978128 -32.497732,60.97827 -32.497948,60.979102 -32.498486,60.979426 -32.498666)"
)


def layer(name, columns=()):
    _, _, wkb, fields = pyogrio.raw.read(CELL, layer=name, columns=list(columns))
    return shapely.from_wkb(wkb), fields


def test_the_cell_reads_as_gdal_s_own_test_expects():
    layers = [(str(n), pyogrio.read_info(CELL, layer=str(n), force_feature_count=True)["features"])
              for n, _ in pyogrio.list_layers(CELL)]  # fmt: skip
    assert layers == GDAL_LAYERS
    m_qual, _ = layer("M_QUAL")
    coalne, _ = layer("COALNE")
    assert shapely.equals_exact(m_qual[0], shapely.from_wkt(GDAL_M_QUAL), tolerance=1e-9)
    assert shapely.equals_exact(coalne[0], shapely.from_wkt(GDAL_COALNE), tolerance=1e-9)
    _, (drval1,) = layer("DEPARE", ["DRVAL1"])
    assert sorted(drval1.tolist()) == [-5.0, 0.0, 2.0, 5.0]


def test_read_chart_takes_lndare_and_depare():
    chart = read_chart(CELL)
    assert len(chart.land) == 1 and len(chart.depth_areas) == 4
    assert sorted(chart.drval1.tolist()) == [-5.0, 0.0, 2.0, 5.0]


def cell_fractions(grid, geoms):
    """Fraction of each cell's area inside the union of ``geoms`` (grid's frame)."""
    union = shapely.union_all(geoms)
    ny, nx = grid.occupancy.shape
    r, (x0, y0) = grid.resolution, grid.origin
    xs, ys = np.meshgrid(x0 + r * np.arange(nx), y0 + r * np.arange(ny))
    boxes = shapely.box(xs, ys, xs + r, ys + r)
    return shapely.area(shapely.intersection(boxes, union)) / (r * r)


def sample_fractions(grid, geoms, k=4):
    """Fraction of each cell's ``k x k`` sub-cell centres inside the union of ``geoms``."""
    union = shapely.union_all(geoms)
    ny, nx = grid.occupancy.shape
    r, (x0, y0) = grid.resolution, grid.origin
    sub = (np.arange(k) + 0.5) * r / k
    xs = x0 + (r * np.arange(nx)[:, None] + sub).ravel()
    ys = y0 + (r * np.arange(ny)[:, None] + sub).ravel()
    gx, gy = np.meshgrid(xs, ys)
    inside = shapely.contains_xy(union, gx, gy)
    return inside.reshape(ny, k, nx, k).mean(axis=(1, 3))


def projected(geoms, frame):
    def to_local(coords):
        return np.column_stack(frame.to_local(coords[:, 1], coords[:, 0]))

    return [shapely.transform(g, to_local) for g in geoms]


@pytest.mark.parametrize("min_depth", [None, 3.0])
def test_usvplan_chart_rasterises_the_cell(tmp_path, capsys, min_depth):
    out = tmp_path / "cell.yaml"
    args = ["chart", str(CELL), "--out", str(out), "--resolution", "10"]
    assert main(args + (["--min-depth", str(min_depth)] if min_depth else [])) == 0
    assert "60 x 58 cells" in capsys.readouterr().out
    grid, frame = load_map(out), load_frame(out)
    land, _ = layer("LNDARE")
    depth, (drval1,) = layer("DEPARE", ["DRVAL1"])
    blocked = list(land)
    if min_depth is not None:
        blocked += [g for g, v in zip(depth, drval1, strict=True) if not v >= min_depth]
    fraction = cell_fractions(grid, projected(blocked, frame))
    expected = fraction > 0  # any part of the cell blocked
    if min_depth is not None:  # and cells no more than half covered (4 x 4 samples)
        covered = sample_fractions(grid, projected([*land, *depth], frame))
        expected |= covered <= 0.5
    assert np.array_equal(grid.occupancy, expected)
    # exact counts, from shapely's areas above: land 570 cells of 3480; with 3 m of
    # draught only the 5-10 m depth area in the north-east stays navigable
    assert int(expected.sum()) == (570 if min_depth is None else 3375)
