"""Write generated worlds: one map image and one scenario YAML per world, atomically.

World ``i`` of seed ``S`` is drawn from ``numpy.random.default_rng([S, i])``, so it
does not depend on how many worlds are written with it. Files are
``KIND_IIII.png`` (the map, 1 pixel per cell, black = blocked) and
``KIND_IIII.yaml`` (the scenario; its ``meta:`` holds the generator's numbers and
the ``difficulty``); the map is written before the scenario that names it.

Examples
--------
>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> [p.name for p in write_worlds("clutter", 1, 7, d)]
['clutter_0000.yaml']
>>> from usvplan.sim.scenario import Scenario
>>> sc = Scenario.from_yaml(d / "clutter_0000.yaml")
>>> sc.grid.shape, sc.goal_tolerance, sc.vehicle.robot_radius
((180, 480), 1.0, 0.2)
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml

from usvplan.errors import ParameterError
from usvplan.worlds.clutter import CLUTTER_SETS, World, clutter_world
from usvplan.worlds.dynamic import dynamic_world

__all__ = ["GENERATORS", "MAX_WORLDS", "write_worlds"]

GENERATORS: dict[str, Callable[[np.random.Generator], World]] = {
    "clutter": clutter_world,
    "dynamic": dynamic_world,
}
"""World generators by name."""

MAX_WORLDS = 10_000
"""Most worlds one call writes."""

_DESCRIPTIONS = {
    "clutter": "cross a 4.5 m x 4.5 m field of 0.15 m posts, 10 m start to goal",
    "dynamic": "cross a walled 22 m arena of looping 0.5 m discs, 20 m start to goal",
    "clutter_passages": "cross a 4.5 m field of 0.15 m posts off the lattice whose every "
    "route passes a gap of 0.40-0.42 m, 10 m start to goal",
}


def write_worlds(
    kind: str,
    count: int,
    seed: int,
    out: str | os.PathLike[str],
    progress: bool = False,
    variant: str = "standard",
) -> list[Path]:
    """Write ``count`` worlds of ``kind`` into folder ``out``; return the scenario paths.

    ``progress``: a tqdm bar on stderr (off when it is not a terminal). ``variant``:
    for ``clutter``, a name of :data:`~usvplan.worlds.clutter.CLUTTER_SETS`; files of a
    set other than ``standard`` are named ``clutter_SET_IIII``.

    Raises
    ------
    ParameterError
        Unknown ``kind`` or ``variant``, ``count`` outside [1, :data:`MAX_WORLDS`] or
        ``seed < 0``.
    """
    from usvplan._atomic import atomic_write_text, ensure_dir
    from usvplan.maps.io import save_map

    if kind not in GENERATORS:
        raise ParameterError(f"kind: unknown world kind {kind!r} (known: {', '.join(GENERATORS)})")
    if not isinstance(count, int) or not 1 <= count <= MAX_WORLDS:
        raise ParameterError(f"--count: must be an integer in [1, {MAX_WORLDS}], got {count!r}")
    if not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"--seed: must be an integer >= 0, got {seed!r}")
    sets = CLUTTER_SETS if kind == "clutter" else {"standard": None}
    if variant not in sets:
        raise ParameterError(f"--set: unknown {kind} set {variant!r} (known: {', '.join(sets)})")
    make = GENERATORS[kind]
    if variant != "standard":
        make = functools.partial(clutter_world, params=CLUTTER_SETS[variant])
    stem = kind if variant == "standard" else f"{kind}_{variant}"
    from tqdm import tqdm

    folder = ensure_dir(out)
    written = []
    for i in tqdm(range(count), desc=f"worlds {kind}", unit="world",
                  disable=None if progress else True):  # fmt: skip
        world = make(np.random.default_rng([seed, i]))
        name = f"{stem}_{i:04d}"
        save_map(world.grid, folder / f"{name}.png")
        doc = {
            "name": name,
            "description": _DESCRIPTIONS[kind if variant == "standard" else stem],
            "map": {
                "file": f"{name}.png",
                "resolution": world.grid.resolution,
                "origin": [float(v) for v in world.grid.origin],
            },
            **world.scenario,
            "meta": {**world.meta, "seed": seed, "index": i},
        }
        text = yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)
        atomic_write_text(folder / f"{name}.yaml", text)
        written.append(folder / f"{name}.yaml")
    return written
