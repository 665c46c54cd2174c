"""Cluttered worlds in the manner of the standard ground-robot benchmarks.

A 4.5 m x 4.5 m field of round posts (diameter 0.15 m) on a 0.15 m lattice spans
the whole width of a 12 m x 4.5 m map (its border is the wall), with 3.75 m of open
water before and after. The posts are a random fill shaped by a cellular automaton
(3-5 steps of the cave rule: a free lattice cell with at least 5 of its 8
neighbours filled fills, a post with fewer than 4 dies, which gathers the posts
into clumps with lanes between them). A target fill is drawn uniformly in
``fill_low``-``fill_high``; layouts are redrawn until the fill is within 0.025 of
it and a disc of ``crossing_radius`` fits along a route from start to goal, checked on the exact
clearance field (:func:`usvplan.worlds._passage.route_clearance`). The task: start
at x = 1 m, goal at x = 11 m on the centre line (10 m), goal tolerance 1 m, 100 s,
a hull of radius 0.2 m at 0.5 m/s and 90 deg/s with the yaw acceleration to turn on
the spot. The difficulty is graded by the narrowest passage of the best route
(``passage_width_m``, twice the guaranteed clearance of the widest route).

The ``passages`` set (:data:`CLUTTER_SETS`) moves every post off its lattice point by
up to ``jitter`` in x and y (so that gaps take every width, not the lattice's steps of
0.45, 0.47, 0.49 m ...) and keeps only worlds whose best route is narrower than
``passage_high``: every route from start to goal passes a gap only a little wider
than the hull.

Examples
--------
>>> w = clutter_world(np.random.default_rng(3))
>>> w.grid.shape, w.grid.resolution
((180, 480), 0.025)
>>> bool(0.10 <= w.meta["fill"] <= 0.35), w.meta["passage_width_m"] >= 0.4
(True, True)
>>> w.scenario["start"], w.scenario["goal"]
([1.0, 2.25, 0.0], [11.0, 2.25])
>>> h = clutter_world(np.random.default_rng(3), CLUTTER_SETS["passages"])
>>> bool(0.4 <= h.meta["passage_width_m"] < 0.42), h.meta["difficulty"]
(True, 'hard')
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numba
import numpy as np

from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.params import Params, param
from usvplan.worlds._common import SMALL_VESSEL_TASK, grade, scenario_of
from usvplan.worlds._passage import route_clearance

__all__ = [
    "CLUTTER_SETS",
    "CLUTTER_TASK",
    "ClutterParams",
    "World",
    "clutter_difficulty",
    "clutter_world",
]

CLUTTER_TASK: dict[str, Any] = {
    **SMALL_VESSEL_TASK,
}
"""The scenario keys every clutter world shares (planner, DWA and margins: defaults)."""


@dataclasses.dataclass(frozen=True)
class ClutterParams(Params):
    """Shape of the clutter worlds (lengths [m])."""

    field: float = param(4.5, unit="m", low=0.3, high=50.0, doc="side of the square post field")
    lattice: float = param(0.15, unit="m", low=0.05, high=1.0, doc="post spacing = diameter")
    resolution: float = param(0.025, unit="m", low=0.005, high=0.15, doc="map cell side")
    approach: float = param(3.75, unit="m", low=1.5, high=50.0, doc="open water before/after")
    fill_low: float = param(0.10, low=0.0, high=1.0, doc="least fraction of lattice posts")
    fill_high: float = param(0.35, low=0.0, high=1.0, doc="largest fraction of lattice posts")
    crossing_radius: float = param(0.2, unit="m", low=0.0, low_open=True, doc="must fit through")
    passage_high: float = param(
        math.inf, unit="m", low=0.0, low_open=True, doc="the best route's passage is narrower"
    )
    jitter: float = param(
        0.0, unit="m", low=0.0, high=0.5, doc="posts moved off the lattice by up to this in x, y"
    )
    max_tries: int = param(2000, low=1, high=100_000, doc="draws before giving up")

    def _check(self) -> None:
        if self.fill_low > self.fill_high:
            raise ParameterError(f"fill_low: must be <= fill_high ({self.fill_high})")
        if self.lattice < 2 * self.resolution:
            raise ParameterError("lattice: must be at least two map cells")
        if self.passage_high <= 2 * self.crossing_radius:
            raise ParameterError(
                f"passage_high: must exceed twice crossing_radius ({2 * self.crossing_radius})"
            )


CLUTTER_SETS: dict[str, ClutterParams] = {
    "standard": ClutterParams(),
    # posts up to 6 cm off the lattice, so that gaps take every width, and only worlds
    # whose best route must pass a gap of 0.40-0.42 m: the 0.4 m hull and at most the
    # DWA's relaxed margin, 0.01 m, a side (docs/simulation.md); fill 20-35 % (below, a
    # best route that narrow is rare: 0 of 65 draws at 10 %)
    "passages": ClutterParams(fill_low=0.2, jitter=0.06, passage_high=0.42, max_tries=20_000),
}
"""Named parameter sets of the clutter worlds (``usvplan worlds clutter --set NAME``)."""


@dataclasses.dataclass(frozen=True, eq=False)
class World:
    """A generated world: its map, its scenario (without ``map``) and its ``meta``."""

    grid: GridMap
    scenario: dict[str, Any]
    meta: dict[str, Any]


def _automaton(rng: np.random.Generator, n: int, p0: float, steps: int) -> np.ndarray:
    """A random ``n x n`` fill of ``p0`` and ``steps`` steps of the cave rule."""
    lattice = rng.random((n, n)) < p0
    for _ in range(steps):
        lattice = _cave_step(lattice)
    return lattice


@numba.njit(cache=True)
def _cave_step(lattice: np.ndarray) -> np.ndarray:
    """One step of the cave rule: a post stays with at least 4 of its 8 neighbours, an
    empty cell fills with at least 5 (outside the lattice counts as empty). Compiled:
    a world takes some 30 draws of 3-5 steps each before one has the fill asked for."""
    n, m = lattice.shape
    out = np.zeros((n, m), dtype=np.bool_)
    for y in range(n):
        for x in range(m):
            count = 0
            for yy in range(max(y - 1, 0), min(y + 2, n)):
                for xx in range(max(x - 1, 0), min(x + 2, m)):
                    if (yy != y or xx != x) and lattice[yy, xx]:
                        count += 1
            out[y, x] = count >= 4 if lattice[y, x] else count >= 5
    return out


def _rasterise(lattice: np.ndarray, p: ClutterParams, offsets: np.ndarray | None) -> GridMap:
    """The map: posts as discs of diameter ``lattice`` at the lattice cell centres, each
    moved by its row of ``offsets`` (n_posts, 2) [m] if given."""
    res = p.resolution
    width = round((2 * p.approach + p.field) / res)
    height = round(p.field / res)
    occ = np.zeros((height, width), dtype=bool)
    ly, lx = np.nonzero(lattice)
    moved = np.zeros((len(ly), 2)) if offsets is None else np.asarray(offsets, dtype=float)
    _stamp_posts(occ, ly, lx, moved, float(p.approach), float(p.lattice), float(res))
    return GridMap(occ, resolution=res)


@numba.njit(cache=True)
def _stamp_posts(occ: np.ndarray, ly: np.ndarray, lx: np.ndarray, moved: np.ndarray,
                 approach: float, lattice: float, res: float) -> None:  # fmt: skip
    """Block every cell whose centre is strictly inside a post: the post of lattice cell
    ``(ly[k], lx[k])`` is a disc of diameter ``lattice`` at the cell's centre (``approach``
    [m] east of the map's edge) moved by ``moved[k]`` [m]. The cells looked at are those
    within ``ceil(r / res) + 1`` of the centre's cell. Compiled: a reset of the clutter
    environment draws a world, and a numpy stamp for each of its hundreds of posts was
    about half of the draw's time."""
    height, width = occ.shape
    r = 0.5 * lattice
    span = math.ceil(r / res) + 1
    for k in range(ly.shape[0]):
        # unmoved posts add 0.0, which leaves the (positive) centre as it is
        cx = approach + (lx[k] + 0.5) * lattice + moved[k, 0]
        cy = (ly[k] + 0.5) * lattice + moved[k, 1]
        ix0 = math.floor(cx / res)
        iy0 = math.floor(cy / res)
        for y in range(max(iy0 - span, 0), min(iy0 + span + 1, height)):
            dy = (y + 0.5) * res - cy
            for x in range(max(ix0 - span, 0), min(ix0 + span + 1, width)):
                dx = (x + 0.5) * res - cx
                if dx * dx + dy * dy < r * r:
                    occ[y, x] = True


def clutter_difficulty(passage_width: float) -> str:
    """Difficulty class of a clutter world by its narrowest passage [m] (hull 0.4 m wide)."""
    # passages come in steps of the lattice: ~0.40 m (three free lattice cells, the
    # narrowest that fits), ~0.5-0.58 m (diagonal gaps), >= 0.6 m (four cells and more)
    return grade(passage_width, (0.45, 0.6), ("hard", "medium", "easy"))


def clutter_world(rng: np.random.Generator, params: ClutterParams | None = None) -> World:
    """Draw one clutter world from ``rng`` (see the module docs).

    Raises
    ------
    ParameterError
        No draw of ``max_tries`` met the fill range and the crossing radius.
    """
    p = params or ClutterParams()
    n = round(p.field / p.lattice)
    start = np.array([1.0, 0.5 * p.field])
    goal = np.array([p.approach * 2 + p.field - 1.0, 0.5 * p.field])
    target = float(rng.uniform(p.fill_low, p.fill_high))
    for tries in range(1, p.max_tries + 1):
        p0 = float(rng.uniform(0.25, 0.6))
        steps = int(rng.integers(3, 6))
        lattice = _automaton(rng, n, p0, steps)
        fill = float(lattice.mean())
        if abs(fill - target) > 0.025 or not p.fill_low <= fill <= p.fill_high:
            continue
        offsets = None
        if p.jitter > 0.0:  # (no draw without it: the standard worlds stay as they were)
            offsets = rng.uniform(-p.jitter, p.jitter, (int(lattice.sum()), 2))
        grid = _rasterise(lattice, p, offsets)
        clear = route_clearance(grid, start, goal)
        width = 2.0 * clear
        if clear < p.crossing_radius or width >= p.passage_high:
            continue
        meta = {
            "generator": "clutter",
            "fill": round(fill, 4),
            "target_fill": round(target, 4),
            "initial_fill": round(p0, 4),
            "smoothing_steps": steps,
            "passage_width_m": round(width, 4),
            "difficulty": clutter_difficulty(width),
            "draws": tries,
        }
        return World(grid, scenario_of(CLUTTER_TASK, start, goal), meta)
    raise ParameterError(
        f"max_tries: no clutter world met fill {p.fill_low}-{p.fill_high} and a "
        f"{2 * p.crossing_radius}-{p.passage_high} m passage in {p.max_tries} draws"
    )
