"""Random head-on, crossing and overtaking encounters within the rules' definitions.

Like the structured encounter sets used to verify collision-avoidance systems (e.g.
Woerner et al. 2019, Autonomous Robots 43: random geometry in each rule's sector),
each scenario has own ship on the Imazu set-up of a scale
(:data:`~usvplan.colregs.imazu.SCALES`: usv, coastal, ship; north across open water,
the goal ``2 U tcpa`` ahead) and one target whose course, speed, size and CPA offset
are drawn at random, then **accepted only if**
:func:`usvplan.colregs.encounter.classify` puts it in the wanted rule with a risk of
collision at the start:

* ``head-on``: course reciprocal within 8 deg, speed 0.5-1.2 x own's;
* ``crossing``: course 20-160 deg off own's, either side (give-way and stand-on),
  speed 0.5-1.2 x own's;
* ``overtaking``: course within 20 deg of own's, speed 0.2-0.6 x own's, ahead.

The collision point is drawn 2/3-4/3 ``tcpa`` ahead (100-200 s at the USV scale) and
the target shifted across its relative motion by a DCPA of up to 0.6 x ``risk_dcpa``
(of the scale's nominal target); lengths 0.6-2 x the scale's target length (6-20 m
at the USV scale), beam L/3.5. The classification sees each target's own length.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan.colregs.encounter import ColregsParams, Encounter, Role, classify
from usvplan.colregs.geometry import cpa_tcpa
from usvplan.colregs.imazu import ImazuScale, encounter_scenario, scale_named
from usvplan.colregs.scaling import thresholds
from usvplan.errors import ParameterError

__all__ = ["KINDS", "generate", "write_encounter_worlds", "write_vessel_worlds"]

KINDS = ("head-on", "crossing", "overtaking")
_WANT = {"head-on": Encounter.HEAD_ON, "crossing": Encounter.CROSSING,
         "overtaking": Encounter.OVERTAKING}  # fmt: skip
_MAX_COUNT = 100_000


def _draw(kind: str, rng: np.random.Generator, sc: ImazuScale, cp: ColregsParams) -> dict:
    own_psi = math.pi / 2
    if kind == "head-on":
        rel_course, ratio = math.pi + math.radians(rng.uniform(-8, 8)), rng.uniform(0.5, 1.2)
    elif kind == "crossing":
        rel_course = rng.choice([-1.0, 1.0]) * math.radians(rng.uniform(20, 160))
        ratio = rng.uniform(0.5, 1.2)
    else:
        rel_course, ratio = math.radians(rng.uniform(-20, 20)), rng.uniform(0.2, 0.6)
    course = own_psi + rel_course
    speed = ratio * sc.own_speed
    t_hit = rng.uniform(2.0 / 3.0, 4.0 / 3.0) * sc.tcpa
    half = sc.map_size / 2
    own_xy = np.array([half, half - sc.own_speed * sc.tcpa])
    own_v = np.array([0.0, sc.own_speed])
    v = speed * np.array([math.cos(course), math.sin(course)])
    start = own_xy + own_v * t_hit - v * t_hit  # collision course
    w = v - own_v
    across = np.array([-w[1], w[0]]) / max(np.linalg.norm(w), 1e-9)
    risk_dcpa = cp.risk_dcpa
    if risk_dcpa is None:
        nominal = thresholds(sc.own_length, sc.own_speed, [sc.target_length], [speed])
        risk_dcpa = float(nominal.risk_dcpa[0])
    start = start + across * rng.uniform(-0.6, 0.6) * risk_dcpa
    length = rng.uniform(0.6, 2.0) * sc.target_length
    dcpa, tcpa = cpa_tcpa(own_xy, own_v, start[None], v[None])
    return {"name": "TS1", "start": start, "course": course, "speed": speed, "velocity": v,
            "length": round(length, 2), "beam": round(length / 3.5, 2),
            "dcpa": float(dcpa[0]), "tcpa": float(tcpa[0])}  # fmt: skip


def generate(
    kind: str,
    count: int,
    seed: int,
    *,
    scale: str | ImazuScale | None = None,
    params: ColregsParams | None = None,
) -> list[dict[str, Any]]:
    """``count`` random encounter scenarios of one ``kind``: head-on, crossing or overtaking.

    Returns
    -------
    list of dict
        Scenario dicts for :func:`usvplan.simulate`, each with the extra key
        ``encounter`` (not a scenario key: pop it before simulating, or use
        :func:`write_encounter_worlds`): ``kind``, ``role``, the target as a dict
        (``start``, ``course`` [rad], ``speed``, ``velocity``, ``length``, ``beam``) and
        its initial ``dcpa`` [m], ``tcpa`` [s].

    Raises
    ------
    ParameterError
        Unknown kind, or ``count`` not in ``[0, 100000]``.

    Examples
    --------
    >>> s = generate("crossing", 2, seed=1)
    >>> [x["encounter"]["kind"] for x in s], len(s[0]["obstacles"])
    (['crossing', 'crossing'], 1)
    """
    if kind not in _WANT:
        raise ParameterError(f"kind: expected one of {', '.join(KINDS)}, got {kind!r}")
    if isinstance(count, bool) or not isinstance(count, int) or not 0 <= count <= _MAX_COUNT:
        raise ParameterError(f"count: expected an integer in [0, {_MAX_COUNT}], got {count!r}")
    sc = scale_named(scale)
    cp = params or ColregsParams(own_length=sc.own_length, own_speed=sc.own_speed)
    rng = np.random.default_rng([seed, KINDS.index(kind)])
    own = (sc.map_size / 2, sc.map_size / 2 - sc.own_speed * sc.tcpa, math.pi / 2, sc.own_speed)
    out: list[dict[str, Any]] = []
    while len(out) < count:
        target = _draw(kind, rng, sc, cp)
        k, r = classify(own, [target["start"]], [target["course"]], [target["speed"]], cp,
                        tgt_length=[target["length"]])  # fmt: skip
        if k[0] != _WANT[kind]:
            continue  # outside the rule's definition (or no risk yet): draw again
        i = len(out)
        name = f"{kind.replace('-', '_')}_{seed}_{i:04d}"
        desc = (f"random {kind} encounter (seed {seed}, #{i}): own role "
                f"{Role(int(r[0])).name.lower()}, target course "
                f"{math.degrees(target['course']):.1f} deg (CCW from east), "
                f"{target['speed']:.2f} m/s, {target['length']} m long, initial DCPA "
                f"{target['dcpa']:.1f} m at {target['tcpa']:.0f} s")  # fmt: skip
        scenario = encounter_scenario(name, desc, [target], sc)
        scenario["encounter"] = {"kind": kind, "role": Role(int(r[0])).name.lower(),
                                 "target": target, "dcpa": target["dcpa"],
                                 "tcpa": target["tcpa"]}  # fmt: skip
        out.append(scenario)
    return out


def write_encounter_worlds(
    count: int,
    seed: int,
    out_dir: str | os.PathLike[str],
    *,
    scale: str | ImazuScale | None = None,
    progress: bool = False,
) -> list[Path]:
    """Write ``count`` scenarios of each kind into ``out_dir`` (for ``usvplan batch``).

    Files: ``<kind>_<seed>_<i>.yaml`` (the scenario schema; the map is the shared
    ``open_water.txt``), ``encounters.csv`` (one row per scenario: file, kind, own
    role, target course [deg], speed [m/s], length, beam [m], DCPA [m], TCPA [s])
    and ``vessels.yaml`` (hull sizes per scenario). Returns the scenario paths.
    ``progress``: a tqdm bar on stderr (off when it is not a terminal).
    """
    return _write_worlds(count, seed, out_dir, scale_named(scale), None, progress)


def _write_worlds(
    count: int,
    seed: int,
    out_dir: str | os.PathLike[str],
    sc: ImazuScale,
    dress: Callable[[dict[str, Any], dict[str, Any]], None] | None,
    progress: bool,
) -> list[Path]:
    """:func:`write_encounter_worlds`; ``dress(scenario, target)`` changes each scenario
    before it is written."""
    import yaml
    from tqdm import tqdm

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cells = round(sc.map_size / sc.resolution)
    atomic_write_text(out / "open_water.txt", ("." * cells + "\n") * cells)
    rows = ["file,kind,role,course_deg,speed,length,beam,dcpa,tcpa"]
    vessels: dict[str, Any] = {"own": {"length": sc.own_length, "beam": sc.own_beam}}
    paths = []
    bar = tqdm(total=len(KINDS) * count, desc="worlds encounters", unit="world",
               disable=None if progress else True)  # fmt: skip
    with bar:
        for kind in KINDS:
            for scenario in generate(kind, count, seed, scale=sc):
                enc = scenario.pop("encounter")
                tg = enc["target"]
                scenario["map"] = {"file": "open_water.txt", "resolution": sc.resolution,
                                   "origin": [0.0, 0.0]}  # fmt: skip
                if dress is not None:
                    dress(scenario, tg)
                path = out / f"{scenario['name']}.yaml"
                text = yaml.safe_dump(
                    scenario, sort_keys=False, default_flow_style=None, width=10_000
                )
                atomic_write_text(path, text)
                rows.append(f"{path.name},{kind},{enc['role']},{math.degrees(tg['course']):.3f},"
                            f"{tg['speed']:.4f},{tg['length']},{tg['beam']},{enc['dcpa']:.3f},"
                            f"{enc['tcpa']:.3f}")  # fmt: skip
                vessels[scenario["name"]] = [{"name": "TS1", "length": tg["length"],
                                              "beam": tg["beam"]}]  # fmt: skip
                paths.append(path)
                bar.update(1)
    atomic_write_text(out / "encounters.csv", "\n".join(rows) + "\n")
    atomic_write_text(out / "vessels.yaml", yaml.safe_dump(vessels, sort_keys=False))
    return paths


def write_vessel_worlds(
    count: int,
    seed: int,
    out_dir: str | os.PathLike[str],
    *,
    colregs: bool = False,
    scale: str | ImazuScale | None = None,
    progress: bool = False,
) -> list[Path]:
    """:func:`write_encounter_worlds` with the targets as ``kind: vessel`` obstacles.

    Each scenario's target gets its ``length`` and ``beam``, own ship its hull
    (``vehicle: {length, beam}``), and the top-level ``colregs`` key is set to
    ``colregs`` (the COLREGs critic on or off). Returns the scenario paths.
    ``progress``: a tqdm bar on stderr (off when it is not a terminal).
    """
    sc = scale_named(scale)

    def dress(scenario: dict[str, Any], target: dict[str, Any]) -> None:
        hull = {"kind": "vessel", "length": target["length"], "beam": target["beam"]}
        scenario["obstacles"] = [{**ob, **hull} for ob in scenario["obstacles"]]
        scenario["vehicle"] = {**scenario["vehicle"], "length": sc.own_length,
                               "beam": sc.own_beam}  # fmt: skip
        scenario["colregs"] = bool(colregs)

    return _write_worlds(count, seed, out_dir, sc, dress, progress)
