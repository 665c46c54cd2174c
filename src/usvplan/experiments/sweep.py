"""Sweep specs: scenario sources x parameter overrides x repetitions -> batch jobs.

A sweep spec (YAML, or the same mapping from Python) names

* ``scenarios``: a list of sources, each one of ``{folder: DIR}`` (its ``*.yaml``
  scenarios), ``{file: PATH}``, or ``{worlds: clutter|dynamic|encounters, count: N,
  seed: S}`` (generated in memory exactly as ``usvplan worlds`` writes them;
  encounters also take ``kind: head-on|crossing|overtaking``, default all three);
  paths are relative to the spec file;
* ``grid``: a mapping of dotted scenario keys to lists of values, every combination
  run (``dwa.predict_time: [3, 6]``, ``planner: [hybrid, sipp]``);
* ``cases``: a list of override mappings, each combined with every grid point
  (default one empty case);
* ``repetitions``: runs per scenario and overrides, with sensing-noise seeds
  ``0 .. repetitions - 1`` (default 1: the scenario's own seed);
* ``max_runs``: refuse a larger expansion (default and ceiling
  :data:`usvplan.limits.MAX_SWEEP_RUNS`).

The expansion is refused *before* any world is generated or any file read when
sources x overrides x repetitions exceeds the limit. Each run gets a stable id,
``SOURCE|key=value,...|rREP`` (the source's resolved path or
``worlds:KIND:SEED:INDEX``), which a resumed sweep looks it up by.

An override ``a.b: v`` sets ``scenario["a"]["b"] = v``; where the value on the
way is a name (``planner: hybrid``), it becomes ``{type: hybrid}`` first, so
``planner.margin: 1`` works on either form.

Examples
--------
>>> spec = {"scenarios": [{"worlds": "clutter", "count": 2, "seed": 0}],
...         "grid": {"dwa.predict_time": [3.0, 6.0]}, "repetitions": 2}
>>> count_runs(parse_spec(spec))
8
>>> jobs = expand(parse_spec(spec))
>>> jobs[0].run_id, jobs[0].params, jobs[0].seed
('worlds:clutter:0:0|dwa.predict_time=3.0|r0', {'dwa.predict_time': 3.0}, 0)
>>> jobs[0].scenario["dwa"]["predict_time"], jobs[-1].run_id
(3.0, 'worlds:clutter:0:1|dwa.predict_time=6.0|r1')
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from usvplan.errors import ScenarioError
from usvplan.limits import MAX_SWEEP_RUNS, check_count

__all__ = ["SweepSpec", "apply_overrides", "count_runs", "expand", "load_spec", "parse_spec"]

_SOURCE_KEYS = {"folder", "file", "worlds"}
_WORLD_KINDS = ("clutter", "dynamic", "encounters")
_TOP_KEYS = {"name", "description", "scenarios", "grid", "cases", "repetitions", "max_runs"}


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep spec: ``sources`` (mappings, paths resolved), the override sets
    ``overrides`` (grid x cases, in order), ``repetitions`` and ``max_runs``."""

    sources: tuple[Mapping[str, Any], ...]
    overrides: tuple[Mapping[str, Any], ...]
    repetitions: int | None
    max_runs: int
    name: str = ""


def _int(where: str, value: Any, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ScenarioError(f"{where}: expected an integer in [{low}, {high}], got {value!r}")
    return value


def _source(i: int, src: Any, base: Path) -> dict[str, Any]:
    where = f"scenarios[{i}]"
    if not isinstance(src, Mapping) or len(_SOURCE_KEYS & set(src)) != 1:
        raise ScenarioError(f"{where}: expected one of folder:, file: or worlds:, got {src!r}")
    if "worlds" in src:
        allowed = {"worlds", "count", "seed", "kind"}
        if src["worlds"] not in _WORLD_KINDS:
            raise ScenarioError(f"{where}.worlds: expected one of {', '.join(_WORLD_KINDS)}")
        count = _int(f"{where}.count", src.get("count", 10), 1, MAX_SWEEP_RUNS)
        seed = _int(f"{where}.seed", src.get("seed", 0), 0, 2**63 - 1)
        out = {"worlds": src["worlds"], "count": count, "seed": seed}
        if "kind" in src:
            from usvplan.colregs.encounters import KINDS

            if src["worlds"] != "encounters" or src["kind"] not in KINDS:
                raise ScenarioError(f"{where}.kind: encounters only, one of {', '.join(KINDS)}")
            out["kind"] = src["kind"]
    else:
        key = "folder" if "folder" in src else "file"
        allowed = {key}
        out = {key: (base / str(src[key])).resolve()}
    unknown = set(src) - allowed
    if unknown:
        raise ScenarioError(f"{where}.{sorted(unknown)[0]}: unknown key")
    return out


def _overrides(data: Mapping[str, Any]) -> tuple[Mapping[str, Any], ...]:
    grid = data.get("grid") or {}
    cases = data.get("cases") or [{}]
    if not isinstance(grid, Mapping):
        raise ScenarioError("grid: expected a mapping of keys to lists of values")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ScenarioError(f"grid.{key}: expected a non-empty list of values")
    if not isinstance(cases, list) or not all(isinstance(c, Mapping) for c in cases):
        raise ScenarioError("cases: expected a list of mappings of overrides")
    keys = list(grid)
    points = [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*grid.values())]
    if len(points) * len(cases) > MAX_SWEEP_RUNS:  # before building them all
        check_count("grid", len(points) * len(cases), "MAX_SWEEP_RUNS", "override sets")
    return tuple({**case, **point} for case in cases for point in points)


def parse_spec(data: Mapping[str, Any], base_dir: str | os.PathLike[str] = ".") -> SweepSpec:
    """Check a sweep spec mapping; paths are taken relative to ``base_dir``.

    Raises
    ------
    ScenarioError
        A bad key or value (the message names it).
    """
    if not isinstance(data, Mapping):
        raise ScenarioError("sweep: expected a mapping of keys")
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise ScenarioError(f"{sorted(unknown)[0]}: unknown key of a sweep spec")
    sources = data.get("scenarios")
    if not isinstance(sources, list) or not sources:
        raise ScenarioError("scenarios: expected a non-empty list of sources")
    base = Path(base_dir)
    reps = data.get("repetitions")
    return SweepSpec(
        sources=tuple(_source(i, s, base) for i, s in enumerate(sources)),
        overrides=_overrides(data),
        repetitions=None if reps is None else _int("repetitions", reps, 1, MAX_SWEEP_RUNS),
        max_runs=_int("max_runs", data.get("max_runs", MAX_SWEEP_RUNS), 1, MAX_SWEEP_RUNS),
        name=str(data.get("name", "")),
    )


def load_spec(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and check a sweep spec YAML file (paths relative to it)."""
    from usvplan._yaml import read_yaml_file

    p = Path(path)
    try:
        return parse_spec(read_yaml_file(p), p.parent)
    except ScenarioError as exc:
        raise ScenarioError(f"{p}: {exc}") from None


def _folder_files(folder: Path) -> list[Path]:
    if not folder.is_dir():
        raise ScenarioError(f"{folder}: not a folder")
    return sorted(folder.glob("*.yaml"))


def count_runs(spec: SweepSpec) -> int:
    """Runs the spec expands to at most (a folder's ``*.yaml`` files all counted),
    from the counts alone: no world generated, no scenario read."""
    encounter_kinds = 3
    sources = 0
    for src in spec.sources:
        if "worlds" in src:
            per = encounter_kinds if src["worlds"] == "encounters" and "kind" not in src else 1
            sources += src["count"] * per
        elif "folder" in src:
            sources += len(_folder_files(src["folder"]))
        else:
            sources += 1
    return sources * len(spec.overrides) * (spec.repetitions or 1)


def apply_overrides(scenario: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of ``scenario`` with each dotted key of ``overrides`` set.

    >>> apply_overrides({"planner": "hybrid", "dwa": {"dt": 0.1}},
    ...                 {"planner.margin": 1.0, "dwa.predict_time": 6})
    {'planner': {'type': 'hybrid', 'margin': 1.0}, 'dwa': {'dt': 0.1, 'predict_time': 6}}
    """
    out = {k: v for k, v in scenario.items() if k != "map"}
    out = copy.deepcopy(out)
    if "map" in scenario:
        out["map"] = scenario["map"]  # a GridMap is shared, not copied
    for dotted, value in overrides.items():
        *path, last = str(dotted).split(".")
        node = out
        for i, part in enumerate(path):
            nxt = node.get(part, {})
            if isinstance(nxt, str):  # a component by name: {type: name}
                nxt = {"type": nxt}
            if not isinstance(nxt, dict):
                where = ".".join(path[: i + 1])
                raise ScenarioError(f"{dotted}: {where} is not a mapping in the scenario")
            node[part] = nxt
            node = nxt
        node[last] = copy.deepcopy(value)
    return out


def _label(overrides: Mapping[str, Any]) -> str:
    return ",".join(f"{k}={json.dumps(v, sort_keys=True)}" for k, v in sorted(overrides.items()))


def _bases(spec: SweepSpec) -> list[tuple[str, Mapping[str, Any], dict[str, Any]]]:
    """``(source id, scenario mapping, job fields)`` of every base scenario."""
    from usvplan._yaml import read_yaml_file
    from usvplan.sim.batch.jobs import file_digest, mapping_digest

    out = []
    for src in spec.sources:
        if "worlds" in src:
            for sid, sc in _generated(src):
                fields = {"digest": mapping_digest(sc), "base_dir": None, "source": ""}
                out.append((sid, sc, fields))
            continue
        files = _folder_files(src["folder"]) if "folder" in src else [src["file"]]
        for f in files:
            data = read_yaml_file(f)
            if not isinstance(data, Mapping) or ("folder" in src and "start" not in data):
                continue  # a folder's other YAML (a ROS map's): not a scenario
            fields = {"digest": file_digest(f, data), "base_dir": str(f.parent), "source": str(f)}
            out.append((str(f), data, fields))
    return out


def _generated(src: Mapping[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    import numpy as np

    kind, count, seed = src["worlds"], src["count"], src["seed"]
    if kind == "encounters":
        from usvplan.colregs.encounters import KINDS, generate

        out = []
        for k in [src["kind"]] if "kind" in src else list(KINDS):
            for i, sc in enumerate(generate(k, count, seed)):
                enc = sc.pop("encounter")
                meta = {"generator": "encounters", "kind": k, "role": enc["role"],
                        "difficulty": k, "seed": seed, "index": i}  # fmt: skip
                out.append((f"worlds:encounters:{k}:{seed}:{i}", {**sc, "meta": meta}))
        return out
    from usvplan.worlds.io import GENERATORS

    out = []
    for i in range(count):
        world = GENERATORS[kind](np.random.default_rng([seed, i]))
        sc = {**world.scenario, "map": world.grid,
              "meta": {**world.meta, "seed": seed, "index": i}}  # fmt: skip
        out.append((f"worlds:{kind}:{seed}:{i}", sc))
    return out


def expand(spec: SweepSpec) -> list[Any]:
    """The spec's batch jobs (:class:`~usvplan.sim.batch.BatchJob`), each scenario and
    override set checked before any run.

    Raises
    ------
    ScenarioError
        The expansion exceeds ``max_runs`` (checked first, from the counts), or an
        overridden scenario is invalid (the message names the run and the key).
    """
    from usvplan.sim.batch.jobs import BatchJob, _meta_of
    from usvplan.sim.scenario import Scenario

    limit = spec.max_runs
    total = count_runs(spec)
    if total > limit:
        raise ScenarioError(
            f"max_runs: the sweep expands to {total} runs, at most {limit} "
            f"({'the spec' if limit < MAX_SWEEP_RUNS else 'usvplan.limits.MAX_SWEEP_RUNS'}; "
            "see docs/limits.md)"
        )
    jobs = []
    reps: Sequence[int | None] = range(spec.repetitions) if spec.repetitions else [None]
    for sid, base, fields in _bases(spec):
        for overrides in spec.overrides:
            label = _label(overrides)
            sc = apply_overrides(base, overrides)
            try:
                Scenario.from_dict(sc, base_dir=fields["base_dir"], source=fields["source"])
                meta = _meta_of(sc, sid)
            except ScenarioError as exc:
                raise ScenarioError(f"{sid} with {label or 'no overrides'}: {exc}") from None
            for rep in reps:
                run_id = f"{sid}|{label}|r{0 if rep is None else rep}"
                name = Path(sid).name if fields["source"] else sid
                jobs.append(BatchJob(
                    f"{name}|{label}|r{0 if rep is None else rep}", fields["digest"], sc, meta,
                    run_id=run_id, source=fields["source"], params=dict(overrides), seed=rep,
                    base_dir=fields["base_dir"],
                ))  # fmt: skip
    return jobs
