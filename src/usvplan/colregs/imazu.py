"""The 22 Imazu encounters (Imazu 1987) as data, and scenario files made from them.

Imazu's problem set (H. Imazu, "Research on collision avoidance manoeuvre", PhD
thesis, University of Tokyo, 1987; used by Sawada, Sato & Majima 2021, "Automatic
ship collision avoidance using deep reinforcement learning with LSTM in continuous
action spaces", J. Marine Science and Technology 26, 509-524, and many others) is
22 encounters of own ship with one (cases 1-4), two (5-11) or three (12-22) target
ships. We could not read the original figure; the courses below are those of the
public TUD-RL implementation of Sawada's set (MarWaltz/TUD_RL, ``MMG_Imazu``): every
target is on an exact collision course — it reaches the same point as own ship at
the same time ``tcpa`` — and the target ahead in the overtaking cases (3, 7, 15, 17,
20, 22) is slower (speed ratio ``slow``). In that reading cases 5 and 8, and 15 and
22, coincide (the original differs by the targets' CPA offsets, which it does not
give). Courses are marine (degrees clockwise from north) here, as in the source;
the scenarios convert them to the library's ``psi``.

The scale (:class:`ImazuScale`, :data:`SCALES`) is only the ships' sizes and speeds,
everything else derived from them: the shipped ``usv`` scale is own ship 4 m x 1.5 m at
2 m/s, targets 10 m x 3 m at 2 m/s (0.8 m/s when slow), collision 150 s (300 m) ahead;
``coastal`` 30 m at 10 kn among 40 m ships; ``ship`` 150 m at 15 kn among 250 m ships,
kilometres apart. The runner (simulate and judge) is :mod:`usvplan.experiments.imazu`.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from usvplan._atomic import atomic_write_text
from usvplan.colregs.scaling import KNOT, manoeuvre_time, thresholds

__all__ = [
    "IMAZU_CASES",
    "SCALES",
    "ImazuScale",
    "encounter_scenario",
    "imazu_scenario",
    "imazu_targets",
    "scale_named",
    "write_imazu",
]

#: case -> target courses [deg clockwise from north]; "s" marks the slow target ahead.
IMAZU_CASES: dict[int, tuple[tuple[float, bool], ...]] = {
    1: ((180, False),),
    2: ((270, False),),
    3: ((0, True),),
    4: ((45, False),),
    5: ((180, False), (270, False)),
    6: ((350, False), (315, False)),
    7: ((0, True), (315, False)),
    8: ((180, False), (270, False)),
    9: ((330, False), (270, False)),
    10: ((270, False), (15, False)),
    11: ((90, False), (330, False)),
    12: ((180, False), (315, False), (350, False)),
    13: ((180, False), (10, False), (45, False)),
    14: ((350, False), (315, False), (270, False)),
    15: ((0, True), (315, False), (270, False)),
    16: ((45, False), (90, False), (270, False)),
    17: ((0, True), (10, False), (315, False)),
    18: ((225, False), (345, False), (330, False)),
    19: ((15, False), (345, False), (225, False)),
    20: ((0, True), (345, False), (270, False)),
    21: ((345, False), (15, False), (270, False)),
    22: ((0, True), (315, False), (270, False)),
}


@dataclasses.dataclass(frozen=True)
class ImazuScale:
    """Sizes and speeds of own ship and the targets (SI); everything else derived.

    The geometry and the run's settings follow from own manoeuvring time ``tau``
    (:func:`usvplan.colregs.scaling.manoeuvre_time`, ``5 L / U``) and the COLREGs
    risk horizon (:func:`usvplan.colregs.scaling.thresholds`): the collision point
    ``tcpa = 5/6 risk_tcpa`` ahead (the encounters start with a risk of collision,
    inside the detection range), open water ``8/3 max(U, U_t) tcpa`` square, the
    physics step ``tau / 100``, the control and rollout step ``tau / 20``, the DWA's
    horizon ``tau``, its distances in units of ``U tau`` and the vehicle's yaw limits
    ``150 / tau`` deg/s and ``1500 / tau^2`` deg/s^2, surge acceleration ``2.5 U /
    tau``. At the shipped USV scale (4 m at 2 m/s, ``tau = 10 s``) these are the
    values the set was tuned with (150 s, 800 m, 0.1 / 0.5 s, 10 s, 15 deg/s, ...).
    """

    own_speed: float = 2.0  #: [m/s]
    own_length: float = 4.0  #: [m]
    own_beam: float = 1.5  #: [m]
    target_speed: float = 2.0  #: [m/s]
    slow: float = 0.4  #: speed ratio of the overtaken target
    target_length: float = 10.0  #: [m]
    target_beam: float = 3.0  #: [m]

    @property
    def tau(self) -> float:
        """Own manoeuvring time [s], rounded to 3 significant digits (steps divide)."""
        return float(f"{manoeuvre_time(self.own_length, self.own_speed):.3g}")

    @property
    def step(self) -> float:
        """The physics step [s] (``tau / 100``)."""
        return round(self.tau / 100.0, 6)

    @property
    def tcpa(self) -> float:
        """Time to the collision point [s]."""
        th = thresholds(self.own_length, self.own_speed, [self.target_length],
                        [self.target_speed])  # fmt: skip
        return float(f"{th.risk_tcpa * 5.0 / 6.0:.4g}")

    @property
    def map_size(self) -> float:
        """Side of the open-water square [m]."""
        return float(f"{8.0 * max(self.own_speed, self.target_speed) * self.tcpa / 3.0:.3g}")

    @property
    def resolution(self) -> float:
        """Map cell [m] (80 cells a side)."""
        return round(self.map_size / 80.0, 6)


#: The three scales of issue 21: only sizes and speeds differ.
SCALES: dict[str, ImazuScale] = {
    "usv": ImazuScale(),
    "coastal": ImazuScale(own_speed=round(10 * KNOT, 3), own_length=30.0, own_beam=8.0,
                          target_speed=round(10 * KNOT, 3), target_length=40.0,
                          target_beam=10.0),
    "ship": ImazuScale(own_speed=round(15 * KNOT, 3), own_length=150.0, own_beam=25.0,
                       target_speed=round(15 * KNOT, 3), target_length=250.0,
                       target_beam=40.0),
}  # fmt: skip


def scale_named(name: str | ImazuScale | None) -> ImazuScale:
    """:data:`SCALES` ``[name]`` (an :class:`ImazuScale` passes through; ``None``: usv).

    >>> scale_named("ship").own_length, scale_named("ship").tau
    (150.0, 97.2)
    """
    if name is None:
        return SCALES["usv"]
    if isinstance(name, ImazuScale):
        return name
    if name not in SCALES:
        from usvplan.errors import ParameterError

        raise ParameterError(f"scale: expected one of {', '.join(SCALES)}, got {name!r}")
    return SCALES[name]


def _marine_to_psi(course_deg: float) -> float:
    return math.pi / 2 - math.radians(course_deg)


def imazu_targets(case: int, scale: ImazuScale | None = None) -> list[dict[str, Any]]:
    """The targets of one case: name, start [m], course [rad], speed [m/s], length, beam.

    Positions are in the scenario's frame: the collision point is the map's centre,
    own ship starts ``own_speed * tcpa`` south of it heading north.

    >>> [t["name"] for t in imazu_targets(13)]
    ['TS1', 'TS2', 'TS3']
    >>> np.round(imazu_targets(1)[0]["start"], 6).tolist()  # head-on: 300 m north of the point
    [400.0, 700.0]
    """
    sc = scale or ImazuScale()
    if case not in IMAZU_CASES:
        from usvplan.errors import ParameterError

        raise ParameterError(f"imazu case: expected 1..22, got {case!r}")
    centre = np.array([sc.map_size / 2, sc.map_size / 2])
    out = []
    for i, (course_deg, slow) in enumerate(IMAZU_CASES[case], start=1):
        psi = _marine_to_psi(course_deg)
        speed = sc.target_speed * (sc.slow if slow else 1.0)
        v = speed * np.array([math.cos(psi), math.sin(psi)])
        out.append({
            "name": f"TS{i}", "start": centre - v * sc.tcpa, "course": psi, "speed": speed,
            "velocity": v, "length": sc.target_length, "beam": sc.target_beam,
        })  # fmt: skip
    return out


def imazu_scenario(
    case: int, scale: ImazuScale | None = None, *, map_file: str | None = None
) -> dict[str, Any]:
    """A scenario dict (the current schema of ``usvplan.simulate``) for one Imazu case.

    The map is open water, inline, or the text grid ``map_file`` (relative to the
    scenario file, as :func:`write_imazu` writes it). The vessels are discs of radius
    half their length (the schema has no vessel kind yet); their lengths and beams
    are in :func:`imazu_targets` and in the ``vessels.yaml`` that :func:`write_imazu`
    writes beside the scenarios.
    """
    sc = scale or ImazuScale()
    courses = [c for c, _ in IMAZU_CASES[case]] if case in IMAZU_CASES else []
    description = (
        f"Imazu (1987) encounter {case}: own ship north at {sc.own_speed} m/s, targets on "
        f"collision courses {courses} deg (marine), collision point "
        f"{sc.own_speed * sc.tcpa:g} m ahead at t = {sc.tcpa:g} s."
    )
    return encounter_scenario(
        f"imazu_{case:02d}", description, imazu_targets(case, sc), sc, map_file=map_file
    )


def encounter_scenario(
    name: str,
    description: str,
    targets: list[dict[str, Any]],
    scale: ImazuScale | None = None,
    *,
    map_file: str | None = None,
) -> dict[str, Any]:
    """Own ship of ``scale`` north across open water among ``targets`` (dicts as
    :func:`imazu_targets` gives: ``name``, ``start``, ``velocity``, ``length``)."""
    sc = scale or ImazuScale()
    half = sc.map_size / 2
    cells = round(sc.map_size / sc.resolution)
    run = sc.own_speed * sc.tcpa
    obstacles = [
        {"name": t["name"], "radius": round(0.5 * float(t["length"]), 3),
         "velocity": (np.round(t["velocity"], 6) + 0.0).tolist(),
         "start": (np.round(t["start"], 6) + 0.0).tolist()}
        for t in targets
    ]  # fmt: skip
    grid: dict[str, Any] = (
        {"rows": ["." * cells] * cells} if map_file is None else {"file": map_file}
    )
    grid.update(resolution=sc.resolution, origin=[0.0, 0.0])
    tau, step = sc.tau, sc.step
    reach = sc.own_speed * tau  # [m] own ship's run in one manoeuvring time

    def r(value: float) -> float:
        return float(f"{value:.6g}")

    return {
        "name": name,
        "description": description,
        "map": grid,
        "start": [half, round(half - run, 3), 90.0],
        "start_speed": sc.own_speed,  # under way, as every ship of the set: equal time to the point
        "goal": [half, round(half + run, 3)],
        "goal_tolerance": r(reach / 4),
        "time_limit": r(4 * sc.tcpa),
        "physics_dt": step,
        "control_dt": r(5 * step),
        # no progress for 3 manoeuvring times is stuck (30 s for the USV, the default)
        "stuck_time": r(3 * tau),
        "stuck_progress": r(reach / 200),
        "planner": "astar",
        "vehicle": {"robot_radius": 0.5 * sc.own_length, "v_max": sc.own_speed,
                    "max_yaw_rate_deg": r(150.0 / tau), "a_v_max": r(2.5 * sc.own_speed / tau),
                    "max_yaw_accel_deg": r(1500.0 / tau**2)},
        "dwa": {"dt": r(5 * step), "predict_time": r(100 * step), "sensing_range": r(5 * reach),
                "safety_margin": r(reach / 4), "caution_margin": r(reach / 2),
                "clearance_cap": r(1.5 * reach), "lookahead": r(2 * reach)},
        "obstacles": obstacles,
    }  # fmt: skip


def write_imazu(out_dir: str | os.PathLike[str], scale: ImazuScale | None = None) -> list[Path]:
    """Write ``imazu_01.yaml`` .. ``imazu_22.yaml``, ``vessels.yaml`` and the map to ``out_dir``."""
    import yaml

    sc = scale or ImazuScale()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    vessels: dict[str, Any] = {
        "own": {"length": sc.own_length, "beam": sc.own_beam},
        "note": "hull sizes [m] of the vessels of each case (the scenario schema has discs)",
    }
    cells = round(sc.map_size / sc.resolution)
    atomic_write_text(out / "open_water.txt", ("." * cells + "\n") * cells)
    for case in IMAZU_CASES:
        sc_dict = imazu_scenario(case, sc, map_file="open_water.txt")
        path = out / f"imazu_{case:02d}.yaml"
        atomic_write_text(path, yaml.safe_dump(sc_dict, sort_keys=False, default_flow_style=None,
                                               width=10_000))  # fmt: skip
        written.append(path)
        vessels[sc_dict["name"]] = [
            {"name": t["name"], "length": t["length"], "beam": t["beam"]}
            for t in imazu_targets(case, sc)
        ]
    atomic_write_text(out / "vessels.yaml", yaml.safe_dump(vessels, sort_keys=False))
    return [*written, out / "vessels.yaml", out / "open_water.txt"]
