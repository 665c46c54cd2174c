"""Arenas of moving discs in the manner of the dynamic-obstacle navigation benchmarks.

A walled 22 m x 22 m arena (an empty 220 x 220 map of 0.1 m cells: the map border
is the wall) holds 5-25 discs of radius 0.5 m, each looping at a constant speed of
0.5-2 m/s along its own smooth closed curve (a rotated ellipse bent by two small
harmonics, kept inside the walls, redrawn where it bends tighter than a 1 m
radius). Each mover is written as a
sampled ``trajectory`` with ``loop: true``: knots every ``sample_dt`` seconds on a
time lattice shared by all movers (the speed is adjusted by less than one sample,
within 0.5-2 m/s, so that the period is a whole number of samples), the last knot equal to the
first. A disc whose first ``clear_time`` seconds come within ``start_gap`` of the
vessel's start is redrawn. The task: from (1.05, 11.05) to (21.05, 11.05) (20 m, cell centres), goal
tolerance 1 m, 100 s, a hull of radius 0.2 m at 0.5 m/s, 90 deg/s. Difficulty by
the movers' total speed ``flux`` (sum of speeds [m/s]): easy below 12, medium below
22, hard above (about 5-9, 10-17 and 18-25 movers at the mean speed).

Examples
--------
>>> w = dynamic_world(np.random.default_rng(1))
>>> w.grid.shape, 5 <= len(w.scenario["obstacles"]) <= 25
((220, 220), True)
>>> ob = w.scenario["obstacles"][0]
>>> ob["loop"], ob["radius"], ob["trajectory"][0][1:] == ob["trajectory"][-1][1:]
(True, 0.5, True)
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from usvplan.errors import ParameterError
from usvplan.maps.grid import GridMap
from usvplan.params import Params, param
from usvplan.worlds._common import SMALL_VESSEL_TASK, grade, scenario_of
from usvplan.worlds.clutter import World

__all__ = ["DYNAMIC_TASK", "DynamicParams", "dynamic_difficulty", "dynamic_world"]

DYNAMIC_TASK: dict[str, Any] = {
    **SMALL_VESSEL_TASK,
    # movers up to 4x faster than the vessel, on curves: predict their turn, grow the
    # predicted discs with time, and put the first contact off when nothing is clear
    # (usvplan.prediction.predictors; opt-in here, the DWA's defaults are unchanged)
    # the movers' tracks are scheduled (written in the scenario): SIPP plans a timed path
    # against them and the DWA follows it in time (usvplan.sim.timed); the DWA reads the
    # same known tracks as its safety layer, whose margin is then the last few centimetres
    "planner": {"type": "sipp", "futures": "known"},
    "dwa": {
        "predictor": "constant_turn",
        "prediction_growth": 0.0,
        "safety_margin": 0.1,
        "last_resort": "time_to_contact",
    },
}
"""The scenario keys every arena shares: the timed SIPP route against the movers'
known tracks, and the DWA's predictor (used with ``futures: predicted``), margin and
last resort for movers faster than the vessel."""


@dataclasses.dataclass(frozen=True)
class DynamicParams(Params):
    """Shape of the arenas (lengths [m], speeds [m/s], times [s])."""

    side: float = param(22.0, unit="m", low=4.0, high=200.0, doc="arena side")
    resolution: float = param(0.1, unit="m", low=0.01, high=1.0, doc="map cell side")
    movers_low: int = param(5, low=0, high=200, doc="least number of movers")
    movers_high: int = param(25, low=0, high=200, doc="largest number of movers")
    speed_low: float = param(0.5, unit="m/s", low=0.0, low_open=True, doc="least mover speed")
    speed_high: float = param(2.0, unit="m/s", low=0.0, low_open=True, doc="top mover speed")
    radius: float = param(0.5, unit="m", low=0.0, low_open=True, high=5.0, doc="mover radius")
    sample_dt: float = param(0.25, unit="s", low=0.01, high=5.0, doc="knot spacing")
    clear_time: float = param(3.0, unit="s", low=0.0, doc="start kept clear this long")
    start_gap: float = param(1.0, unit="m", low=0.0, doc="gap to the hull kept that long")
    max_curvature: float = param(1.0, unit="1/m", low=0.0, low_open=True, doc="curve bend")
    max_tries: int = param(1000, low=1, high=100_000, doc="redraws of one mover")

    def _check(self) -> None:
        if self.movers_low > self.movers_high or self.speed_low > self.speed_high:
            raise ParameterError("movers_low/speed_low: must be <= the high end")


def dynamic_difficulty(flux: float) -> str:
    """Difficulty class of an arena by the sum of its movers' speeds [m/s]."""
    return grade(flux, (12.0, 22.0), ("easy", "medium", "hard"))


def _curve(rng: np.random.Generator, p: DynamicParams) -> np.ndarray:
    """A closed smooth curve inside the walls, densely sampled: ``(N, 2)``, first == last.

    A rotated ellipse (semi-axes 2-8 m, aspect at most 2.5) bent by two small
    harmonics, shrunk where it would not fit between the walls.
    """
    s = np.linspace(0.0, 2.0 * math.pi, 721)
    a = float(rng.uniform(2.0, 8.0))
    b = float(rng.uniform(max(1.5, a / 2.5), a))
    pts = np.column_stack([a * np.cos(s), b * np.sin(s)])
    for k in (2, 3):
        amp = rng.normal(0.0, 0.08 * b / k, size=(2, 2))
        pts += np.outer(np.cos(k * s), amp[0]) + np.outer(np.sin(k * s), amp[1])
    turn = float(rng.uniform(0.0, math.pi))
    rot = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    pts = pts @ rot.T
    lo = p.radius + 0.5  # the disc keeps half a metre from the walls
    reach = np.abs(pts).max(axis=0)
    fit = min(1.0, float(np.min((p.side - 2 * lo) / (2 * reach))))
    pts *= fit
    reach *= fit
    centre = rng.uniform(lo + reach, p.side - lo - reach)
    pts = centre + pts
    pts[-1] = pts[0]
    return pts


def _max_curvature(curve: np.ndarray) -> float:
    """Largest curvature [1/m] of a densely sampled closed curve (finite differences)."""
    d1 = (np.roll(curve[:-1], -1, axis=0) - np.roll(curve[:-1], 1, axis=0)) / 2.0
    d2 = np.roll(curve[:-1], -1, axis=0) - 2.0 * curve[:-1] + np.roll(curve[:-1], 1, axis=0)
    speed = np.hypot(d1[:, 0], d1[:, 1])
    cross = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    return float(np.max(cross / np.maximum(speed, 1e-12) ** 3))


def _track(
    curve: np.ndarray, speed: float, p: DynamicParams, horizon: float
) -> tuple[list[list[float]], bool, float]:
    """Knots ``[t, x, y]`` every ``sample_dt`` along ``curve`` at about ``speed``."""
    seg = np.hypot(*np.diff(curve, axis=0).T)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    length = float(arc[-1])
    steps = max(1, round(length / (speed * p.sample_dt)))
    # the whole number of samples may not take the speed out of [speed_low, speed_high]
    fewest = math.ceil(length / (p.speed_high * p.sample_dt))
    steps = max(fewest, min(steps, max(fewest, math.floor(length / (p.speed_low * p.sample_dt)))))
    period = steps * p.sample_dt
    loop = period <= horizon
    n = steps if loop else math.ceil(horizon / p.sample_dt)
    t = np.arange(n + 1) * p.sample_dt
    s = np.mod(t * (length / period), length)
    if loop:
        s[-1] = 0.0
    xs = np.interp(s, arc, curve[:, 0])
    ys = np.interp(s, arc, curve[:, 1])
    knots = [[round(float(a), 6), float(b), float(c)] for a, b, c in zip(t, xs, ys, strict=True)]
    return knots, loop, length / period


def dynamic_world(rng: np.random.Generator, params: DynamicParams | None = None) -> World:
    """Draw one arena from ``rng`` (see the module docs).

    Raises
    ------
    ParameterError
        A mover could not be drawn clear of the start in ``max_tries`` draws.
    """
    p = params or DynamicParams()
    cells = round(p.side / p.resolution)
    grid = GridMap(np.zeros((cells, cells), dtype=bool), resolution=p.resolution)
    # on cell centres, so that the SIPP oracle's grid path starts and ends exactly there
    start = np.array([1.0, 0.5 * p.side]) + 0.5 * p.resolution
    goal = np.array([p.side - 1.0, 0.5 * p.side]) + 0.5 * p.resolution
    hull = float(DYNAMIC_TASK["vehicle"]["robot_radius"])
    horizon = float(DYNAMIC_TASK["time_limit"]) + 10.0
    count = int(rng.integers(p.movers_low, p.movers_high + 1))
    obstacles, speeds = [], []
    early = np.arange(0.0, p.clear_time + 1e-9, 0.05)
    for i in range(count):
        for _ in range(p.max_tries):
            speed = float(rng.uniform(p.speed_low, p.speed_high))
            curve = _curve(rng, p)
            if _max_curvature(curve) > p.max_curvature:
                continue
            knots, loop, true_speed = _track(curve, speed, p, horizon)
            arr = np.asarray(knots)
            pos = np.column_stack(
                [np.interp(early, arr[:, 0], arr[:, 1]), np.interp(early, arr[:, 0], arr[:, 2])]
            )
            if np.min(np.hypot(*(pos - start).T)) > p.radius + hull + p.start_gap:
                break
        else:
            raise ParameterError(f"max_tries: mover {i} could not be drawn smooth and clear")
        obstacles.append(
            {"name": f"mover{i}", "radius": p.radius, "trajectory": knots, "loop": loop}
        )
        speeds.append(true_speed)
    flux = float(sum(speeds))
    meta = {
        "generator": "dynamic",
        "movers": count,
        "mean_speed_mps": round(flux / count, 4) if count else 0.0,
        "max_speed_mps": round(max(speeds), 4) if speeds else 0.0,
        "flux_mps": round(flux, 4),
        "difficulty": dynamic_difficulty(flux),
    }
    return World(grid, scenario_of(DYNAMIC_TASK, start, goal, obstacles=obstacles), meta)
