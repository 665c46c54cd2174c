"""``usvplan traffic AIS.csv --origin LAT,LON --out OBSTACLES.yaml``: AIS -> moving obstacles.

Read a MarineCadastre AIS CSV or a raw AIVDM/AIVDO NMEA log (decoded by pyais; times from
NMEA 4 tag blocks or a time column; by suffix or --format), project it on a local frame at
--origin and write a YAML file with `frame` and `obstacles` (trajectory obstacles, times in
s from --start, positions in m east/north of the origin) to paste into a scenario.
"""

from __future__ import annotations

import argparse
import math
from datetime import UTC, datetime
from pathlib import Path

from usvplan.cli._args import number_pair

__all__ = ["HELP", "add_arguments", "run"]


HELP = "convert AIS vessel reports into scenario moving obstacles"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan traffic``."""
    p.add_argument("ais", type=Path, help="MarineCadastre CSV file or NMEA log")
    p.add_argument("--format", choices=("csv", "nmea"), default=None,
                   help="input format (default: csv for .csv, nmea otherwise)")  # fmt: skip
    p.add_argument("--origin", type=number_pair, required=True, metavar="LAT,LON",
                   help="geodetic reference [deg] of the scenario's world (0, 0)")  # fmt: skip
    p.add_argument("--out", type=Path, required=True, help="YAML file to write")
    p.add_argument("--min-speed", type=float, default=0.0, metavar="KN",
                   help="leave out vessels never faster than this [kn] (moored ones)")  # fmt: skip
    p.add_argument("--start", default=None, metavar="ISO",
                   help="UTC time that becomes t = 0 (default: the first report)")  # fmt: skip
    p.add_argument("--margin", type=float, default=0.0, help="added to every radius [m]")


def run(args: argparse.Namespace) -> int:
    """Convert and write the obstacle list; print a one-line summary."""
    import yaml

    from usvplan._atomic import atomic_write_text, check_source, check_target
    from usvplan.errors import ParameterError, TrafficFormatError
    from usvplan.geo import LocalFrame
    from usvplan.traffic.ais import KNOT, read_marinecadastre, tracks_to_obstacles

    t0 = None
    if args.start is not None:
        try:
            stamp = datetime.fromisoformat(args.start)
        except ValueError:
            raise TrafficFormatError(f"--start is not an ISO 8601 time: {args.start!r}") from None
        t0 = (stamp if stamp.tzinfo else stamp.replace(tzinfo=UTC)).timestamp()
    for option, value in (("--min-speed", args.min_speed), ("--margin", args.margin)):
        if not (math.isfinite(value) and value >= 0):
            raise ParameterError(f"{option} must be a finite number >= 0, got {value}")
    frame = LocalFrame(*args.origin)
    check_source(args.ais)  # a FIFO or device would block or never end
    check_target(args.out, inputs=[args.ais])  # say so before the conversion, not after
    fmt = args.format or ("csv" if args.ais.suffix.lower() == ".csv" else "nmea")
    if fmt == "nmea":
        from usvplan.traffic.nmea import read_nmea

        tracks = read_nmea(args.ais)
    else:
        tracks = read_marinecadastre(args.ais)
    obstacles = tracks_to_obstacles(
        tracks, frame, t0=t0, min_speed=args.min_speed * KNOT, margin=args.margin
    )
    doc = {
        "frame": {"lat0": frame.lat0, "lon0": frame.lon0, "projection": "local tangent plane"},
        "source": str(args.ais),
        "obstacles": obstacles,
    }
    atomic_write_text(args.out, yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))
    print(f"{len(obstacles)} of {len(tracks)} vessels written to {args.out}")
    return 0
