"""Geodetic positions <-> a local metric frame, shared by coastlines and AIS traffic.

A scenario's world frame is east-north metres about a reference latitude and
longitude. :class:`LocalFrame` projects on the plane tangent there with the WGS-84
meridional and prime-vertical radii of curvature (equirectangular about the
reference): over a harbour or a strait (tens of km) the error stays well below an
AIS position's own accuracy (~10 m).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from usvplan.errors import UsvplanError

__all__ = ["LocalFrame"]

_WGS84_A = 6378137.0  # semi-major axis [m]
_WGS84_E2 = 6.69437999014e-3  # first eccentricity squared


@dataclasses.dataclass(frozen=True)
class LocalFrame:
    """Local east-north frame [m] tangent at ``(lat0, lon0)`` [deg].

    Examples
    --------
    >>> f = LocalFrame(40.0, -74.0)
    >>> x, y = f.to_local(np.array([40.0, 40.01]), np.array([-74.0, -73.99]))
    >>> np.round(x, 1).tolist(), np.round(y, 1).tolist()
    ([0.0, 853.9], [0.0, 1110.3])
    >>> lat, lon = f.to_geodetic(x, y)
    >>> np.allclose(lat, [40.0, 40.01]) and np.allclose(lon, [-74.0, -73.99])
    True
    """

    lat0: float
    lon0: float

    def __post_init__(self) -> None:
        try:
            lat0, lon0 = float(self.lat0), float(self.lon0)
        except (TypeError, ValueError):
            lat0 = lon0 = math.nan
        if not (-89.0 <= lat0 <= 89.0) or not (-180.0 <= lon0 <= 180.0):
            raise UsvplanError(f"reference ({self.lat0!r}, {self.lon0!r}) is not a valid lat/lon")
        object.__setattr__(self, "lat0", lat0)
        object.__setattr__(self, "lon0", lon0)

    @property
    def _radii(self) -> tuple[float, float]:
        s = math.sin(math.radians(self.lat0))
        w = 1.0 - _WGS84_E2 * s * s
        meridional = _WGS84_A * (1.0 - _WGS84_E2) / w**1.5
        prime_vertical = _WGS84_A / math.sqrt(w)
        return meridional, prime_vertical * math.cos(math.radians(self.lat0))

    def to_local(self, lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """East and north offsets [m] of geodetic positions [deg]."""
        m, p = self._radii
        dlon = (np.asarray(lon, float) - self.lon0 + 180.0) % 360.0 - 180.0
        return np.radians(dlon) * p, np.radians(np.asarray(lat, float) - self.lat0) * m

    def to_geodetic(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inverse of :meth:`to_local`: latitude and longitude [deg]."""
        m, p = self._radii
        return self.lat0 + np.degrees(np.asarray(y, float) / m), self.lon0 + np.degrees(
            np.asarray(x, float) / p
        )
