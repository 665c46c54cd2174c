"""The Imazu cases: collision courses, the classifier's reading, the shipped files."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from usvplan.colregs import Encounter, Role, classify, cpa_tcpa
from usvplan.colregs.imazu import (
    IMAZU_CASES,
    ImazuScale,
    imazu_scenario,
    imazu_targets,
    write_imazu,
)
from usvplan.errors import ParameterError
from usvplan.sim.scenario import load_scenario

SHIPPED = Path(__file__).resolve().parents[2] / "scenarios" / "imazu"


def own_start(sc):
    half = sc.map_size / 2
    return np.array([half, half - sc.own_speed * sc.tcpa])


def test_22_cases_with_one_to_three_targets():
    assert sorted(IMAZU_CASES) == list(range(1, 23))
    counts = [len(IMAZU_CASES[c]) for c in range(1, 23)]
    assert counts == [1] * 4 + [2] * 7 + [3] * 11


@pytest.mark.parametrize("case", range(1, 23))
def test_every_target_is_on_a_collision_course(case):
    sc = ImazuScale()
    for t in imazu_targets(case, sc):
        d, tc = cpa_tcpa(own_start(sc), [0.0, sc.own_speed], [t["start"]], [t["velocity"]])
        assert d[0] == pytest.approx(0.0, abs=1e-6)
        assert tc[0] == pytest.approx(sc.tcpa)
        assert t["speed"] == pytest.approx(sc.target_speed * (0.4 if t["speed"] < 1.5 else 1.0))


def test_single_target_cases_classify_as_their_names():
    sc = ImazuScale()
    x, y = own_start(sc)
    expect = {
        1: (Encounter.HEAD_ON, Role.GIVE_WAY),
        2: (Encounter.CROSSING, Role.GIVE_WAY),
        3: (Encounter.OVERTAKING, Role.GIVE_WAY),
        4: (Encounter.CROSSING, Role.STAND_ON),
    }
    for case, (kind, role) in expect.items():
        (t,) = imazu_targets(case, sc)
        k, r = classify((x, y, math.pi / 2, sc.own_speed), [t["start"]], [t["course"]],
                        [t["speed"]], require_risk=False)  # fmt: skip
        assert (k[0], r[0]) == (kind, role), case


def test_shipped_files_are_the_generator_output_and_load(tmp_path):
    write_imazu(tmp_path)
    for case in IMAZU_CASES:
        name = f"imazu_{case:02d}.yaml"
        assert (SHIPPED / name).read_text() == (tmp_path / name).read_text(), name
        sc = load_scenario(SHIPPED / name)
        assert len(sc.obstacles) == len(IMAZU_CASES[case])
    vessels = yaml.safe_load((SHIPPED / "vessels.yaml").read_text())
    assert vessels["imazu_13"][2] == {"name": "TS3", "length": 10.0, "beam": 3.0}
    assert (SHIPPED / "open_water.txt").read_text() == (tmp_path / "open_water.txt").read_text()


def test_unknown_case_is_refused():
    with pytest.raises(ParameterError, match=r"1\.\.22"):
        imazu_targets(23)
    assert imazu_scenario(3)["obstacles"][0]["velocity"] == [0.0, 0.8]
