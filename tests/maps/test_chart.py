"""Vector charts written with pyogrio (GeoPackage, GeoJSON, Shapefile) to grids."""

import numpy as np
import pytest

pyogrio = pytest.importorskip("pyogrio", reason="optional dependency usvplan[geo] not installed")
shapely = pytest.importorskip("shapely", reason="optional dependency usvplan[geo] not installed")

from usvplan.cli.main import main  # noqa: E402
from usvplan.errors import MapFormatError  # noqa: E402
from usvplan.maps.chart import chart_grid, read_chart  # noqa: E402
from usvplan.maps.georef import load_frame  # noqa: E402
from usvplan.maps.io import load_map  # noqa: E402

# A 2 km x 2 km harbour at 43.3 N 5.35 E (lon/lat boxes): land in the west third,
# a dredged channel (12 m) through shallows (1.5 m) in the east, deep water between.
LON0, LAT0, D = 5.35, 43.3, 0.009
LAND = shapely.box(LON0, LAT0, LON0 + D, LAT0 + 2 * D)
DEEP = shapely.box(LON0 + D, LAT0, LON0 + 2 * D, LAT0 + 2 * D)
SHALLOW = shapely.box(LON0 + 2 * D, LAT0, LON0 + 3 * D, LAT0 + 2 * D).difference(
    shapely.box(LON0 + 2 * D, LAT0 + 0.8 * D, LON0 + 3 * D, LAT0 + 1.2 * D)
)
CHANNEL = shapely.box(LON0 + 2 * D, LAT0 + 0.8 * D, LON0 + 3 * D, LAT0 + 1.2 * D)


def write_layer(path, layer, geoms, drval1=None, crs="EPSG:4326", driver=None):
    geometry = np.array(shapely.to_wkb(geoms), dtype=object)
    fields, data = ([], []) if drval1 is None else (["DRVAL1"], [np.asarray(drval1, float)])
    options = dict(layer=layer, crs=crs, geometry_type="Unknown", driver=driver)
    pyogrio.raw.write(
        path, geometry=geometry, field_data=data, fields=fields, append=path.exists(), **options
    )


def harbour_gpkg(tmp_path):
    path = tmp_path / "harbour.gpkg"
    write_layer(path, "LNDARE", [LAND])
    write_layer(path, "DEPARE", [DEEP, SHALLOW], drval1=[20.0, 1.5])
    write_layer(path, "DRGARE", [CHANNEL], drval1=[12.0])
    return path


def cell_at(grid, frame, lon, lat):
    x, y = frame.to_local(np.array([lat]), np.array([lon]))
    return tuple(int(v) for v in grid.world_to_cell(np.array([[x[0], y[0]]]))[0])


def test_geopackage_layers_and_min_depth(tmp_path):
    chart = read_chart(harbour_gpkg(tmp_path))
    assert len(chart.land) == 1 and len(chart.depth_areas) == 3
    assert sorted(chart.drval1.tolist()) == [1.5, 12.0, 20.0]
    ships, frame = chart_grid(chart, 25.0, min_depth=3.0)
    boats, _ = chart_grid(chart, 25.0, min_depth=1.0)
    land_only, _ = chart_grid(chart, 25.0)
    probes = {
        "land": (LON0 + 0.5 * D, LAT0 + D),
        "deep": (LON0 + 1.5 * D, LAT0 + D),
        "shallows": (LON0 + 2.5 * D, LAT0 + 0.4 * D),
        "channel": (LON0 + 2.5 * D, LAT0 + D),
    }
    free = {k: ships.is_free(cell_at(ships, frame, *v)) for k, v in probes.items()}
    assert free == {"land": False, "deep": True, "shallows": False, "channel": True}
    assert boats.is_free(cell_at(boats, frame, *probes["shallows"]))
    assert land_only.is_free(cell_at(land_only, frame, *probes["shallows"]))
    assert not land_only.is_free(cell_at(land_only, frame, *probes["land"]))
    # area of the blocked cells ~ area of land + shallows (any-part rule: a rim more)
    area = ships.occupancy.sum() * 25.0**2
    x, y = frame.to_local(np.array([LAT0, LAT0 + 2 * D]), np.array([LON0, LON0 + 3 * D]))
    exact = (x[1] - x[0]) * (y[1] - y[0]) * (1 / 3 + 1 / 3 * 0.8)
    assert exact <= area <= exact * 1.25


def test_single_layer_files_in_a_projected_crs(tmp_path):
    from pyproj import Transformer

    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32631", always_xy=True)
    utm = shapely.transform(LAND, lambda c: np.column_stack(to_utm.transform(*c.T)))
    geojson, shp = tmp_path / "land.geojson", tmp_path / "depth.shp"
    write_layer(geojson, "land", [utm], crs="EPSG:32631", driver="GeoJSON")
    write_layer(shp, "depth", [DEEP, SHALLOW], drval1=[20.0, 1.5], driver="ESRI Shapefile")
    land = read_chart(geojson)
    assert len(land.land) == 1 and not land.depth_areas
    assert shapely.hausdorff_distance(land.land[0], LAND) < 1e-7  # back in lon/lat
    depth = read_chart(shp)
    assert depth.drval1.tolist() == [20.0, 1.5] and not depth.land


def test_cli_chart_writes_a_georeferenced_map(tmp_path, capsys):
    out = tmp_path / "harbour.yaml"
    chart = harbour_gpkg(tmp_path)
    assert (
        main(["chart", str(chart), "--out", str(out), "--resolution", "25", "--min-depth", "3"])
        == 0
    )
    assert "3 depth areas" in capsys.readouterr().out
    grid, frame = load_map(out), load_frame(out)
    assert not grid.is_free(cell_at(grid, frame, LON0 + 2.5 * D, LAT0 + 0.4 * D))
    (tmp_path / "junk.gpkg").write_bytes(b"not a chart")
    assert main(["chart", str(tmp_path / "junk.gpkg"), "--out", str(tmp_path / "j.yaml")]) == 2
    assert main(["chart", str(tmp_path / "none.gpkg"), "--out", str(tmp_path / "n.yaml")]) == 2
    assert not (tmp_path / "j.yaml").exists()


def test_unknown_layers_are_refused(tmp_path):
    path = tmp_path / "other.gpkg"
    write_layer(path, "BUILDINGS", [LAND])
    write_layer(path, "ROADS", [DEEP])
    with pytest.raises(MapFormatError, match="no chart layer"):
        read_chart(path)
