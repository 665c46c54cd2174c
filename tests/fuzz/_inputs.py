"""Good inputs every fuzz case may read: a scenario, an AIS CSV and a folder of maps.

A module of its own (not the conftest) so that the tests import it by a name no other
folder's conftest shares.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

GOOD_SCENARIO = """\
map: {rows: ["......", "......", "......"]}
start: [0.5, 1.5, 0]
goal: [5.5, 1.5]
time_limit: 20
"""

GOOD_CSV = "MMSI,BaseDateTime,LAT,LON,SOG,COG\n1,2022-01-03T00:00:00,40.0,-74.0,5.0,90.0\n"


def make_inputs(folder: Path) -> Path:
    """Good inputs every fuzz case may read (never write)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "ok.txt").write_text("..#\n...\n")
    (folder / "ok.map").write_text("type octile\nheight 2\nwidth 3\nmap\n..@\n...\n")
    (folder / "ok.scen").write_text("version 1\n0\tok.map\t3\t2\t0\t1\t1\t0\t1.41421356\n")
    (folder / "ok.csv").write_text(GOOD_CSV)
    (folder / "good.yaml").write_text(GOOD_SCENARIO)
    Image.fromarray(np.full((4, 4), 254, np.uint8)).save(folder / "m.pgm")
    (folder / "ros.yaml").write_text("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    return folder
