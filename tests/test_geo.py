"""Frames through pyproj, checked against the former hand-written local frame."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

pytest.importorskip("pyproj", reason="optional dependency usvplan[geo] not installed")

from usvplan.errors import ParameterError
from usvplan.geo import (
    CrsFrame,
    LocalFrame,
    frame_for_box,
    frame_from_dict,
    utm_frame,
)

A, E2 = 6378137.0, 6.69437999014e-3


def former_local_frame(lat0, lon0, lat, lon):
    """The equirectangular frame usvplan.geo had before pyproj (radii of curvature at lat0)."""
    s = math.sin(math.radians(lat0))
    w = 1.0 - E2 * s * s
    m = A * (1.0 - E2) / w**1.5
    p = A / math.sqrt(w) * math.cos(math.radians(lat0))
    dlon = (np.asarray(lon) - lon0 + 180.0) % 360.0 - 180.0
    return np.radians(dlon) * p, np.radians(np.asarray(lat) - lat0) * m


@given(
    st.floats(-70, 70),
    st.floats(-180, 180),
    st.floats(-0.05, 0.05),
    st.floats(-0.05, 0.05),
)
def test_agrees_with_the_former_frame_near_the_reference(lat0, lon0, dlat, dlon):
    """Within 5 km the two frames agree to 1e-3 of the distance (+1 mm)."""
    lat, lon = np.array([lat0 + dlat]), np.array([lon0 + dlon])
    x, y = LocalFrame(lat0, lon0).to_local(lat, lon)
    fx, fy = former_local_frame(lat0, lon0, lat, lon)
    dist = math.hypot(fx[0], fy[0])
    assert math.hypot(x[0] - fx[0], y[0] - fy[0]) <= 1e-3 * dist + 1e-3


@given(st.floats(-80, 80), st.floats(-179, 179))
def test_utm_and_local_frame_measure_the_same_distance(lat, lon):
    """10 km east and north: UTM (scale 0.9996..1.001) and the local frame agree to 0.2 %."""
    if abs(lat) > 84:
        return
    local = LocalFrame(lat, lon)
    utm = utm_frame(lat, lon)
    pts = local.to_geodetic(np.array([0.0, 7000.0]), np.array([0.0, 7000.0]))
    ux, uy = utm.to_local(*pts)
    assert math.hypot(ux[1] - ux[0], uy[1] - uy[0]) == pytest.approx(7000 * math.sqrt(2), rel=2e-3)


def test_antimeridian_points_are_close_in_a_frame_centred_there():
    f = frame_for_box(-18.0, 179.0, -16.0, -179.0)
    x, y = f.to_local(np.array([-17.0, -17.0]), np.array([179.9, -179.9]))
    assert x[1] - x[0] == pytest.approx(0.2 * 111_320 * math.cos(math.radians(17)), rel=2e-3)
    lat, lon = f.to_geodetic(x, y)
    assert np.allclose(lon, [179.9, -179.9]) and np.allclose(lat, -17.0)


def test_auto_projection_and_round_trip_through_dicts():
    assert isinstance(frame_for_box(0, 0, 1, 1), LocalFrame)
    wide = frame_for_box(-60, -80, 60, 20)
    assert wide.to_dict()["type"] == "eqc"
    for frame in (LocalFrame(1.0, 2.0), utm_frame(-33.9, 151.2), wide):
        back = frame_from_dict(frame.to_dict())
        assert back.crs == frame.crs
    with pytest.raises(ParameterError, match="projection"):
        frame_for_box(0, 0, 1, 1, "lcc")
    with pytest.raises(ParameterError, match="not a projected CRS"):
        CrsFrame("EPSG:4326").to_local(np.array([0.0]), np.array([0.0]))
