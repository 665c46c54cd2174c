"""Shared fixtures: the third-party data folder and an independent reader of its maps."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import settings

# CI (CI=true) runs a fixed set of examples: the same cases on every run, so a
# failure reproduces. HYPOTHESIS_PROFILE=long is the separate randomized search
# (docs/testing.md): 20x the examples, new random cases on every run, still no
# deadline. HYPOTHESIS_PROFILE wins over CI; a plain local run explores anew at the
# tests' own example counts.
# The coastline cache (usvplan.maps.landcache) of the tests: one folder per machine
# outside the user's own cache, built by the first test that needs it and reused by
# later runs (a fresh CI machine builds it once per run); an explicit setting wins.
os.environ.setdefault(
    "USVPLAN_CACHE_DIR", str(Path(__import__("tempfile").gettempdir()) / "usvplan-test-cache")
)

# No profile has a deadline: an example's time is the machine's load, not a verdict
# (speed is measured in benchmarks/); a 200 ms deadline failed a geo test at load 6.
settings.register_profile("ci", derandomize=True, print_blob=True, database=None, deadline=None)
settings.register_profile("long", derandomize=False, print_blob=True, deadline=None)
settings.register_profile("dev", deadline=None)
PROFILE = os.environ.get("HYPOTHESIS_PROFILE") or (
    "ci" if os.environ.get("CI", "").lower() not in ("", "0", "false") else "dev"
)
settings.load_profile(PROFILE)
#: Under the long profile every property test runs this many times its own
#: ``max_examples`` (a test's ``@settings`` overrides a profile's count, so the
#: count is scaled per test below). HYPOTHESIS_LONG_FACTOR changes it.
LONG_FACTOR = int(os.environ.get("HYPOTHESIS_LONG_FACTOR", "20"))


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    if PROFILE != "long":
        return
    for item in items:
        test = getattr(item, "obj", None)
        own = getattr(test, "_hypothesis_internal_use_settings", None)
        if own is not None:  # hypothesis keeps a test's settings on this attribute
            test._hypothesis_internal_use_settings = settings(
                own, max_examples=own.max_examples * LONG_FACTOR, derandomize=False
            )


SHARED_DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"

# Every map in ../shared/data (see its README), relative to that folder.
SHARED_MOVINGAI_MAPS = (
    "movingai/dao/arena.map",
    "movingai/dao/lak304d.map",
    "movingai/small/random-32-32-20.map",
    "movingai/street/Boston_0_256.map",
    "movingai/random/random512-20-0.map",
    "movingai/maze/maze512-1-0.map",
)
SHARED_COAST = (
    "coast/globe_land_mask/gibraltar_strait_500m",
    "coast/globe_land_mask/oresund_500m",
    "coast/globe_land_mask/singapore_strait_500m",
    "coast/nz_linz_topo50/cook_strait_100m",
    "coast/nz_linz_topo50/wellington_harbour_25m",
)
SHARED_ROS_MAPS = (
    "rosmaps/nav2/depot.yaml",
    "rosmaps/nav2/warehouse.yaml",
    "rosmaps/nav2/tb3_sandbox.yaml",
    "rosmaps/turtlebot3/map.yaml",
    "rosmaps/willow_garage/willow-full.yaml",
    "rosmaps/willow_garage/willow-full-0.05.yaml",
    *(f"{stem}.yaml" for stem in SHARED_COAST),
)
SHARED_MAPS = (*SHARED_MOVINGAI_MAPS, *(f"{s}.map" for s in SHARED_COAST), *SHARED_ROS_MAPS)


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path of ../shared/data; skips the test when the folder is absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip("../shared/data not present (third-party data is not shipped)")
    return SHARED_DATA.resolve()


def _movingai_blocked_topdown(path: Path) -> np.ndarray:
    """Blocked cells of a Moving AI map, file row order, by counting characters."""
    lines = path.read_text().splitlines()
    start = lines.index("map") + 1
    height = int(next(x for x in lines if x.startswith("height")).split()[1])
    rows = lines[start : start + height]
    return np.array([[ch not in ".GS" for ch in row] for row in rows], dtype=bool)


def _p5_pixels(path: Path) -> np.ndarray:
    """8-bit P5 PGM pixels, top row first (header tokens, '#' comments skipped)."""
    data = path.read_bytes()
    tokens: list[bytes] = []
    pos = 0
    while len(tokens) < 4:
        if data[pos : pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
        elif data[pos : pos + 1].isspace():
            pos += 1
        else:
            end = pos
            while not data[end : end + 1].isspace():
                end += 1
            tokens.append(data[pos:end])
            pos = end
    magic, width, height, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    assert magic == b"P5" and maxval == 255
    pos += 1  # the single whitespace after maxval
    return np.frombuffer(data[pos : pos + width * height], dtype=np.uint8).reshape(height, width)


def _ros_blocked_topdown(path: Path) -> np.ndarray:
    """Blocked cells (unknown counted as blocked) of a ROS map, map_server's rule."""
    meta = yaml.safe_load(path.read_text())
    pixels = _p5_pixels(path.parent / meta["image"]).astype(float)
    p = (255.0 - pixels) / 255.0 if not meta.get("negate", 0) else pixels / 255.0
    free = (p < meta.get("free_thresh", 0.196)) & ~(p > meta.get("occupied_thresh", 0.65))
    return ~free


@pytest.fixture(scope="session")
def independent_blocked() -> Callable[[Path], np.ndarray]:
    """Callable: blocked cells of a shared .map or ROS .yaml, in the FILE's row order.

    Computed without usvplan (characters counted, PGM bytes read directly), as the
    ground truth for the loaders and for ``usvplan info``.
    """

    def blocked(path: Path) -> np.ndarray:
        path = Path(path)
        return (
            _movingai_blocked_topdown(path) if path.suffix == ".map" else _ros_blocked_topdown(path)
        )

    return blocked


# Tests that take one of these arguments run once per shared map (names relative to
# ../shared/data); combine with the `shared_data` fixture, which skips without the data.
_SHARED_PARAMETERS = {
    "shared_map_name": SHARED_MAPS,
    "shared_ros_name": SHARED_ROS_MAPS,
    "shared_movingai_name": SHARED_MOVINGAI_MAPS,
    "shared_coast_stem": SHARED_COAST,
}


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    for name, values in _SHARED_PARAMETERS.items():
        if name in metafunc.fixturenames:
            metafunc.parametrize(name, values)
