"""AIS vessel reports -> tracks in a local metric frame -> moving-obstacle specs.

Reads the MarineCadastre / US Coast Guard CSV layout (``MMSI, BaseDateTime, LAT,
LON, SOG, COG, Heading, VesselName, ..., Length, Width, ...``). Speeds are
converted from knots to m/s and courses from the marine convention (clockwise from
north, degrees) to the library's heading ``psi`` (counter-clockwise from east,
radians): ``psi = pi/2 - COG`` (SPEC section 7). The "not available" sentinels
(SOG 102.3, COG >= 360, Heading 511) become NaN.

Positions are projected to the scenario's world frame with
:class:`usvplan.geo.LocalFrame`.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import os
from collections.abc import Iterable, Sequence
from datetime import UTC, datetime

import numpy as np

from usvplan._atomic import check_source
from usvplan.errors import TrafficFormatError
from usvplan.geo import LocalFrame
from usvplan.limits import check_file_size

__all__ = ["KNOT", "VesselTrack", "read_marinecadastre", "tracks_to_obstacles"]

KNOT = 1852.0 / 3600.0
"""One knot [m/s]."""

_REQUIRED = ("MMSI", "BaseDateTime", "LAT", "LON", "SOG", "COG")
MAX_MMSI = 999_999_999
"""An MMSI has nine digits."""
MAX_HULL_M = 1022.0
"""Largest AIS hull dimension [m]: bow + stern (or port + starboard) fields of 511 m each."""


@dataclasses.dataclass(frozen=True, eq=False)
class VesselTrack:
    """One vessel's reports, sorted by time, duplicates removed.

    Attributes
    ----------
    mmsi : int
    name : str
    length, width : float
        Hull dimensions [m]; NaN when not reported.
    time : numpy.ndarray
        UTC POSIX time of each report [s].
    lat, lon : numpy.ndarray
        Position [deg].
    speed : numpy.ndarray
        Speed over ground [m/s] (NaN where not available).
    course : numpy.ndarray
        Course over ground as a heading ``psi`` [rad], CCW from east (NaN where n/a).
    """

    mmsi: int
    name: str
    length: float
    width: float
    time: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    speed: np.ndarray
    course: np.ndarray

    @property
    def max_speed(self) -> float:
        """Largest reported speed over ground [m/s] (0 if none is available)."""
        finite = self.speed[np.isfinite(self.speed)]
        return float(finite.max()) if len(finite) else 0.0


def _number(text: str, path: object, line: int, column: str) -> float:
    """The field as a float; empty or ``nan`` = not available (NaN); ``inf`` is refused."""
    try:
        value = float(text) if text.strip() != "" else math.nan
    except ValueError:
        raise TrafficFormatError(
            f"{path}:{line}: {column} is not a number: {text[:40]!r}"
        ) from None
    if math.isinf(value):
        raise TrafficFormatError(f"{path}:{line}: {column} must be finite, got {text[:40]!r}")
    return value


def _hull(text: str, path: object, line: int, column: str) -> float:
    """A hull dimension [m]: NaN when not reported (empty or 0), else in (0, MAX_HULL_M]."""
    value = _number(text, path, line, column)
    if value == 0.0:  # AIS: 0 = not available
        return math.nan
    if not (math.isnan(value) or 0.0 < value <= MAX_HULL_M):
        raise TrafficFormatError(
            f"{path}:{line}: {column} must be in (0, {MAX_HULL_M:g}] m (MAX_HULL_M: two AIS "
            f"fields of 511 m), got {text[:40]!r}"
        )
    return value


def _utc_seconds(text: str, path: object, line: int) -> float:
    try:
        stamp = datetime.fromisoformat(text.strip())
    except ValueError:
        raise TrafficFormatError(f"{path}:{line}: BaseDateTime is not ISO 8601: {text!r}") from None
    if stamp.tzinfo is None:
        stamp = stamp.replace(tzinfo=UTC)  # MarineCadastre times are UTC
    return stamp.timestamp()


def read_marinecadastre(path: str | os.PathLike[str]) -> list[VesselTrack]:
    """Read a MarineCadastre AIS CSV into one :class:`VesselTrack` per MMSI.

    Tracks are ordered by MMSI; within a track, reports by time, and a report
    repeating an earlier timestamp is dropped (the first one is kept).

    Raises
    ------
    TrafficFormatError
        Missing or repeated columns, unparsable or infinite numbers or times,
        positions, MMSI or hull dimensions out of range; the message names the
        file and the line.
    ParameterError
        ``path`` is not a regular file (a FIFO or device would block or never end).
    """
    check_source(path)
    check_file_size(path, "MAX_TRAFFIC_BYTES", TrafficFormatError)  # before a byte is read
    try:
        rows, names = _read_rows(path)
    except UnicodeDecodeError as exc:
        raise TrafficFormatError(
            f"{path}: not a UTF-8 text file (byte {exc.start}): expected a MarineCadastre CSV"
        ) from None
    except csv.Error as exc:  # not a ValueError: would escape the CLI's error handling
        raise TrafficFormatError(f"{path}: malformed CSV: {exc}") from None
    tracks = []
    for mmsi in sorted(rows):
        data = np.array(sorted(rows[mmsi], key=lambda r: r[0]))
        keep = np.r_[True, np.diff(data[:, 0]) > 0]
        data = data[keep]
        name, length, width = names[mmsi]
        course = np.arctan2(np.sin(data[:, 4]), np.cos(data[:, 4]))  # wrap to (-pi, pi]
        tracks.append(
            VesselTrack(
                mmsi=mmsi,
                name=name,
                length=length,
                width=width,
                time=data[:, 0],
                lat=data[:, 1],
                lon=data[:, 2],
                speed=data[:, 3],
                course=course,
            )
        )
    return tracks


def _read_rows(
    path: str | os.PathLike[str],
) -> tuple[dict[int, list[tuple[float, ...]]], dict[int, tuple[str, float, float]]]:
    """Per MMSI, the reports ``(t, lat, lon, speed, course)`` and ``(name, length, width)``."""
    rows: dict[int, list[tuple[float, ...]]] = {}
    names: dict[int, tuple[str, float, float]] = {}
    with open(path, newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        header = list(reader.fieldnames or [])
        twice = sorted({c for c in header if header.count(c) > 1})
        if twice:  # DictReader would silently keep the last of them
            raise TrafficFormatError(
                f"{path}:1: column(s) {', '.join(map(repr, twice))} given more than once"
            )
        missing = [c for c in _REQUIRED if c not in header]
        if missing:
            raise TrafficFormatError(f"{path}:1: missing column(s) {', '.join(missing)}")
        for line, row in enumerate(reader, start=2):
            if None in row.values() or None in row:
                raise TrafficFormatError(f"{path}:{line}: wrong number of fields")
            try:
                mmsi = int(row["MMSI"])
            except ValueError:
                raise TrafficFormatError(f"{path}:{line}: MMSI is not an integer") from None
            if not 0 < mmsi <= MAX_MMSI:
                raise TrafficFormatError(
                    f"{path}:{line}: MMSI must be in [1, {MAX_MMSI}] (nine digits), "
                    f"got {row['MMSI'][:40]!r}"
                )
            t = _utc_seconds(row["BaseDateTime"], path, line)
            lat = _number(row["LAT"], path, line, "LAT")
            lon = _number(row["LON"], path, line, "LON")
            if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
                raise TrafficFormatError(
                    f"{path}:{line}: position ({lat}, {lon}) out of range "
                    "(LAT in [-90, 90], LON in [-180, 180] degrees)"
                )
            sog = _number(row["SOG"], path, line, "SOG")
            cog = _number(row["COG"], path, line, "COG")
            speed = math.nan if not (0.0 <= sog < 102.2) else sog * KNOT
            course = math.nan if not (0.0 <= cog < 360.0) else math.pi / 2 - math.radians(cog)
            rows.setdefault(mmsi, []).append((t, lat, lon, speed, course))
            if mmsi not in names:
                length = _hull(row.get("Length") or "", path, line, "Length")
                width = _hull(row.get("Width") or "", path, line, "Width")
                names[mmsi] = ((row.get("VesselName") or "").strip(), length, width)
    return rows, names


def tracks_to_obstacles(
    tracks: Iterable[VesselTrack],
    frame: LocalFrame,
    *,
    t0: float | None = None,
    min_speed: float = 0.0,
    default_radius: float = 10.0,
    margin: float = 0.0,
    bounds: Sequence[float] | None = None,
) -> list[dict]:
    """Turn tracks into scenario obstacle specs ``{"radius", "trajectory": [[t, x, y], ...]}``.

    Parameters
    ----------
    tracks : iterable of VesselTrack
    frame : LocalFrame
        Projection to the scenario's world frame [m].
    t0 : float, optional
        UTC POSIX time [s] that becomes scenario time 0; default the earliest report.
    min_speed : float
        Tracks whose largest speed over ground is below this [m/s] are left out
        (moored vessels); 0 keeps every vessel.
    default_radius : float
        Radius [m] of a vessel whose length and width are not reported.
    margin : float
        Added to every radius [m].
    bounds : (xmin, ymin, xmax, ymax), optional
        Keep only tracks with at least one report inside this box [m].

    Returns
    -------
    list of dict
        ``name`` = MMSI and vessel name; radius = half the larger hull dimension
        (a circle covering the hull when the position is its centre) plus
        ``margin``; a ship whose length is reported is ``kind: vessel`` with its
        ``length`` and, when reported, its ``beam`` (the AIS width) [m], so the
        COLREGs critic and the encounter log treat it as a vessel. A vessel
        reported once stays put: its trajectory repeats the one sample 1 s later.
    """
    tracks = list(tracks)
    if not tracks:
        return []
    if t0 is None:
        t0 = min(float(tr.time[0]) for tr in tracks)
    out = []
    for tr in tracks:
        if tr.max_speed < min_speed:
            continue
        x, y = frame.to_local(tr.lat, tr.lon)
        if bounds is not None:
            xmin, ymin, xmax, ymax = bounds
            if not np.any((x >= xmin) & (x <= xmax) & (y >= ymin) & (y <= ymax)):
                continue
        size = np.nanmax([tr.length, tr.width]) if np.isfinite([tr.length, tr.width]).any() else 0
        radius = (0.5 * float(size) if size > 0 else default_radius) + margin
        t = tr.time - t0
        samples = np.c_[t, x, y]
        if len(samples) == 1:
            samples = np.vstack([samples, samples + np.array([1.0, 0.0, 0.0])])
        label = f"MMSI {tr.mmsi} {tr.name}".strip()
        spec = {"name": label, "radius": round(radius, 3)}
        if np.isfinite(tr.length) and tr.length > 0:  # a ship with its hull (docs/colregs.md)
            spec.update(kind="vessel", length=round(float(tr.length), 3))
            if np.isfinite(tr.width) and 0 < tr.width:
                spec["beam"] = round(float(tr.width), 3)
        out.append({**spec, "trajectory": np.round(samples, 3).tolist()})
    return out
