"""Geodetic positions <-> a map's metric frame, through pyproj.

A geo-referenced map's world frame is a projected coordinate reference system (CRS)
in metres. Every frame here is a thin use of ``pyproj`` (optional dependency
``usvplan[geo]``, imported when a frame first transforms):

- :class:`LocalFrame` — a transverse Mercator centred on ``(lat0, lon0)`` with scale 1
  and no false easting/northing, so the reference point is ``(0, 0)``; over a
  harbour or a strait (tens of km) its scale error is below 1e-5;
- :func:`utm_frame` — the UTM zone of a position (EPSG 326xx north, 327xx south);
- :func:`cylindrical_frame` — an equidistant cylindrical projection centred on a
  longitude, for ocean-wide grids (east-west distances stretch by ``1/cos(lat)``).

:data:`PROJECTIONS` builds them by name, :func:`frame_for_box` picks one for a
latitude/longitude box, and :func:`frame_from_dict` reads back what
:meth:`GeoFrame.to_dict` wrote (``.geo.json`` side files, ROS YAML ``geo_frame``).
Longitudes wrap: a frame centred near the antimeridian maps 179.9 E and 179.9 W to
points 22 km apart, not 40 000 km.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from usvplan.errors import ParameterError, UsvplanError

__all__ = [
    "PROJECTIONS",
    "CrsFrame",
    "GeoFrame",
    "LocalFrame",
    "cylindrical_frame",
    "frame_for_box",
    "frame_from_dict",
    "utm_frame",
    "wrap_lon",
]


def wrap_lon(lon: np.ndarray | float) -> np.ndarray:
    """Longitude(s) [deg] wrapped to ``[-180, 180)``.

    >>> wrap_lon(np.array([181.0, -180.0, 540.0])).tolist()
    [-179.0, -180.0, -180.0]
    """
    return (np.asarray(lon, dtype=float) + 180.0) % 360.0 - 180.0


@functools.lru_cache(maxsize=64)
def _transformers(crs: str) -> tuple[Any, Any]:
    try:
        import pyproj
    except ImportError:  # pragma: no cover - depends on the installation
        raise UsvplanError("geo-referenced maps need pyproj: pip install 'usvplan[geo]'") from None
    try:
        target = pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError as exc:
        raise ParameterError(f"crs: not a coordinate reference system {crs!r}: {exc}") from None
    if not target.is_projected:
        raise ParameterError(f"crs: {crs!r} is not a projected CRS in metres")
    forward = pyproj.Transformer.from_crs("EPSG:4326", target, always_xy=True)
    backward = pyproj.Transformer.from_crs(target, "EPSG:4326", always_xy=True)
    return forward, backward


class GeoFrame:
    """A map's world frame: a projected CRS [m]; subclasses say which one.

    Subclasses provide :attr:`crs` (any string ``pyproj.CRS.from_user_input`` reads)
    and :meth:`to_dict`.
    """

    @property
    def crs(self) -> str:
        """The projected CRS (PROJ string, ``EPSG:n`` or WKT)."""
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        """A JSON/YAML-ready description that :func:`frame_from_dict` reads back."""
        raise NotImplementedError

    def to_local(self, lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """East and north coordinates [m] of geodetic positions [deg] (WGS-84)."""
        forward, _ = _transformers(self.crs)
        x, y = forward.transform(wrap_lon(lon), np.asarray(lat, dtype=float))
        return np.asarray(x, dtype=float), np.asarray(y, dtype=float)

    def to_geodetic(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inverse of :meth:`to_local`: latitude and longitude [deg], lon in [-180, 180]."""
        _, backward = _transformers(self.crs)
        lon, lat = backward.transform(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return np.asarray(lat, dtype=float), np.asarray(lon, dtype=float)


def _reference(lat0: object, lon0: object, lat_limit: float = 89.0) -> tuple[float, float]:
    try:
        lat, lon = float(lat0), float(lon0)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        lat = lon = math.nan
    if not (-lat_limit <= lat <= lat_limit) or not (-180.0 <= lon <= 180.0):
        raise UsvplanError(f"reference ({lat0!r}, {lon0!r}) is not a valid lat/lon")
    return lat, lon


@dataclasses.dataclass(frozen=True)
class LocalFrame(GeoFrame):
    """Local east-north frame [m]: transverse Mercator about ``(lat0, lon0)`` [deg].

    Examples
    --------
    >>> f = LocalFrame(40.0, -74.0)
    >>> x, y = f.to_local(np.array([40.0, 40.01]), np.array([-74.0, -73.99]))
    >>> np.round(x, 1).tolist(), np.round(y, 1).tolist()
    ([0.0, 853.8], [0.0, 1110.4])
    >>> lat, lon = f.to_geodetic(x, y)
    >>> np.allclose(lat, [40.0, 40.01]) and np.allclose(lon, [-74.0, -73.99])
    True
    """

    lat0: float
    lon0: float

    def __post_init__(self) -> None:
        lat0, lon0 = _reference(self.lat0, self.lon0)
        object.__setattr__(self, "lat0", lat0)
        object.__setattr__(self, "lon0", lon0)

    @property
    def crs(self) -> str:
        """PROJ string of the transverse Mercator."""
        return (
            f"+proj=tmerc +lat_0={self.lat0!r} +lon_0={self.lon0!r} +k=1 +x_0=0 +y_0=0 "
            "+ellps=WGS84 +units=m +no_defs"
        )

    def to_dict(self) -> dict[str, Any]:
        """``{"type": "tmerc", "lat0": ..., "lon0": ..., "crs": ...}``."""
        return {"type": "tmerc", "lat0": self.lat0, "lon0": self.lon0, "crs": self.crs}


@dataclasses.dataclass(frozen=True)
class CrsFrame(GeoFrame):
    """A frame given by any projected CRS (``"EPSG:32610"``, a PROJ string, WKT).

    >>> f = CrsFrame("EPSG:32610")
    >>> x, y = f.to_local(np.array([37.8199]), np.array([-122.4783]))
    >>> round(float(x[0])), round(float(y[0]))
    (545916, 4185961)
    """

    crs_text: str
    kind: str = "crs"

    def __post_init__(self) -> None:
        if not isinstance(self.crs_text, str) or not self.crs_text.strip():
            raise ParameterError(f"crs: expected a non-empty string, got {self.crs_text!r}")

    @property
    def crs(self) -> str:
        """The CRS as given."""
        return self.crs_text

    def to_dict(self) -> dict[str, Any]:
        """``{"type": kind, "crs": ...}``."""
        return {"type": self.kind, "crs": self.crs_text}


def utm_frame(lat: float, lon: float) -> CrsFrame:
    """The UTM zone of ``(lat, lon)`` [deg] (WGS-84; EPSG 326zz north, 327zz south).

    >>> utm_frame(37.8, -122.5).crs, utm_frame(-33.9, 151.2).crs
    ('EPSG:32610', 'EPSG:32756')
    """
    lat, lon = _reference(lat, lon, lat_limit=84.0)
    zone = int((float(wrap_lon(lon)) + 180.0) // 6.0) + 1
    return CrsFrame(f"EPSG:{(32600 if lat >= 0 else 32700) + zone}", kind="utm")


def cylindrical_frame(lat: float, lon: float) -> CrsFrame:
    """Equidistant cylindrical projection centred on longitude ``lon`` [deg].

    North-south distances are true, east-west ones are stretched by ``1/cos(lat)``:
    for ocean-wide grids, where no conformal local frame exists. ``lat`` is unused
    (kept so every :data:`PROJECTIONS` entry has the same signature).
    """
    _, lon = _reference(lat, lon)
    return CrsFrame(
        f"+proj=eqc +lat_ts=0 +lat_0=0 +lon_0={lon!r} +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs",
        kind="eqc",
    )


PROJECTIONS: dict[str, Callable[[float, float], GeoFrame]] = {
    "tmerc": LocalFrame,
    "utm": utm_frame,
    "eqc": cylindrical_frame,
}
"""Frame builders by name, each called with the centre ``(lat, lon)`` [deg] of the area."""

LOCAL_SPAN_DEG = 20.0
"""Widest box [deg of longitude] that ``projection="auto"`` maps on a local transverse
Mercator (scale error < 1.6 % at its edges); wider boxes get ``"eqc"``."""


def frame_for_box(
    south: float, west: float, north: float, east: float, projection: str = "auto"
) -> GeoFrame:
    """The frame of a latitude/longitude box [deg] (``west > east`` crosses 180°).

    ``projection`` is a :data:`PROJECTIONS` name or ``"auto"``: a local transverse
    Mercator up to :data:`LOCAL_SPAN_DEG` of longitude, else equidistant cylindrical.

    >>> frame_for_box(37.4, -122.6, 38.0, -122.0)
    LocalFrame(lat0=37.7, lon0=-122.3)
    >>> frame_for_box(-20.0, 179.0, -16.0, -179.0).lon0  # across the antimeridian
    -180.0
    """
    span = (east - west) % 360.0
    centre_lon = float(wrap_lon(west + 0.5 * span))
    centre_lat = 0.5 * (south + north)
    if projection == "auto":
        projection = "tmerc" if span <= LOCAL_SPAN_DEG else "eqc"
    if projection not in PROJECTIONS:
        raise ParameterError(
            f"projection: unknown {projection!r} (known: auto, {', '.join(PROJECTIONS)})"
        )
    return PROJECTIONS[projection](centre_lat, centre_lon)


def frame_from_dict(data: Mapping[str, Any], where: str = "geo_frame") -> GeoFrame:
    """The frame :meth:`GeoFrame.to_dict` described.

    >>> frame_from_dict(LocalFrame(40.0, -74.0).to_dict())
    LocalFrame(lat0=40.0, lon0=-74.0)
    >>> frame_from_dict({"type": "utm", "crs": "EPSG:32610"}).crs
    'EPSG:32610'
    """
    if not isinstance(data, Mapping):
        raise ParameterError(f"{where}: expected a mapping with 'type', got {data!r}")
    kind = data.get("type")
    if kind == "tmerc":
        return LocalFrame(data.get("lat0"), data.get("lon0"))  # type: ignore[arg-type]
    if "crs" not in data:
        raise ParameterError(f"{where}.crs: missing")
    return CrsFrame(str(data["crs"]), kind=str(kind or "crs"))
