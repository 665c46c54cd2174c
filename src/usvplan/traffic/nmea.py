"""Raw AIS NMEA 0183 logs (AIVDM/AIVDO) -> :class:`~usvplan.traffic.ais.VesselTrack`.

Every sentence is parsed and decoded by ``pyais`` (multi-part messages assembled by
its stream reader, checksums checked, malformed sentences skipped); this module only
picks the fields and the time of each message. A single-part sentence whose message
type (its payload's first character) is none of those below is dropped before pyais
parses it (:func:`_unwanted`: base stations, binary and safety messages, long-range
reports make up much of a receiver's log):

* **time**, in this order: the NMEA 4 tag block's ``c:`` field (UNIX time; values
  above 1e11 are taken as milliseconds, which some receivers write), a Gatehouse
  ``$PGHP`` wrapper before the sentence, or a **time column** before the sentence on
  the same line (``2024-01-01T00:00:05Z,!AIVDM,...`` or ``1704067205.0 !AIVDM,...``:
  ISO 8601, UTC unless it says otherwise, or POSIX seconds). A multi-part message
  takes the time of its last line when it has no tag block.
* **positions** from message types 1, 2, 3 (class A), 18 and 19 (class B): latitude,
  longitude, speed over ground (knots -> m/s) and course over ground (marine degrees ->
  ``psi`` [rad], CCW from east); the "not available" values (lat 91, lon 181, SOG
  102.3, COG 360) are dropped or become NaN as in the CSV reader.
* **dimensions and name** from static reports, types 5 and 24 (and 19):
  length = ``to_bow + to_stern``, beam = ``to_port + to_starboard`` [m] (0 = unknown).

:func:`read_nmea` returns the same tracks as
:func:`usvplan.traffic.ais.read_marinecadastre`, so the rest of the pipeline
(:func:`~usvplan.traffic.ais.tracks_to_obstacles`) is shared.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterator
from datetime import UTC, datetime
from typing import NamedTuple

import numpy as np

from usvplan.errors import TrafficFormatError
from usvplan.limits import check_file_size
from usvplan.traffic.ais import KNOT, VesselTrack

__all__ = ["NmeaReport", "read_nmea", "read_nmea_reports"]

_POSITION_TYPES = {1, 2, 3, 18, 19}
_STATIC_TYPES = {5, 19, 24}
_MAX_LINES = 50_000_000
_SENTENCE_START = re.compile(rb"[!\\$]")


def _armored(kind: int) -> bytes:
    """The payload character of 6-bit value ``kind`` (AIS armoring: '0' + v, from 40
    on 8 later, 'X' to '_' skipped); a payload's first character is its message type."""
    return bytes([48 + kind + (8 if kind >= 40 else 0)])


# first payload characters of the message types read here: a single-part sentence
# starting otherwise (types 4, 8, 21, 27, ...) is dropped before pyais parses it
_WANTED_FIRST = frozenset(_armored(k) for k in _POSITION_TYPES | _STATIC_TYPES)


def _unwanted(sentence: bytes) -> bool:
    """``sentence`` (a tag block allowed before it) is an AIVDM/AIVDO sentence in one
    part whose message type this module ignores: dropping it changes nothing.

    Only single-part sentences are judged (a part of a multi-part message takes its
    type from the first part, and dropping one would change pyais's assembly);
    anything not plainly of this form is kept, for pyais to parse or skip.
    """
    if sentence[:1] == b"\\":  # a tag block: pyais reads it with its sentence only
        end = sentence.find(b"\\", 1)
        sentence = sentence[end + 1 :] if end > 0 else b""
    if sentence[:1] != b"!":
        return False
    fields = sentence.split(b",", 6)
    return len(fields) > 6 and fields[1] == b"1" and fields[5][:1] not in _WANTED_FIRST


class NmeaReport(NamedTuple):
    """One decoded position report."""

    line: int  #: 1-based line where the message ended
    time: float  #: UTC POSIX time [s], NaN if the log gives none
    msg_type: int
    mmsi: int
    lat: float  #: [deg]
    lon: float  #: [deg]
    sog_kn: float  #: speed over ground [kn] (NaN: not available)
    cog_deg: float  #: course over ground [deg, clockwise from north] (NaN: n/a)
    second: int  #: the report's own UTC second field (60 = not available)


def _parse_time(column: bytes, path: object, line: int) -> float:
    column = column.strip().rstrip(b",;").strip()
    try:
        return float(column)
    except ValueError:
        pass
    text = column.decode("ascii")
    try:
        stamp = datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise TrafficFormatError(
            f"{path}:{line}: time column is neither ISO 8601 nor POSIX seconds: {text!r}"
        ) from None
    return (stamp if stamp.tzinfo else stamp.replace(tzinfo=UTC)).timestamp()


def _tag_time(tb: object) -> float:
    """The receiver time of NMEA 4 tag block ``tb`` [s], NaN if it has none."""
    try:
        tb.init()
        value = tb.receiver_timestamp
    except Exception:  # a malformed tag block: pyais raises its own types
        return math.nan
    if value in (None, ""):
        return math.nan
    try:
        stamp = float(value)
    except ValueError:
        return math.nan
    return stamp / 1000.0 if stamp > 1e11 else stamp


def _wrapper_time(wrapper: object) -> float:
    """The time of Gatehouse wrapper ``wrapper`` [s], NaN if it has none."""
    stamp = getattr(wrapper, "timestamp", None)
    if not isinstance(stamp, datetime):
        return math.nan
    return (stamp if stamp.tzinfo else stamp.replace(tzinfo=UTC)).timestamp()


def _decoded(path: str | os.PathLike[str]) -> Iterator[tuple[int, float, object]]:
    """(line, time, decoded message) for every AIS message pyais assembles."""
    from pyais.stream import IterMessages

    state = {"line": 0, "time": math.nan}
    # a sentence right after a '$' line is kept: pyais hands a Gatehouse wrapper
    # ($PGHP) to the next sentence it reads, which must stay the same one
    after_dollar = False

    def lines() -> Iterator[bytes]:
        nonlocal after_dollar
        with open(path, "rb") as handle:
            for number, raw in enumerate(handle, start=1):
                if number > _MAX_LINES:
                    raise TrafficFormatError(f"{path}: more than {_MAX_LINES} lines (the limit)")
                if not raw.isascii():
                    raise TrafficFormatError(
                        f"{path}:{number}: not an ASCII NMEA line (expected AIVDM/AIVDO sentences)"
                    )
                text = raw.strip()
                if not text or text[:1] == b"#":
                    continue
                if text[:1] in b"!\\$":  # no time column (a one-byte test, no regex)
                    time, sentence = math.nan, text
                else:
                    start = _SENTENCE_START.search(text)  # the first '!', '\\' or '$'
                    if start is None:
                        continue  # no sentence on this line
                    time = _parse_time(text[: start.start()], path, number)
                    sentence = text[start.start() :]
                if not after_dollar and _unwanted(sentence):
                    continue  # after the time check: a bad time column is still an error
                after_dollar = sentence[:1] == b"$"
                state["line"], state["time"] = number, time
                yield sentence

    # IterMessages yields a message as soon as its last fragment is read, so `state`
    # then describes that last line.
    for message in IterMessages(lines()):
        try:
            decoded = message.decode()
        except Exception:  # pyais raises its own types for payloads it cannot decode
            continue
        t = math.nan
        if message.tag_block is not None:
            t = _tag_time(message.tag_block)
        if math.isnan(t) and message.wrapper_msg is not None:
            t = _wrapper_time(message.wrapper_msg)
        if math.isnan(t):
            t = state["time"]
        yield state["line"], t, decoded


_NUMBER = (int, float)


def _float(value: object) -> float:
    return float(value) if isinstance(value, _NUMBER) else math.nan


def read_nmea_reports(
    path: str | os.PathLike[str],
) -> tuple[list[NmeaReport], dict[int, tuple[str, float, float]]]:
    """Every position report of a NMEA log, in file order, and the static data.

    Returns
    -------
    reports : list of NmeaReport
        Types 1/2/3/18/19 with an available position.
    static : dict
        MMSI -> (name, length [m], beam [m]) from types 5/19/24 (NaN when unknown).

    Raises
    ------
    TrafficFormatError
        Not a text log, or an unreadable time column (file and line named).
    """
    reports: list[NmeaReport] = []
    static: dict[int, tuple[str, float, float]] = {}
    try:
        check_file_size(path, "MAX_NMEA_BYTES", TrafficFormatError)  # before a byte is read
        for line, t, msg in _decoded(path):
            kind = msg.msg_type
            if kind in _STATIC_TYPES:
                _merge_static(static, int(msg.mmsi or 0), msg)
            if kind not in _POSITION_TYPES:
                continue
            lat, lon = _float(msg.lat), _float(msg.lon)
            if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
                continue  # 91 / 181: position not available
            sog, cog = _float(msg.speed), _float(msg.course)
            reports.append(
                NmeaReport(
                    line=line,
                    time=t,
                    msg_type=int(kind),
                    mmsi=int(msg.mmsi or 0),
                    lat=lat,
                    lon=lon,
                    sog_kn=sog if 0.0 <= sog < 102.25 else math.nan,
                    cog_deg=cog if 0.0 <= cog < 360.0 else math.nan,
                    second=int(msg.second or 0),
                )
            )
    except OSError as exc:
        raise TrafficFormatError(f"{path}: cannot read: {exc.strerror}") from None
    return reports, static


def _merge_static(static: dict, mmsi: int, msg: object) -> None:
    name, length, beam = static.get(mmsi, ("", math.nan, math.nan))
    shipname = getattr(msg, "shipname", None)
    if isinstance(shipname, str) and shipname.strip():
        name = shipname.strip()
    bow, stern = getattr(msg, "to_bow", None), getattr(msg, "to_stern", None)
    port, starboard = getattr(msg, "to_port", None), getattr(msg, "to_starboard", None)
    if isinstance(bow, int) and isinstance(stern, int) and bow + stern > 0:
        length = float(bow + stern)
    if isinstance(port, int) and isinstance(starboard, int) and port + starboard > 0:
        beam = float(port + starboard)
    static[mmsi] = (name, length, beam)


def read_nmea(path: str | os.PathLike[str]) -> list[VesselTrack]:
    """Read an AIVDM/AIVDO log into one :class:`~usvplan.traffic.ais.VesselTrack` per MMSI.

    Tracks are ordered by MMSI, reports by time; a report repeating an earlier time
    of the same vessel is dropped (the first is kept), as are reports without a time.

    Raises
    ------
    TrafficFormatError
        The log has position reports but no time for any of them (give NMEA 4 tag
        blocks or a time column), or a malformed time column.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from pyais import encode_dict
    >>> from pyais.messages import TagBlock
    >>> (s,) = encode_dict({"msg_type": 1, "mmsi": 211000001, "lat": 54.0, "lon": 10.0,
    ...                     "speed": 10.0, "course": 90.0}, sentence_type="VDM")
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "log.nmea"
    >>> _ = p.write_text(f"\\\\{TagBlock.create(receiver_timestamp=1700000000).decode()}\\\\{s}\\n")
    >>> (tr,) = read_nmea(p)
    >>> tr.mmsi, tr.time.tolist(), round(float(tr.speed[0]), 4), round(float(tr.course[0]), 6)
    (211000001, [1700000000.0], 5.1444, 0.0)
    """
    reports, static = read_nmea_reports(path)
    timed = [r for r in reports if math.isfinite(r.time)]
    if reports and not timed:
        raise TrafficFormatError(
            f"{path}: {len(reports)} position reports but no timestamps: give NMEA 4 tag "
            "blocks (\\c:UNIX*hh\\) or a time column before each sentence"
        )
    by_mmsi: dict[int, list[NmeaReport]] = {}
    for r in timed:
        by_mmsi.setdefault(r.mmsi, []).append(r)
    tracks = []
    for mmsi in sorted(by_mmsi):
        rows = sorted(by_mmsi[mmsi], key=lambda r: r.time)  # stable: file order on ties
        t = np.array([r.time for r in rows])
        keep = np.r_[True, np.diff(t) > 0]
        rows = [r for r, k in zip(rows, keep, strict=True) if k]
        speed = np.array([r.sog_kn for r in rows]) * KNOT
        cog = np.array([r.cog_deg for r in rows])
        course = np.arctan2(
            np.sin(np.pi / 2 - np.radians(cog)), np.cos(np.pi / 2 - np.radians(cog))
        )
        name, length, beam = static.get(mmsi, ("", math.nan, math.nan))
        tracks.append(
            VesselTrack(
                mmsi=mmsi,
                name=name,
                length=length,
                width=beam,
                time=t[keep],
                lat=np.array([r.lat for r in rows]),
                lon=np.array([r.lon for r in rows]),
                speed=speed,
                course=course,
            )
        )
    return tracks
