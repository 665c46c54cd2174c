"""Marine conventions at the input/output edge: positions, compass courses, knots, miles.

Inside usvplan everything is SI (metres, seconds, radians, headings counter-clockwise
from east). A skipper types positions as ``33 51.0 S, 151 15.0 E``, courses clockwise
from north, speeds in knots and distances in nautical miles or cables; this module
reads and writes those, and nothing else.

Positions (:func:`parse_position`) accept decimal degrees with a sign (``-33.85,
151.25``) or a hemisphere letter before or after the number (``33.85S 151.25E``,
``S33.85, E151.25``), degrees and minutes (``33 51.0 S, 151 15.0 E``, ``33°51'S``)
and degrees, minutes and seconds (``33°51'30"S``). With letters the two parts may
come in either order (``151 15 E, 33 51 S``); without, latitude comes first.
Lengths (:func:`parse_length`) accept ``m``, ``km``, ``nm`` (international nautical
mile, 1852 m) and ``cable`` (a tenth of a nautical mile, 185.2 m); speeds
(:func:`parse_speed`) ``m/s``, ``kn`` (1852 m per hour) and ``km/h``.
"""

from __future__ import annotations

import math
import re

from usvplan.errors import ParameterError

__all__ = [
    "CABLE",
    "KNOT",
    "NAUTICAL_MILE",
    "compass_to_heading",
    "format_position",
    "heading_to_compass",
    "parse_length",
    "parse_position",
    "parse_speed",
]

NAUTICAL_MILE = 1852.0
"""The international nautical mile [m]."""

CABLE = NAUTICAL_MILE / 10.0
"""A cable [m]: a tenth of a nautical mile (the navigator's cable of chart work)."""

KNOT = NAUTICAL_MILE / 3600.0
"""One knot [m/s]."""

_LENGTH_UNITS = {"m": 1.0, "km": 1000.0, "nm": NAUTICAL_MILE, "nmi": NAUTICAL_MILE,
                 "cable": CABLE, "cables": CABLE}  # fmt: skip
_SPEED_UNITS = {"m/s": 1.0, "kn": KNOT, "kt": KNOT, "kts": KNOT, "knots": KNOT, "km/h": 1 / 3.6}

# one coordinate after its hemisphere letter and sign are taken off: degrees, then
# optionally minutes, then optionally seconds (each with its symbol or a space)
_DMS = re.compile(
    r"(?P<deg>\d+(?:\.\d*)?|\.\d+)\s*(?:°|º|d|deg)?\s*"
    r"(?:(?P<min>\d+(?:\.\d*)?|\.\d+)\s*(?:'|′|m|min)?\s*"
    r"(?:(?P<sec>\d+(?:\.\d*)?|\.\d+)\s*(?:\"|″|''|s|sec)?)?)?"
)
_SIGN = {"N": 1.0, "E": 1.0, "S": -1.0, "W": -1.0}


def _coordinate(text: str, whole: str) -> tuple[float, str]:
    """``(signed degrees, axis)`` of one coordinate; axis "lat", "lon" or "" (no letter)."""
    part = text.strip().upper()
    letter = ""
    if part[:1] in _SIGN:
        letter, part = part[0], part[1:].strip()
    elif part[-1:] in _SIGN:
        letter, part = part[-1], part[:-1].strip()
    sign = 1.0
    if part[:1] in "+-" and part:
        sign, part = (-1.0 if part[0] == "-" else 1.0), part[1:].strip()
        if letter and sign < 0:
            raise ParameterError(f"{whole!r}: a minus sign and a hemisphere letter in {text!r}")
    match = _DMS.fullmatch(part.lower())
    if not part or match is None:
        raise ParameterError(f"{whole!r}: {text.strip()!r} is not degrees [minutes [seconds]]")
    deg, minutes, seconds = (match.group(k) for k in ("deg", "min", "sec"))
    if minutes is not None and ("." in deg or float(minutes) >= 60.0):
        raise ParameterError(f"{whole!r}: in {text.strip()!r}, degrees before minutes are whole "
                             "and minutes are below 60")  # fmt: skip
    if seconds is not None and ("." in minutes or float(seconds) >= 60.0):
        raise ParameterError(f"{whole!r}: in {text.strip()!r}, minutes before seconds are whole "
                             "and seconds are below 60")  # fmt: skip
    value = float(deg)
    if minutes is not None:  # rounded to 1e-10 degree (10 micrometres): 51/60 reads 0.85
        value = round(value + float(minutes) / 60.0 + float(seconds or 0.0) / 3600.0, 10)
    if letter:
        sign = _SIGN[letter]
    return sign * value, {"N": "lat", "S": "lat", "E": "lon", "W": "lon"}.get(letter, "")


def _split_pair(text: str) -> list[str]:
    if text.count(",") == 1:
        return text.split(",")
    if "," not in text:  # "33°51'S 151°15'E": split after the first hemisphere letter
        parts = re.split(r"(?<=[NSEWnsew])\s+(?=\S)", text.strip(), maxsplit=1)
        if len(parts) == 2:
            return parts
        parts = re.split(r"\s+(?=[NSEWnsew])", text.strip(), maxsplit=1)  # "S33.8 E151.2"
        if len(parts) == 2 and parts[0][:1].upper() in _SIGN:
            return parts
    raise ParameterError(
        f"{text!r}: expected LAT,LON (e.g. -33.85,151.25 or 33 51.0 S, 151 15.0 E)"
    )


def parse_position(text: str) -> tuple[float, float]:
    """``(lat, lon)`` [deg] of a position as a skipper writes it.

    Raises :class:`~usvplan.errors.ParameterError` naming what is wrong: a latitude
    beyond 90 or a longitude beyond 180 (suggesting the swap when swapping the two
    numbers fits), two latitudes, unreadable parts.

    Examples
    --------
    >>> parse_position("-33.85,151.25")
    (-33.85, 151.25)
    >>> parse_position("33 51.0 S, 151 15.0 E")
    (-33.85, 151.25)
    >>> parse_position("151°15'E 33°51'S")
    (-33.85, 151.25)
    >>> parse_position("50°47'30\\"N, 1°6'W")
    (50.791667, -1.1)
    >>> try:
    ...     parse_position("151.25,-33.85")
    ... except ParameterError as exc:
    ...     print(exc)
    '151.25,-33.85': latitude 151.25 is beyond 90; did you mean -33.85,151.25 (latitude first)?
    """
    if not isinstance(text, str) or len(text) > 100:
        raise ParameterError(f"{str(text)[:100]!r}: expected LAT,LON as text of at most 100 "
                             "characters")  # fmt: skip
    (a, axis_a), (b, axis_b) = (_coordinate(p, text) for p in _split_pair(text))
    if axis_a and axis_a == axis_b:
        raise ParameterError(f"{text!r}: two {'latitudes' if axis_a == 'lat' else 'longitudes'}"
                             " (one N/S and one E/W)")  # fmt: skip
    if axis_a == "lon" or axis_b == "lat":
        a, b = b, a
    lettered = bool(axis_a or axis_b)
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ParameterError(f"{text!r}: not finite")
    if abs(a) > 90.0:
        hint = f"; did you mean {b:g},{a:g} (latitude first)?" if abs(b) <= 90 and not lettered \
            else ""  # fmt: skip
        raise ParameterError(f"{text!r}: latitude {a:g} is beyond 90{hint}")
    if abs(b) > 180.0:
        raise ParameterError(f"{text!r}: longitude {b:g} is beyond 180")
    return a, b


def format_position(lat: float, lon: float, digits: int = 3) -> str:
    """``(lat, lon)`` [deg] as degrees and decimal minutes with hemisphere letters.

    >>> format_position(-33.85, 151.25)
    "33°51.000'S 151°15.000'E"
    """

    def one(value: float, letters: str, width: int) -> str:
        value = float(value)
        minutes = round(abs(value) * 60.0, digits)
        deg, rest = divmod(minutes, 60.0)
        return f"{int(deg):0{width}d}°{rest:0{digits + 3}.{digits}f}'{letters[int(value < 0)]}"

    return f"{one(lat, 'NS', 2)} {one(lon, 'EW', 3)}"


def _quantity(text: object, units: dict[str, float], what: str, default_unit: str) -> float:
    if isinstance(text, bool):
        raise ParameterError(f"{what}: expected a number, got {text!r}")
    if isinstance(text, int | float):
        value, scale = float(text), 1.0
    else:
        match = re.fullmatch(r"\s*([-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S*)\s*",
                             str(text)[:60])  # fmt: skip
        unit = match.group(2).lower() if match else ""
        if match is None or (unit and unit not in units):
            raise ParameterError(f"{what}: expected a number with a unit ({', '.join(units)}; "
                                 f"none: {default_unit}), got {str(text)[:60]!r}")  # fmt: skip
        value, scale = float(match.group(1)), units[unit] if unit else 1.0
    if not math.isfinite(value):
        raise ParameterError(f"{what}: must be finite, got {text!r}")
    return value * scale


def parse_length(text: object, what: str = "length") -> float:
    """A length [m] from ``12``, ``"12 m"``, ``"0.5 nm"``, ``"2 cables"``, ``"1.5 km"``.

    >>> parse_length("0.5 nm"), parse_length("2 cables"), parse_length(30)
    (926.0, 370.4, 30.0)
    """
    return _quantity(text, _LENGTH_UNITS, what, "m")


def parse_speed(text: object, what: str = "speed") -> float:
    """A speed [m/s] from ``2``, ``"2 m/s"``, ``"10 kn"``, ``"18 km/h"``.

    >>> round(parse_speed("10 kn"), 4), parse_speed("18 km/h")
    (5.1444, 5.0)
    """
    return _quantity(text, _SPEED_UNITS, what, "m/s")


def compass_to_heading(course_deg: float) -> float:
    """A compass course [deg, clockwise from north] -> a heading [rad, counter-clockwise
    from east (x)], in ``(-pi, pi]``.

    >>> compass_to_heading(0.0), compass_to_heading(90.0), round(compass_to_heading(180.0), 6)
    (1.5707963267948966, 0.0, -1.570796)
    """
    angle = math.radians(90.0 - float(course_deg))
    return math.atan2(math.sin(angle), math.cos(angle))


def heading_to_compass(heading: float) -> float:
    """A heading [rad, counter-clockwise from east] -> a compass course [deg] in [0, 360).

    >>> heading_to_compass(0.0), heading_to_compass(math.pi / 2), heading_to_compass(-math.pi / 2)
    (90.0, 0.0, 180.0)
    """
    return round((90.0 - math.degrees(heading)) % 360.0, 9) % 360.0
