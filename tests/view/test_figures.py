"""The run figures (usvplan.viz.sim_plots, viz._scene): zoom, closest approaches, GIF frames."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from PIL import Image

from usvplan.maps.grid import GridMap
from usvplan.viz.scene import Scene
from usvplan.viz.sim_plots import animation_rows


def test_view_box_is_the_map_when_the_route_fills_it(harbour_result):
    scene = Scene(harbour_result)
    assert scene.box == scene.extent == (0.0, 31.0, 0.0, 16.0)


def test_view_box_zooms_on_the_route_of_a_large_map(harbour_result):
    sc = harbour_result.scenario
    big = GridMap(np.zeros((1000, 1000), dtype=bool), resolution=1.0, origin=(-400.0, -500.0))
    result = dataclasses.replace(harbour_result, scenario=dataclasses.replace(sc, grid=big))
    x0, x1, y0, y1 = Scene(result).box
    xy = np.column_stack([result.trace["x"], result.trace["y"]])
    assert x0 < xy[:, 0].min() and xy[:, 0].max() < x1 and y0 < xy[:, 1].min()
    assert xy[:, 1].max() < y1 and (x1 - x0) < 60 and (y1 - y0) < 60  # not 1000 m


def test_closest_approaches_are_the_trace_minimum(harbour_result):
    scene = Scene(harbour_result)
    gaps = scene.gaps[scene.cpa, np.arange(len(scene.cpa))]
    moving = harbour_result.trace["dist_moving"]
    assert gaps.min() == pytest.approx(moving.min(), abs=1e-9)
    assert scene.names == ["Ferry One", "buoy"] and scene.vessel == [True, False]


def test_animation_rows_follow_the_run(harbour_result):
    rows = animation_rows(harbour_result)
    n = len(harbour_result.trace["t"])
    assert rows[0] == 0 and rows[-1] == n - 1 and len(rows) <= 151
    assert int(np.argmin(harbour_result.trace["dist_moving"])) in rows
    # at most one instant per control period (0.2 s; the trace is at 0.1 s)
    assert np.diff(harbour_result.trace["t"][rows]).min() >= 0.1 - 1e-9


@pytest.mark.parametrize("folder", ["harbour_run", "harbour_geo_run"])
def test_fig14_is_written(folder, request):
    image = Image.open(request.getfixturevalue(folder) / "fig14.png")
    assert image.format == "PNG" and image.size[0] > 800
